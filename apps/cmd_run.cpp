#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "commands.hpp"
#include "device_setup.hpp"
#include "events.hpp"
#include "nonfinite.hpp"
#include "output.hpp"

namespace grains {

int cmd_run(const CommonOptions& o) {
    check_output(o);
    const Scene sc = load_scene_or_builtin(o);
    PreparedScene p = prepare_scene(sc, o.threads);
    Simulation& sim = *p.sim;
    nlohmann::json j = describe(sc, p);
    print_packing(j);

    const double dt = sim.dt();
    const double t_total = sc.drive.enabled && sc.run.periods > 0.0
                               ? sc.run.periods * 2.0 * M_PI / sc.drive.omega
                               : sc.run.duration;
    const long n_steps = static_cast<long>(std::llround(t_total / dt));
    const long sample_every = sc.run.sample_every > 0 ? sc.run.sample_every : 1;
    if (!o.out.empty())
        open_out_dir(o.out); // all input validated above

    sim.set_damping(sc.dynamics.damping);
    const Ports ports = sim.state().ports;
    std::optional<XyzWriter> xyz;
    if (!o.out.empty() && sc.run.trajectory_every > 0)
        xyz.emplace(o.out + "/trajectory.xyz");
    double split = 0.0;
    for (double im : sim.state().inv_mass)
        split = std::max(split, 1.0 / im);
    split *= 0.999;

    EventQueue q;
    if (sc.drive.enabled)
        q.schedule({0, EventKind::start_drive, 0, [&](Simulation& s) {
                        Drive d;
                        d.grain = ports.input;
                        d.amplitude = sc.drive.amplitude;
                        d.omega = sc.drive.omega;
                        d.t0 = s.time();
                        d.hold_y = sc.drive.hold_y;
                        s.start_drive(d);
                    }});
    double amp_out = 0.0, amp_in = 0.0;
    // Per-step sampling runs inside the step loop (an event every step would leave it each step).
    sim.set_sampler(sample_every, [&](Simulation& s) {
        amp_out = std::max(amp_out, std::abs(s.state().ux[ports.output]));
        amp_in = std::max(amp_in, std::abs(s.state().ux[ports.input]));
    });
    if (xyz)
        q.schedule({0, EventKind::sample, sc.run.trajectory_every,
                    [&](Simulation& s) { xyz->write(s.state(), s.time(), split); }});
    Progress bar("run", static_cast<double>(n_steps));
    sim.checkpoint();
    const long progress_every = std::max(1L, n_steps / 100);
    q.schedule({progress_every, EventKind::progress, progress_every, [&](Simulation& s) {
                    bar.update(static_cast<double>(s.step_index()));
                    s.checkpoint();
                }});
    q.schedule({n_steps, EventKind::stop, 0, nullptr});

    const auto t0 = std::chrono::steady_clock::now();
    RunReport rep;
    try {
        rep = run_events(sim, q);
    } catch (const NonFiniteState& e) {
        bar.finish();
        std::string where = "not saved (no --out)";
        if (xyz)
            xyz->commit(); // the frames before the failure, each whole
        if (!o.out.empty()) {
            XyzWriter last(o.out + "/last_good.xyz");
            last.write(sim.last_good(), sim.last_good_time(), split);
            last.commit();
            where = o.out + "/last_good.xyz";
        }
        throw NonFiniteState(std::string(e.what()) + " at step " +
                             std::to_string(sim.step_index()) + "; last good state " + where);
    }
    bar.finish();
    if (xyz)
        xyz->commit();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const ForceTotals t = sim.measure();
    const double n = static_cast<double>(sim.state().size());
    j["run"] = {{"steps", rep.steps},
                {"time", sim.time()},
                {"wall_seconds", wall},
                {"steps_per_second", rep.steps / wall},
                {"ns_per_particle_step", 1e9 * wall / (rep.steps * n)},
                {"list_builds", sim.list().builds()},
                {"kernel", sim.kernel_name()},
                {"threads", sim.threads()},
                {"energy_final", t.energy},
                {"kinetic_final", sim.kinetic_energy()},
                {"contacts_final", t.pair_contacts + t.wall_contacts},
                {"output_amplitude_max", amp_out},
                {"input_amplitude_max", amp_in},
                {"trajectory_frames", xyz ? xyz->frames() : 0}};
    std::printf("run: %ld steps (t = %.6g) in %.3f s: %.0f steps/s, %.1f ns per particle-step, "
                "%zu list builds\n",
                rep.steps, sim.time(), wall, rep.steps / wall, 1e9 * wall / (rep.steps * n),
                sim.list().builds());
    std::printf("     kernel %s, %d thread(s)\n", sim.kernel_name(), sim.threads());
    std::printf("     contacts %zu, energy %.6g, kinetic %.6g; max |u1| %.4g, max |u3| %.4g\n",
                t.pair_contacts + t.wall_contacts, t.energy, sim.kinetic_energy(), amp_out, amp_in);
    if (!o.out.empty())
        write_json(o.out + "/summary.json", j);
    return 0;
}

} // namespace grains
