// The ThreePort figure: (a) the relaxed device at each variant's pressure (outlines) with its
// contact network, (b) the device driven at port 3 with the contacts of the undriven packing
// that break counted along the run, and the configuration at the instant most were broken.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <utility>

#include "cli/commands.hpp"
#include "cli/measure_drawings.hpp"
#include "io/checks.hpp"
#include "io/configuration_file.hpp"
#include "io/output.hpp"
#include "io/scene_description.hpp"
#include "model/contacts.hpp"
#include "parallel/progress.hpp"
#include "protocols/contact_breaking.hpp"
#include "protocols/prepare_scene.hpp"

namespace grains {

namespace {

std::vector<std::vector<double>> contact_rows(const std::vector<ContactKey>& c) {
    std::vector<std::vector<double>> rows;
    for (const auto& [i, j] : c)
        rows.push_back({static_cast<double>(i), static_cast<double>(j)});
    return rows;
}

nlohmann::json contact_json(const std::vector<ContactKey>& c) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& [a, b] : c)
        j.push_back(b >= 0 ? nlohmann::json{a, b}
                           : nlohmann::json{a, b == kBottomWall ? "bottom wall" : "top wall"});
    return j;
}

constexpr const char* kContactHeader = "i,j"; // j = -1: bottom wall, -2: top wall

} // namespace

int figure_three_port(const CommonOptions& o, const SceneText& t, const Scene& base,
                      const std::string& name) {
    const auto t0 = std::chrono::steady_clock::now();
    // The outlines' pressures, then the driven run: everything validated before anything relaxes.
    const std::vector<Scene> outlines = variant_scenes(o, t, base, "three_port");
    check_measurement(base, Measurement::run);
    if (!base.drive.enabled || !(base.run.periods > 0.0))
        throw SceneError(t.source + ": the ThreePort snapshot needs drive.enabled = true and "
                                    "run.periods > 0");
    const double split = species_mass_split(base);

    // (a) The relaxed device at each outline's pressure and its contact network.
    nlohmann::json a = nlohmann::json::array();
    std::vector<Configuration> outline_configs;
    std::vector<std::vector<ContactKey>> outline_contacts;
    for (std::size_t i = 0; i < outlines.size(); ++i) {
        const PreparedScene p = prepare_scene(outlines[i], o.threads);
        outline_configs.push_back(configuration_of(p.sim->state(), split));
        outline_contacts.push_back(contacts_of(p.sim->state().snapshot()));
        const nlohmann::json d = describe(outlines[i], p);
        a.push_back({{"label", base.figure.labels[i]},
                     {"file", "outline_" + std::to_string(i) + ".xyz"},
                     {"contacts_file", "contacts_" + std::to_string(i) + ".csv"},
                     {"pressure", d["pressure"]},
                     {"delta_sigma_over_sigma", d["delta_sigma_over_sigma"]},
                     {"n_contacts", outline_contacts.back().size()}});
        std::printf("(a) %-14s p = %.4g, %zu contacts\n", base.figure.labels[i].c_str(),
                    d["pressure"].get<double>(), outline_contacts.back().size());
    }

    // (b) The device at the base pressure, driven at port 3.
    PreparedScene p = prepare_scene(base, o.threads);
    Simulation& sim = *p.sim;
    const Ports ports = sim.state().ports;
    const double period = 2.0 * M_PI / base.drive.omega;
    const long n_steps = checked_steps(base, base.run.periods * period, sim.dt(), "run.periods");
    // Contacts are counted 16 times a drive period unless run.sample_every says otherwise.
    const long every = base.run.sample_every > 0
                           ? base.run.sample_every
                           : static_cast<long>(std::clamp(
                                 std::round(period / sim.dt() / 16.0), 1.0,
                                 static_cast<double>(n_steps))); // in doubles: no overflow
    Progress bar("ThreePort (b)", static_cast<double>(n_steps));
    const ContactBreaking cb =
        run_contact_breaking(base, sim, n_steps, every, [&](double done) { bar.update(done); });
    bar.finish();
    const std::vector<ContactKey>& start = cb.start;
    const std::size_t max_broken = cb.max_broken, samples = cb.samples;
    const double max_time = cb.max_time;
    const std::vector<ContactKey>& broken_at_max = cb.broken_at_max;
    const std::vector<ContactKey>& ever_broken = cb.ever_broken;
    const State& at_max = cb.at_max;
    const std::vector<ContactKey>& end = cb.end;
    const std::vector<ContactKey> snapshot_contacts = contacts_of(at_max.snapshot());

    nlohmann::json b;
    b["pressure"] = describe(base, p)["pressure"];
    b["amplitude"] = base.drive.amplitude;
    b["omega"] = base.drive.omega;
    b["damping"] = base.dynamics.damping;
    b["periods"] = base.run.periods;
    b["steps"] = n_steps;
    b["samples"] = samples;
    b["sample_every_steps"] = every;
    b["n_contacts_undriven"] = start.size();
    b["max_broken"] = max_broken;
    b["max_broken_at_periods"] = max_time / period;
    b["broken_at_max"] = contact_json(broken_at_max);
    b["mean_broken"] = samples ? cb.broken_sum / static_cast<double>(samples) : 0.0;
    b["broken_at_end"] = missing(start, end).size();
    b["ever_broken"] = ever_broken.size();
    b["max_new_contacts"] = cb.formed_max;
    b["first_reach_periods"] = cb.first_reach;
    b["paper_lost_contacts"] = 4;
    if (cb.first_reach.size() >= 4)
        b["first_four_broken_at_periods"] = cb.first_reach[3];
    b["snapshot_file"] = "snapshot.xyz";
    require_finite(b, "ThreePort (b)");
    std::printf("(b) p = %.4g driven at A0 = %g, omega0 = %g for %g periods: of %zu contacts at "
                "most %zu broken at once (t = %.4g periods), %zu broken at some time, %zu at "
                "the end; mean %.3g (paper: four)\n",
                b["pressure"].get<double>(), base.drive.amplitude, base.drive.omega,
                base.run.periods, start.size(), max_broken, max_time / period, ever_broken.size(),
                b["broken_at_end"].get<std::size_t>(), b["mean_broken"].get<double>());

    nlohmann::json j = drawing_summary(name, base);
    j["ports"] = {{"output", ports.output}, {"control", ports.control}, {"input", ports.input}};
    j["a"] = a;
    j["b"] = b;
    j["wall_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    open_out_dir(o.out);
    for (std::size_t i = 0; i < outline_configs.size(); ++i) {
        write_configuration(o.out + "/outline_" + std::to_string(i) + ".xyz", outline_configs[i]);
        write_csv(o.out + "/contacts_" + std::to_string(i) + ".csv", kContactHeader,
                  contact_rows(outline_contacts[i]));
    }
    write_configuration(o.out + "/snapshot.xyz", configuration_of(at_max, split));
    write_csv(o.out + "/snapshot_contacts.csv", kContactHeader, contact_rows(snapshot_contacts));
    write_csv(o.out + "/broken.csv", kContactHeader, contact_rows(broken_at_max));
    write_csv(o.out + "/broken_timeline.csv", "period,max_broken,min_contacts", cb.timeline);
    write_summary(o.out, j);
    plot("three_port", o.out);
    return 0;
}

} // namespace grains
