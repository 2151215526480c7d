#include "device_setup.hpp"

#include <chrono>

#include "model/stability.hpp"
#include "output.hpp"
#include "spectrum.hpp"

namespace grains {

PreparedScene prepare_scene(const Scene& sc, int threads) {
    const auto t0 = std::chrono::steady_clock::now();
    PreparedScene p;
    p.lattice = build_snapshot(sc);
    p.time_step = choose_time_step(sc, p.lattice); // refuses a dt above the limit: nothing ran
    p.sim = std::make_unique<Simulation>(State::from_snapshot(p.lattice), sc.law, p.time_step.dt,
                                         threads, sc.dynamics.skin);
    Simulation& sim = *p.sim;
    if (sc.pressure.target > 0.0) {
        PressureTarget t;
        t.pressure = sc.pressure.target;
        t.include_walls = sc.pressure.include_walls;
        t.grain = sc.pressure.control == "single" ? p.lattice.ports.control : -1;
        try {
            p.relax = relax_to_pressure(sim, t);
        } catch (const std::runtime_error& e) {
            throw SceneError(sc.source + ": key 'pressure.target': " + e.what());
        }
    } else {
        fire_minimize(sim);
    }
    if (sc.pressure.control_delta != 0.0) { // single-grain control on top of the target pressure
        const std::vector<double> sigma = sim.state().diameter;
        const RelaxResult r =
            relax_at_delta(sim, sigma, p.lattice.ports.control, sc.pressure.control_delta,
                           sc.pressure.include_walls, FireParams{});
        p.control_pressure_before = p.relax.pressure;
        p.relax.pressure = r.pressure;
    }
    sim.state().rebase(); // the relaxed packing is the reference for every displacement
    sim.invalidate_structure();
    const Snapshot relaxed = sim.state().snapshot();
    p.contacts = summarize_contacts(relaxed, sc.law);
    p.packing_fraction = packing_fraction(relaxed);
    const StabilityEstimate e = estimate_stability(relaxed, sc.law);
    if (p.time_step.dt >= e.dt_limit)
        throw SceneError(sc.source + ": key 'dynamics.dt' = " + std::to_string(p.time_step.dt) +
                         " is above the stability limit " + std::to_string(e.dt_limit) +
                         " of the relaxed packing");
    // The lattice's own contact network, and whether relaxation kept it (SPEC section 2: beyond
    // p_c the rows slide and the network changes).
    Snapshot touching = p.lattice;
    for (double& d : touching.diameter)
        d *= 1.0 + 1e-9;
    p.lattice_contacts = summarize_contacts(touching, sc.law).n_contacts();
    p.network_intact = p.contacts.n_contacts() == p.lattice_contacts;
    // Mechanical stability (SPEC section 6): the dense spectrum for small packings (it also gives
    // the lowest mode), the inertia of the sparse Hessian for large ones.
    long n_negative = 0;
    if (relaxed.size() <= 300) {
        const Spectrum sp = dense_spectrum(relaxed, sc.law);
        p.stability_checked = true;
        for (double l : sp.lambda)
            if (std::abs(l) > sp.zero_tol) {
                p.lambda_min = l;
                break;
            }
        n_negative = sp.n_negative;
    } else {
        n_negative = count_unstable_modes(relaxed, sc.law);
    }
    if (n_negative > 0)
        throw SceneError(sc.source +
                         ": key 'pressure.target' = " + std::to_string(sc.pressure.target) +
                         ": the relaxed packing is mechanically unstable (" +
                         std::to_string(n_negative) + " negative Hessian eigenvalues)");
    if (!p.network_intact)
        p.warning = "the relaxed packing has " + std::to_string(p.contacts.n_contacts()) +
                    " contacts, the lattice " + std::to_string(p.lattice_contacts) +
                    ": pressure.target lies beyond the lattice's stability limit, the rows slid "
                    "and the contact network changed";
    p.time_step.dt_limit = e.dt_limit;
    p.time_step.omega_max_estimate = e.omega_max;
    sim.measure();
    p.setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return p;
}

nlohmann::json describe(const Scene& sc, const PreparedScene& p) {
    nlohmann::json j;
    j["version"] = GRAINS_VERSION;
    j["scene_source"] = sc.source;
    j["n_grains"] = p.lattice.size();
    j["n_contacts"] = p.contacts.n_contacts();
    j["n_pair_contacts"] = p.contacts.n_pair_contacts;
    j["n_wall_contacts"] = p.contacts.n_wall_contacts;
    j["pressure"] = sc.pressure.include_walls ? p.contacts.pressure : p.contacts.pressure_no_walls;
    j["pressure_with_walls"] = p.contacts.pressure;
    j["pressure_without_walls"] = p.contacts.pressure_no_walls;
    j["pressure_target"] = sc.pressure.target;
    j["delta_sigma_over_sigma"] = p.relax.delta;
    j["relax_iterations"] = p.relax.iterations;
    j["relax_fire_steps"] = p.relax.fire_steps;
    j["relax_max_force"] = p.relax.max_force;
    j["packing_fraction"] = p.packing_fraction;
    j["energy"] = p.contacts.energy;
    j["omega_max_estimate"] = p.time_step.omega_max_estimate;
    j["dt_stable"] = p.time_step.dt_limit;
    j["dt"] = p.time_step.dt;
    j["ports"] = {{"output", p.lattice.ports.output},
                  {"control", p.lattice.ports.control},
                  {"input", p.lattice.ports.input}};
    j["setup_seconds"] = p.setup_seconds;
    j["lattice_contacts"] = p.lattice_contacts;
    if (sc.pressure.control_delta != 0.0) {
        j["control_delta"] = sc.pressure.control_delta;
        j["pressure_before_control"] = p.control_pressure_before;
        std::size_t cc = 0;
        const Snapshot s = p.sim->state().snapshot();
        for_each_pair_contact(s, [&](const PairContact& c) {
            cc += (static_cast<int>(c.i) == s.ports.control ||
                   static_cast<int>(c.j) == s.ports.control);
        });
        j["control_grain_contacts"] = cc;
    }
    j["network_intact"] = p.network_intact;
    if (p.stability_checked)
        j["lambda_min_nonzero"] = p.lambda_min;
    if (!p.warning.empty())
        j["warning"] = p.warning;
    j["scene"] = toml_to_json(sc.resolved);
    return j;
}

} // namespace grains
