#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <optional>

#include "body_state.hpp"
#include "cli/commands.hpp"
#include "events.hpp"
#include "io/checks.hpp"
#include "io/interrupt_notice.hpp"
#include "io/output.hpp"
#include "io/output_folder.hpp"
#include "io/scene_description.hpp"
#include "io/scene_file.hpp"
#include "nonfinite.hpp"
#include "parallel/progress.hpp"
#include "protocols/prepare_scene.hpp"

namespace grains {

namespace {

volatile std::sig_atomic_t stop_signal = 0;

void on_stop_signal(int sig) {
    if (repeats_first_signal(sig))
        return;        // one interrupt delivered twice (timeout's group signal)
    if (stop_signal) { // the user's second: the end at once, by the signal
        std::signal(sig, SIG_DFL);
        std::raise(sig);
        return;
    }
    stop_signal = sig;
}

// SIGINT and SIGTERM only set a flag while this lives; the step loop looks at it between steps,
// so a trajectory frame is always written whole. A second signal ends the process at once (the
// default action), for a user who does not want to wait; a repeat of the first within half a
// second (timeout signals the command and its group) is the same interrupt.
class StopOnSignal {
  public:
    StopOnSignal() {
        stop_signal = 0;
        struct sigaction sa = {};
        sa.sa_handler = on_stop_signal;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_RESTART;                   // writes in flight are not cut by EINTR
        take_stop_signals(sa, old_int_, old_term_); // an inherited-ignored one stays ignored
    }
    StopOnSignal(const StopOnSignal&) = delete;
    StopOnSignal& operator=(const StopOnSignal&) = delete;
    ~StopOnSignal() {
        sigaction(SIGINT, &old_int_, nullptr);
        sigaction(SIGTERM, &old_term_, nullptr);
    }
    int received() const { return stop_signal; }

  private:
    struct sigaction old_int_ = {}, old_term_ = {};
};

// Ends the process by `sig` with its default action, so the caller sees what it sent (status
// 130 for SIGINT, 143 for SIGTERM in a shell) and a shell loop around grains stops too.
[[noreturn]] void die_by(int sig) {
    std::fflush(stdout);
    std::fflush(stderr);
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    std::_Exit(128 + sig);
}

} // namespace

int cmd_run(const CommonOptions& o) {
    check_output(o);
    const Scene sc = load_scene_or_builtin(o);
    check_measurement(sc, Measurement::run); // counts that fit, before relaxing
    PreparedScene p = prepare_scene(sc, o.threads);
    Simulation& sim = *p.sim;
    nlohmann::json j = describe(sc, p);
    print_packing(j);

    const double dt = sim.dt();
    const double t_total = sc.drive.enabled && sc.run.periods > 0.0
                               ? sc.run.periods * 2.0 * M_PI / sc.drive.omega
                               : sc.run.duration;
    const long n_steps = checked_steps(
        sc, t_total, dt, sc.drive.enabled && sc.run.periods > 0.0 ? "run.periods" : "run.duration");
    const long sample_every = sc.run.sample_every > 0 ? sc.run.sample_every : 1;
    // From here on a signal stops the run cleanly (during set-up it simply ends the process).
    const StopOnSignal stop;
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
    sim.set_sampler(
        sample_every,
        [&](Simulation& s) {
            amp_out = std::max(amp_out, std::abs(s.state().ux[ports.output]));
            amp_in = std::max(amp_in, std::abs(s.state().ux[ports.input]));
        },
        false); // positions only: the fused half-kicks stay on
    long last_frame_step = -1;
    if (xyz)
        q.schedule({0, EventKind::sample, sc.run.trajectory_every, [&](Simulation& s) {
                        xyz->write(s.state(), s.time(), split);
                        last_frame_step = s.step_index();
                    }});
    Progress bar("run", static_cast<double>(n_steps));
    sim.checkpoint();
    const long progress_every = std::max(1L, n_steps / 100);
    // The contact network is counted at every progress step: a run that changes it says so.
    const std::size_t contacts_start = p.contacts.n_contacts();
    std::size_t contacts_min = contacts_start, contacts_max = contacts_start;
    q.schedule({progress_every, EventKind::progress, progress_every, [&](Simulation& s) {
                    bar.update(static_cast<double>(s.step_index()));
                    s.checkpoint();
                    const ForceTotals c = s.compute_forces_and_totals();
                    contacts_min = std::min(contacts_min, c.pair_contacts + c.wall_contacts);
                    contacts_max = std::max(contacts_max, c.pair_contacts + c.wall_contacts);
                }});
    q.schedule({n_steps, EventKind::stop, 0, nullptr});
    // Look at the signal flag about every 2^18 particle-steps (milliseconds), not every step.
    const long n_grains = static_cast<long>(sim.state().size());
    const long check_every =
        std::max(1L, std::min(progress_every, std::max(16L, (1L << 18) / n_grains)));
    bool stopping = false;
    q.schedule({check_every, EventKind::custom, check_every, [&](Simulation& s) {
                    if (stop.received() != 0 && !stopping) {
                        stopping = true;
                        q.schedule({s.step_index(), EventKind::stop, 0, nullptr});
                    }
                }});

    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t builds_before =
        sim.forces().list().builds(); // the relaxation's builds are not the run's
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
            last.write(sim.last_good().state, sim.last_good().time, split);
            last.commit();
            where = o.out + "/last_good.xyz";
        }
        throw NonFiniteState(std::string(e.what()) + " at step " +
                             std::to_string(sim.step_index()) + "; last good state " + where);
    }
    const int sig = stop.received();
    if (sig != 0)
        bar.abandon();
    else
        bar.finish();
    // The last frame is the run's end (or where a signal stopped it), whatever trajectory_every.
    if (xyz && last_frame_step != sim.step_index())
        xyz->write(sim.state(), sim.time(), split);
    if (xyz)
        xyz->commit();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::size_t builds = sim.forces().list().builds() - builds_before;
    const ForceTotals t = sim.compute_forces_and_totals();
    const double n = static_cast<double>(sim.state().size());
    const std::size_t contacts_end = t.pair_contacts + t.wall_contacts;
    contacts_min = std::min(contacts_min, contacts_end);
    contacts_max = std::max(contacts_max, contacts_end);
    const bool contacts_changed = contacts_min != contacts_start || contacts_max != contacts_start;
    j["run"] = {{"steps", rep.steps},
                {"time", sim.time()},
                {"wall_seconds", wall},
                {"steps_per_second", rep.steps / wall},
                {"ns_per_particle_step", 1e9 * wall / (rep.steps * n)},
                {"list_builds", builds},
                {"kernel", sim.report().kernel},
                {"threads", sim.threads()},
                {"energy_final", t.energy},
                {"kinetic_final", kinetic_energy(sim.state())},
                {"contacts_final", t.pair_contacts + t.wall_contacts},
                {"output_amplitude_max", amp_out},
                {"input_amplitude_max", amp_in},
                {"trajectory_frames", xyz ? xyz->frames() : 0},
                {"contacts_start", contacts_start},
                {"contacts_min", contacts_min},
                {"contacts_max", contacts_max},
                {"contacts_changed", contacts_changed},
                {"steps_planned", n_steps}};
    require_finite(j["run"], "grains run");
    j["interrupted"] = sig != 0;
    if (sig != 0)
        j["interrupted_by"] = sig == SIGINT ? "SIGINT" : "SIGTERM";
    std::printf("run: %ld steps (t = %.6g time units) in %.3f s: %.0f steps/s, %.1f ns per "
                "particle-step, %zu list builds\n",
                rep.steps, sim.time(), wall, rep.steps / wall, 1e9 * wall / (rep.steps * n),
                builds);
    std::printf("     kernel %s, %d thread(s)\n", sim.report().kernel.c_str(), sim.threads());
    std::printf("     contacts %zu, energy %.6g eps, kinetic %.6g eps; max |u1| %.4g sigma, max "
                "|u3| %.4g sigma (time = sqrt(m sigma^2 / eps))\n",
                t.pair_contacts + t.wall_contacts, t.energy, kinetic_energy(sim.state()), amp_out,
                amp_in);
    if (contacts_changed)
        std::fprintf(stderr,
                     "grains: warning: the contact network changed during the run: %zu contacts "
                     "at the start, %zu at the end (between %zu and %zu at the checks)\n",
                     contacts_start, contacts_end, contacts_min, contacts_max);
    if (!o.out.empty())
        write_summary(o.out, j);
    if (sig != 0) {
        std::fprintf(stderr, "grains: run interrupted by %s at step %ld of %ld; %s\n",
                     sig == SIGINT ? "SIGINT" : "SIGTERM", rep.steps, n_steps,
                     o.out.empty()
                         ? "nothing written (no --out)"
                         : ("summary.json marked interrupted, " +
                            std::to_string(xyz ? xyz->frames() : 0) + " whole trajectory frames")
                               .c_str());
        finish_outputs(); // an interrupted run's files are its result
        die_by(sig);
    }
    if (stop.received() != 0) { // came after the last step: the run and its files are complete
        finish_outputs();
        die_by(stop.received());
    }
    return 0;
}

} // namespace grains
