// grains nkk FILE: N_kk of a configuration file, the knobbed-knobbed pairs whose Voronoi cells
// share an edge, and with --out DIR the same in DIR/summary.json.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "cli/commands.hpp"
#include "io/configuration_file.hpp"
#include "io/output.hpp"
#include "io/output_folder.hpp"
#include "protocols/number_text.hpp"
#include "voronoi_nkk.hpp"

namespace grains {

namespace {

nlohmann::json nkk_summary(const Configuration& c, const std::string& file) {
    VoronoiOptions opt;
    // The tolerance's length scale: the largest core (one size in the paper's mixtures).
    opt.sigma = 0.0;
    for (const ConfiguredGrain& g : c.grains)
        opt.sigma = std::max(opt.sigma, g.diameter);
    const std::vector<double> x = c.xs(), y = c.ys();
    VoronoiNkk r;
    VoronoiGraph graph;
    try {
        r = voronoi_nkk(x, y, c.box, c.knobbed(), opt);
        graph = voronoi_neighbours(x, y, c.box, opt);
    } catch (const std::invalid_argument& e) {
        throw ConfigurationError(shown(file, 200) + ": no Voronoi N_kk: " + e.what());
    }
    nlohmann::json j;
    j["n_grains"] = c.size();
    std::size_t knobbed = 0;
    for (const ConfiguredGrain& g : c.grains)
        knobbed += g.knobs > 0 ? 1 : 0;
    j["n_knobbed"] = knobbed;
    j["n_kk"] = r.n_kk;
    j["n_kk_over_n"] = static_cast<double>(r.n_kk) / static_cast<double>(c.size());
    j["pairs"] = nlohmann::json::array();
    for (const auto& [a, b] : r.kk_edges)
        j["pairs"].push_back({a, b});
    j["n_edges"] = r.n_edges;
    j["edges"] = nlohmann::json::array();
    for (const auto& [a, b] : graph.edges)
        j["edges"].push_back({a, b});
    j["edge_tolerance"] = opt.tolerance * opt.sigma;
    return j;
}

} // namespace

int cmd_nkk(const std::string& file, const CommonOptions& o) {
    // The configuration's own folder holds the result of the command that wrote it: nkk's
    // summary there would replace that result, the configuration with it.
    if (!o.out.empty()) {
        namespace fs = std::filesystem;
        std::error_code ec;
        const fs::path in = fs::absolute(file, ec).lexically_normal().parent_path();
        const fs::path out = fs::absolute(o.out, ec).lexically_normal();
        if (in == out && is_owned_output(fs::path(file).filename().string()) &&
            (holds_finished_summary(o.out) || !other_commands_result(o.out, {}).empty()))
            throw OutputError("--out " + o.out + " is the folder of " + file +
                              ", which holds the result of the command that wrote it: nkk's "
                              "summary would replace that result, " +
                              file + " with it; give nkk a folder of its own");
    }
    check_output(o); // an unusable --out is refused before the file is read
    const Configuration c = read_configuration(file);
    nlohmann::json j = nkk_summary(c, file);
    j["file"] = file;
    j["frames"] = c.frames;
    if (std::isfinite(c.time))
        j["time"] = c.time;
    std::string frame; // a trajectory: its last frame is counted
    if (c.frames > 1)
        frame = " (the last of " + std::to_string(c.frames) + " frames" +
                (std::isfinite(c.time) ? ", time " + number_text(c.time) + " time units"
                                       : std::string()) +
                ")";
    std::printf("%s%s: %zu grains, %zu knobbed\n", shown(file, 200).c_str(), frame.c_str(),
                c.size(), j["n_knobbed"].get<std::size_t>());
    j["wrapped_into_the_box"] = c.wrapped;
    if (c.wrapped > 0)
        std::printf("(%zu grain centre%s lay outside the periodic box and %s wrapped into it: the "
                    "same configuration)\n",
                    c.wrapped, c.wrapped == 1 ? "" : "s", c.wrapped == 1 ? "was" : "were");
    // The largest overlap of a grain with a wall (an edited file: grains moved into a wall).
    double overlap = 0.0;
    std::size_t at = 0;
    const char* wall = "";
    for (std::size_t i = 0; i < c.size(); ++i) {
        const ConfiguredGrain& g = c.grains[i];
        const double r = 0.5 * g.diameter;
        const std::pair<double, const char*> sides[] = {
            {c.box.periodic_y ? 0.0 : r - g.y, "bottom"},
            {c.box.periodic_y ? 0.0 : r - (c.box.Ly - g.y), "top"},
            {c.box.periodic_x ? 0.0 : r - g.x, "left"},
            {c.box.periodic_x ? 0.0 : r - (c.box.Lx - g.x), "right"}};
        for (const auto& [o, side] : sides)
            if (o > overlap) {
                overlap = o, at = i, wall = side;
            }
    }
    // Against the grains' own overlaps (Voronoi neighbours): in a packing at rest the walls
    // press as hard as the grains do, so a wall overlap three times theirs is no packing's.
    double pair_overlap = 0.0;
    for (const auto& e : j["edges"]) {
        const ConfiguredGrain &a = c.grains[e[0].get<std::size_t>()],
                              &b = c.grains[e[1].get<std::size_t>()];
        const double dx = c.box.image_dx(a.x - b.x), dy = c.box.image_dy(a.y - b.y);
        pair_overlap =
            std::max(pair_overlap, 0.5 * (a.diameter + b.diameter) - std::sqrt(dx * dx + dy * dy));
    }
    j["largest_wall_overlap"] = overlap;
    j["largest_neighbour_overlap"] = pair_overlap;
    if (overlap > std::max(0.02 * c.grains[at].diameter, 3.0 * pair_overlap))
        std::fprintf(stderr,
                     "grains: note: grain %zu (from 0) overlaps the %s wall by %s, %.0f%% of its "
                     "diameter and more than three times the largest overlap of two neighbours "
                     "(%s): no packing at rest, whose walls press as its grains do; N_kk counts "
                     "the grains where the file puts them\n",
                     at, wall, number_text(overlap).c_str(),
                     100.0 * overlap / c.grains[at].diameter, number_text(pair_overlap).c_str());
    std::printf("N_kk = %zu, N_kk/N = %.6g (of %zu Voronoi neighbour pairs)\n",
                j["n_kk"].get<std::size_t>(), j["n_kk_over_n"].get<double>(),
                j["n_edges"].get<std::size_t>());
    std::printf("pairs (grain indices from 0):%s", j["pairs"].empty() ? " none" : "");
    for (const auto& p : j["pairs"])
        std::printf(" %zu-%zu", p[0].get<std::size_t>(), p[1].get<std::size_t>());
    std::printf("\n");
    if (!o.out.empty()) {
        open_out_dir(o.out);
        keep_input(file); // a file it reads is never one it removes
        write_summary(o.out, j);
    }
    return 0;
}

} // namespace grains
