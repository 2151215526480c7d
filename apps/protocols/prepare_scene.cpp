#include "protocols/prepare_scene.hpp"
#include "protocols/phase_timer.hpp"
#include "protocols/progress_shown.hpp"

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "mechanical_stability.hpp"
#include "model/stability.hpp"
#include "protocols/number_text.hpp"

namespace grains {

namespace {

// Progress of a relaxation on stderr: silent for the first seconds (most relax in
// milliseconds), then a line every few seconds with the trial size and the largest force.
class RelaxReporter {
  public:
    void iteration(int it, double delta, double p, long steps) {
        it_ = it;
        delta_ = delta;
        p_ = p;
        line(steps, -1.0);
    }
    void fire(long steps, double f) { line(steps, f); }
    void finish() {
        if (printed_)
            std::fprintf(stderr, "relax: done after %.1f s\n", seconds());
    }

  private:
    double seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    }
    void line(long steps, double f) {
        const double s = seconds();
        if (s < 3.0 || s - last_ < 3.0 || !progress_shown())
            return;
        last_ = s;
        printed_ = true;
        std::fprintf(stderr,
                     "relax: %.0f s, trial size %d (Delta %.4g, p %.4g), %ld FIRE steps this "
                     "size%s%s\n",
                     s, it_, delta_, p_, steps, f >= 0.0 ? ", largest force " : "",
                     f >= 0.0 ? number_text(f).c_str() : "");
    }
    std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
    double last_ = 0.0, delta_ = 0.0, p_ = 0.0;
    int it_ = 0;
    bool printed_ = false;
};

} // namespace

PreparedScene prepare_scene(const Scene& sc, int threads) {
    const auto t0 = std::chrono::steady_clock::now();
    PreparedScene p;
    p.lattice = build_snapshot(sc);
    p.time_step = choose_time_step(sc, p.lattice); // refuses a dt above the limit: nothing ran
    p.sim = std::make_unique<Simulation>(State::from_snapshot(p.lattice), sc.law, p.time_step.dt,
                                         threads, scene_skin(sc), command_ledger());
    Simulation& sim = *p.sim;
    // Relaxation is bounded (PressureTarget::max_fire_steps) and, once it takes more than a few
    // seconds, reports its progress on stderr.
    RelaxReporter report;
    FireParams fire;
    fire.on_progress = [&](long steps, double f) { report.fire(steps, f); };
    try {
        if (sc.pressure.target > 0.0) {
            PressureTarget t;
            t.pressure = sc.pressure.target;
            t.include_walls = sc.pressure.include_walls;
            t.grain = sc.pressure.control == "single" ? p.lattice.ports.control : -1;
            t.on_iteration = [&](int it, double d, double pr, long steps) {
                report.iteration(it, d, pr, steps);
            };
            try {
                p.relax = relax_to_pressure(sim, t, fire);
            } catch (const std::runtime_error& e) {
                throw SceneError(sc.label() + ": key 'pressure.target': " + e.what());
            }
        } else {
            const FireResult fr = fire_minimize(sim, fire);
            if (!fr.converged)
                throw SceneError(sc.label() + ": the lattice did not relax within " +
                                 std::to_string(fr.steps) + " FIRE steps (largest force " +
                                 std::to_string(fr.max_force) +
                                 "); check model.eps and the lattice keys");
        }
        if (sc.pressure.control_delta != 0.0) { // single-grain control on top of the target
            const std::vector<double> sigma = sim.state().diameter;
            const RelaxResult r =
                relax_at_delta(sim, sigma, p.lattice.ports.control, sc.pressure.control_delta,
                               sc.pressure.include_walls, fire);
            p.control_pressure_before = p.relax.pressure;
            p.relax.pressure = r.pressure;
        }
    } catch (const std::invalid_argument& e) { // the cell grid refused the inflated packing
        throw SceneError(sc.label() +
                         ": key 'pressure.target' = " + number_text(sc.pressure.target) +
                         " inflates the grains beyond what the cell holds (" + e.what() +
                         ")"); // no hint: a lower target or a wider cell may still not relax
    }
    report.finish();
    sim.state().rebase(); // the relaxed packing is the reference for every displacement
    sim.invalidate_structure();
    const Snapshot relaxed = sim.state().snapshot();
    p.contacts = summarize_contacts(relaxed, sc.law);
    p.packing_fraction = packing_fraction(relaxed);
    p.covered_fraction = covered_fraction(relaxed);
    // One stability limit: the smaller of the lattice's (checked before relaxing) and the
    // relaxed packing's, stated the same way in every refusal and report.
    const StabilityEstimate e = estimate_stability(relaxed, sc.law);
    if (e.dt_limit < p.time_step.dt_limit) {
        p.time_step.dt_limit = e.dt_limit;
        p.time_step.omega_max_estimate = e.omega_max;
    }
    if (p.time_step.dt >= p.time_step.dt_limit)
        throw SceneError(dt_limit_error(sc, p.time_step));
    // The lattice's own contact network, and whether relaxation kept it (beyond
    // p_c the rows slide and the network changes). Both networks are counted the same way, as
    // the pairs within 1e-9 sigma of touching: at p = 0 the relaxed grains only just touch.
    auto touching_contacts = [&](Snapshot t) {
        for (double& d : t.diameter)
            d *= 1.0 + 1e-9;
        return summarize_contacts(t, sc.law).n_contacts();
    };
    p.lattice_contacts = touching_contacts(p.lattice);
    const std::size_t relaxed_network = touching_contacts(relaxed);
    p.network_intact = relaxed_network == p.lattice_contacts;
    const MechanicalStability stability = [&] {
        PhaseTimer timer(AppPhase::analysis);
        return check_mechanical_stability(relaxed, sc.law);
    }();
    p.stability_checked = stability.dense;
    p.lambda_min = stability.lambda_min;
    const long n_negative = stability.n_negative;
    if (n_negative > 0)
        throw SceneError(sc.label() +
                         ": key 'pressure.target' = " + number_text(sc.pressure.target) +
                         ": the relaxed packing is mechanically unstable (" +
                         std::to_string(n_negative) + " negative Hessian eigenvalues)");
    if (!p.network_intact)
        p.warning = "the relaxed packing has " + std::to_string(relaxed_network) +
                    " contacts, the lattice " + std::to_string(p.lattice_contacts) +
                    ": pressure.target lies beyond the lattice's stability limit, the rows slid "
                    "and the contact network changed";
    sim.compute_forces_and_totals();
    p.setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return p;
}

} // namespace grains
