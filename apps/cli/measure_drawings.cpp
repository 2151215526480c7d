// Figures that are drawings: Knobs (grains with 0, 3 and 6 knobs, sites from the engine's knob
// geometry) and packing figures such as EigenFreq (one relaxed configuration per variant). The
// binary writes the geometry; scripts/plot.py only draws it.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "cli/commands.hpp"
#include "cli/measure_drawings.hpp"
#include "io/checks.hpp"
#include "io/configuration_file.hpp"
#include "io/output.hpp"
#include "io/scene_description.hpp"
#include "io/scene_file.hpp"
#include "model/knobbed_body.hpp"
#include "protocols/prepare_scene.hpp"

namespace grains {

std::vector<Scene> variant_scenes(const CommonOptions& o, const SceneText& t, const Scene& base,
                                  const std::string& kind) {
    const auto& vars = base.figure.variants;
    if (vars.empty() || vars.size() != base.figure.labels.size())
        throw SceneError(t.source +
                         ": figure.variants and figure.labels must be non-empty and "
                         "of one length for figure.kind = \"" +
                         kind + "\"");
    std::vector<Scene> scenes;
    for (const auto& v : vars) {
        std::vector<std::string> sets = o.sets;
        sets.insert(sets.end(), v.begin(), v.end());
        scenes.push_back(parse_scene(t.text, t.source, sets));
    }
    return scenes;
}

nlohmann::json drawing_summary(const std::string& name, const Scene& sc) {
    return {{"figure", name},
            {"title", sc.figure.title},
            {"png", name + ".png"},
            {"svg", name + ".svg"}};
}

int figure_knobs(const CommonOptions& o, const Scene& sc, const std::string& name) {
    const auto t0 = std::chrono::steady_clock::now();
    const double sigma = sc.lattice.sigma;
    // One knob points up: the drawing's orientation, nothing physical.
    const double theta = 0.5 * std::numbers::pi;
    std::vector<std::vector<double>> rows;
    nlohmann::json grains = nlohmann::json::array();
    for (const int n : {0, 3, 6}) {
        const KnobGeometry g{n, sigma, sc.knobs.offset};
        validate(g);
        const BodySites b = body_sites(g, 0.0, 0.0, theta);
        nlohmann::json sites = nlohmann::json::array();
        for (std::size_t k = 0; k < b.count; ++k) {
            rows.push_back({static_cast<double>(n), static_cast<double>(k), b.site[k].x,
                            b.site[k].y, b.site[k].diameter});
            sites.push_back({b.site[k].x, b.site[k].y, b.site[k].diameter});
        }
        grains.push_back({{"n_knobs", n}, {"sites", sites}});
    }
    const double dk = knob_diameter(sigma);
    nlohmann::json j = drawing_summary(name, sc);
    j["sigma"] = sigma;
    j["knob_diameter"] = dk;
    j["knob_diameter_over_sigma"] = dk / sigma;
    j["knob_offset_over_sigma"] = sc.knobs.offset;
    j["theta"] = theta;
    // The knob is the disk that fills the hole between three touching cores: the hole's centre
    // lies sigma / sqrt(3) from each core centre.
    j["hole_fit_residual"] = sigma / std::numbers::sqrt3 - 0.5 * (sigma + dk);
    j["grains"] = grains;
    j["wall_seconds"] = seconds_since(t0);
    std::printf("knobs: sigma = %g, sigma_k = %.6g sigma, knob centres %g sigma from the centre\n",
                sigma, dk / sigma, sc.knobs.offset);
    open_out_dir(o.out);
    write_csv(o.out + "/knob_sites.csv", "n_knobs,site,x,y,diameter", rows);
    write_summary(o.out, j);
    plot("knobs", o.out);
    return 0;
}

int figure_packings(const CommonOptions& o, const SceneText& t, const Scene& base,
                    const std::string& name) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<Scene> scenes = variant_scenes(o, t, base, "packings");
    std::vector<Configuration> configs;
    nlohmann::json packings = nlohmann::json::array();
    for (std::size_t i = 0; i < scenes.size(); ++i) {
        const PreparedScene p = prepare_scene(scenes[i], o.threads);
        configs.push_back(configuration_of(p.sim->state(), species_mass_split(scenes[i])));
        std::size_t heavy = 0;
        for (const ConfiguredGrain& g : configs.back().grains)
            heavy += g.species == "L" ? 1 : 0;
        nlohmann::json d = describe(scenes[i], p);
        nlohmann::json e = {{"label", base.figure.labels[i]},
                            {"file", "packing_" + std::to_string(i) + ".xyz"},
                            {"n_grains", configs.back().size()},
                            {"n_heavy", heavy},
                            {"n_light", configs.back().size() - heavy},
                            {"mass_ratio", scenes[i].masses.ratio},
                            {"pressure", d["pressure"]},
                            {"n_contacts", d["n_contacts"]},
                            {"packing_fraction", d["packing_fraction"]}};
        require_finite(e, base.figure.labels[i]);
        std::printf("%-24s N_L = %3zu, N_S = %3zu, p = %.4g, %zu contacts\n",
                    base.figure.labels[i].c_str(), heavy, configs.back().size() - heavy,
                    d["pressure"].get<double>(), d["n_contacts"].get<std::size_t>());
        packings.push_back(e);
    }
    nlohmann::json j = drawing_summary(name, base);
    j["packings"] = packings;
    j["wall_seconds"] = seconds_since(t0);
    open_out_dir(o.out);
    for (std::size_t i = 0; i < configs.size(); ++i)
        write_configuration(o.out + "/packing_" + std::to_string(i) + ".xyz", configs[i]);
    write_summary(o.out, j);
    plot("packings", o.out);
    return 0;
}

} // namespace grains
