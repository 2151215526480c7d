#include "io/scene_description.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "io/output.hpp"
#include "model/contacts.hpp"

namespace grains {

nlohmann::json describe(const Scene& sc, const PreparedScene& p) {
    nlohmann::json j;
    j["version"] = GRAINS_VERSION;
    j["scene_source"] = sc.source;
    j["scene_overrides"] = sc.overrides;
    j["n_grains"] = p.lattice.size();
    j["n_contacts"] = p.contacts.n_contacts();
    j["n_pair_contacts"] = p.contacts.n_pair_contacts;
    j["n_wall_contacts"] = p.contacts.n_wall_contacts;
    j["pressure"] = sc.pressure.include_walls ? p.contacts.pressure : p.contacts.pressure_no_walls;
    j["pressure_with_walls"] = p.contacts.pressure;
    j["pressure_without_walls"] = p.contacts.pressure_no_walls;
    j["pressure_target"] = sc.pressure.target;
    j["delta_sigma_over_sigma"] = p.relax.delta;
    if (sc.pressure.target > 0.0)
        j["pressure_rel_tolerance"] = p.relax.rel_tol;
    j["relax_iterations"] = p.relax.iterations;
    j["relax_fire_steps"] = p.relax.fire_steps;
    j["relax_max_force"] = p.relax.max_force;
    j["packing_fraction"] = p.packing_fraction;
    if (std::isfinite(p.covered_fraction))
        j["covered_fraction"] = p.covered_fraction;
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

void print_packing(const nlohmann::json& j) {
    std::string changes; // a changed scene is named with its changes
    for (const auto& kv : j.value("scene_overrides", nlohmann::json::array()))
        changes += (changes.empty() ? " with --set " : ", ") + kv.get<std::string>();
    std::printf("grains %s  scene %s%s\n", j["version"].get<std::string>().c_str(),
                j["scene_source"].get<std::string>().c_str(), changes.c_str());
    std::printf("  N                     %zu\n", j["n_grains"].get<std::size_t>());
    std::printf("  contacts              %zu (%zu pair + %zu wall)\n",
                j["n_contacts"].get<std::size_t>(), j["n_pair_contacts"].get<std::size_t>(),
                j["n_wall_contacts"].get<std::size_t>());
    std::printf(
        "  pressure              %.6g eps/sigma^2 (target %.6g, walls in virial: %.6g, without: "
        "%.6g)\n",
        j["pressure"].get<double>(), j["pressure_target"].get<double>(),
        j["pressure_with_walls"].get<double>(), j["pressure_without_walls"].get<double>());
    std::printf("  Delta sigma / sigma   %.6g\n", j["delta_sigma_over_sigma"].get<double>());
    // The box covered, each overlap once; the sum of the inflated disks (packing_fraction, the
    // number the relaxation works with) counts overlaps twice, so a compressed crystal's
    // exceeds 1 and would read as an impossible packing.
    if (j.contains("covered_fraction"))
        std::printf("  packing fraction      %.6f of the box covered (the grains' disks sum to "
                    "%.6f: overlaps counted twice)\n",
                    j["covered_fraction"].get<double>(), j["packing_fraction"].get<double>());
    else
        std::printf("  packing fraction      %.6f (the grains' disks summed, overlaps counted "
                    "twice)\n",
                    j["packing_fraction"].get<double>());
    // A Gershgorin bound, above the top mode: it sets the time step; `spectrum` gives the modes.
    std::printf("  omega_max bound       %.4f 1/time (an upper bound on the top mode, for the "
                "time step; the modes: grains spectrum)\n",
                j["omega_max_estimate"].get<double>());
    std::printf("  stable dt (2/bound)   %.6g   chosen dt %.6g\n", j["dt_stable"].get<double>(),
                j["dt"].get<double>());
    std::printf("  set-up                %.3f s\n", j["setup_seconds"].get<double>());
    if (j.contains("warning"))
        std::fprintf(stderr, "grains: warning: %s\n", j["warning"].get<std::string>().c_str());
}

} // namespace grains
