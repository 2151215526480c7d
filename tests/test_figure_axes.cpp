// Figures from the resolved scene: axis labels and units from the schema rows, titles whose
// {key} fields are the resolved values (true after --set), plot kinds refused where they do not
// fit the data, a user's own figure scene through `grains figure --scene FILE`, and the
// random-placement N_kk against enumeration of every placement.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/checks.hpp"
#include "io/figure_axes.hpp"
#include "io/scene_file.hpp"
#include "random_placement.hpp"
#include "run_binary.hpp"
#include "voronoi_nkk.hpp"

using namespace grains;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
    const fs::path d =
        fs::temp_directory_path() / ("grains_axes_" + std::to_string(getpid()) + "_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string paper_scene(const std::string& name) {
    return read_scene_file(std::string(GRAINS_SOURCE_DIR) + "/scenes/paper/" + name + ".toml");
}

// The error of parsing `text`, "" when it parses.
std::string refusal(const std::string& text, const std::vector<std::string>& sets = {}) {
    try {
        parse_scene(text, "s.toml", sets);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

// Every K-subset of 0..n-1, in lexicographic order, to f.
template <class F> void each_subset(std::size_t n, std::size_t k, F f) {
    std::vector<std::size_t> c(k);
    for (std::size_t i = 0; i < k; ++i)
        c[i] = i;
    while (true) {
        f(c);
        std::size_t i = k;
        while (i > 0 && c[i - 1] == n - k + i - 1)
            --i;
        if (i == 0)
            return;
        ++c[i - 1];
        for (std::size_t j = i; j < k; ++j)
            c[j] = c[j - 1] + 1;
    }
}

} // namespace

TEST(FigureAxes, LabelsCarryTheSchemaSymbolAndUnit) {
    const nlohmann::json w = axis_json("drive.omega");
    EXPECT_EQ(w["key"], "drive.omega");
    EXPECT_NE(w["label"].get<std::string>().find(R"($\omega_0$)"), std::string::npos) << w;
    EXPECT_NE(w["label"].get<std::string>().find(R"([$\sqrt{\epsilon/m\sigma^2}$])"),
              std::string::npos)
        << w;
    EXPECT_EQ(axis_json("pressure.target")["unit"], R"($\epsilon/\sigma^2$)");
    EXPECT_EQ(axis_json("dynamics.damping")["unit"], R"(mass / time = $\sqrt{m\epsilon}/\sigma$)");
    // A pure number has no bracket; a key never shows as its dotted name.
    EXPECT_EQ(axis_json("masses.ratio")["label"], R"(mass ratio $m_L/m_S$)");
    for (const char* k : {"drive.amplitude", "pressure.target", "dynamics.damping", "masses.ratio",
                          "pressure.control_delta", "gain.p_off", "knobs.n"})
        EXPECT_EQ(axis_json(k)["label"].get<std::string>().find(k), std::string::npos) << k;
}

TEST(FigureAxes, TitleFieldsAreTheResolvedValues) {
    toml::table t = toml::parse("a = 6\nb = 1e-6\n[c]\nd = \"cooling\"\ne = 0.05\n");
    EXPECT_EQ(fill_title("{a} ICs, b = {b}, {c.d} at {c.e}; {{x}}", t),
              "6 ICs, b = 1e-6, cooling at 0.05; {x}");
    EXPECT_THROW(fill_title("{nope}", t), std::invalid_argument);
    EXPECT_THROW(fill_title("{a", t), std::invalid_argument);
    EXPECT_THROW(fill_title("a}", t), std::invalid_argument);
}

TEST(FigureAxes, PaperTitlesStayTrueAfterSet) {
    const std::string nkk = paper_scene("NkkvsT");
    EXPECT_NE(parse_scene(nkk, "NkkvsT.toml").figure.title.find("50 ICs"), std::string::npos);
    const Scene six =
        parse_scene(nkk, "NkkvsT.toml", {"crystallize.initial_conditions=6", "knobs.count=12"});
    EXPECT_NE(six.figure.title.find("6 ICs"), std::string::npos) << six.figure.title;
    EXPECT_NE(six.figure.title.find("12 knobbed"), std::string::npos) << six.figure.title;
    const Scene kc = parse_scene(paper_scene("Knobs_config"), "Knobs_config.toml", {"knobs.n=6"});
    EXPECT_NE(kc.figure.title.find("with 6 knobs"), std::string::npos) << kc.figure.title;
    // Every paper title is filled: no brace is left.
    for (const auto& e : fs::directory_iterator(std::string(GRAINS_SOURCE_DIR) + "/scenes/paper")) {
        const Scene sc = parse_scene(read_scene_file(e.path().string()), e.path().string());
        EXPECT_EQ(sc.figure.title.find('{'), std::string::npos) << e.path();
    }
}

TEST(FigureAxes, TitleNamingNoKeyIsRefused) {
    const std::string e = refusal("[figure]\nkind = \"spectra\"\ntitle = \"{drive.omgea}\"\n");
    EXPECT_NE(e.find("figure.title"), std::string::npos) << e;
    EXPECT_NE(e.find("drive.omgea"), std::string::npos) << e;
}

TEST(FigureAxes, PlotKindThatDoesNotFitIsRefusedBeforeAnyRun) {
    const std::string base = "[figure]\nkind = \"gain_sweep\"\nvalues = \"14:15:3\"\n";
    std::string e = refusal(base + "over = \"drive.omega\"\nplot = \"gain_ratio\"\n");
    EXPECT_NE(e.find("figure.plot"), std::string::npos) << e;
    EXPECT_NE(e.find("figure.over = \"pressure.target\", got \"drive.omega\""), std::string::npos)
        << e;
    e = refusal(base + "over = \"drive.omega\"\nplot = \"gain_ratio_pon\"\n");
    EXPECT_NE(e.find("pressure.target"), std::string::npos) << e;
    EXPECT_EQ(refusal(base + "over = \"pressure.target\"\nplot = \"gain_ratio\"\n"), "");
    e = refusal("[figure]\nkind = \"spectra\"\nplot = \"gain_curves\"\n");
    EXPECT_NE(e.find("figure.kind = \"gain_sweep\""), std::string::npos) << e;
    // The paper's own dGdp_mRatio_2 draws gain_ratio over pressure.target: it stays accepted,
    // and the same scene over drive.omega is refused.
    EXPECT_EQ(refusal(paper_scene("dGdp_mRatio_2")), "");
    EXPECT_NE(refusal(paper_scene("dGdp_mRatio_2"), {"figure.over=drive.omega"}), "");
}

TEST(RandomPlacement, ClosedFormIsTheMeanOverEveryPlacement) {
    // A small periodic packing's Voronoi graph (a perturbed 4 x 4 hexagonal patch) and every
    // choice of K knobbed grains: the mean N_kk is E K (K - 1) / (N (N - 1)) exactly.
    std::vector<double> x, y;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
            x.push_back(c + 0.5 * (r % 2) + 0.07 * ((r * 7 + c * 3) % 5 - 2) / 2.0);
            y.push_back(0.8660254 * r + 0.05 * ((r * 3 + c * 5) % 4 - 1.5));
        }
    const Box box{4.0, 4 * 0.8660254, true, true};
    const VoronoiGraph g = voronoi_neighbours(x, y, box);
    const std::size_t n = x.size();
    ASSERT_GT(g.n_edges(), n);
    for (const std::size_t k : {0u, 1u, 2u, 5u, 9u, 16u}) {
        double sum = 0.0;
        long count = 0;
        each_subset(n, k, [&](const std::vector<std::size_t>& c) {
            std::vector<bool> knobbed(n, false);
            for (std::size_t i : c)
                knobbed[i] = true;
            sum += static_cast<double>(knobbed_pairs(g, knobbed).n_kk);
            ++count;
        });
        EXPECT_NEAR(sum / static_cast<double>(count), random_placement_nkk(g.n_edges(), n, k),
                    1e-12 * static_cast<double>(g.n_edges()))
            << "K = " << k << ", " << count << " placements";
    }
}

TEST(FigureScene, UsersOwnSceneThroughTheSceneOption) {
    const fs::path d = scratch("custom");
    {
        std::ofstream f(d / "my_spectra.toml");
        f << "[lattice]\nnx = 4\nny = 4\n[pressure]\ntarget = 0.01\n"
             "[figure]\nkind = \"spectra\"\ntitle = \"{lattice.nx} x {lattice.ny} at p = "
             "{pressure.target}\"\nvariants = [[\"masses.ratio=1\"], [\"masses.ratio=3\"]]\n"
             "labels = [\"equal masses\", \"m_L/m_S = 3\"]\n";
    }
    const std::string bin = GRAINS_BINARY;
    ASSERT_EQ(
        test_support::run_binary(bin,
                                 {"figure", "--scene", (d / "my_spectra.toml").string(), "--set",
                                  "pressure.target=0.02", "--out", (d / "o").string()},
                                 d / "log"),
        0)
        << test_support::slurp(d / "log");
    const nlohmann::json j = nlohmann::json::parse(test_support::slurp(d / "o" / "summary.json"));
    EXPECT_EQ(j["title"], "4 x 4 at p = 0.02");
    EXPECT_EQ(j["figure"], "my_spectra");
    EXPECT_TRUE(fs::exists(d / "o" / "my_spectra.png"));
    EXPECT_TRUE(fs::exists(d / "o" / "my_spectra.svg"));
    // A NAME and --scene at once, and a path as NAME, are refused before any work.
    EXPECT_NE(
        test_support::run_binary(bin,
                                 {"figure", "AllPart_w", "--scene",
                                  (d / "my_spectra.toml").string(), "--out", (d / "o2").string()},
                                 d / "log2"),
        0);
    EXPECT_NE(test_support::slurp(d / "log2").find("not both"), std::string::npos);
    EXPECT_FALSE(fs::exists(d / "o2"));
    EXPECT_NE(test_support::run_binary(
                  bin, {"figure", (d / "my_spectra.toml").string(), "--out", (d / "o3").string()},
                  d / "log3"),
              0);
    EXPECT_FALSE(fs::exists(d / "o3"));
    fs::remove_all(d);
}

// A user's figure is named as the paper's are: after the scene's own `name`, else the file's
// stem with every byte outside [A-Za-z0-9_-] as '_'; never "figure" for a stem with a dot.
TEST(FigureScene, UsersFigureIsNamedAfterTheScenesNameOrItsStem) {
    const fs::path d = scratch("named");
    const std::string body =
        "[lattice]\nnx = 4\nny = 4\n[pressure]\ntarget = 0.01\n"
        "[figure]\nkind = \"spectra\"\ntitle = \"t\"\nvariants = [[\"masses.ratio=1\"]]\n"
        "labels = [\"equal masses\"]\n";
    {
        std::ofstream(d / "my fig.v2.toml") << body;
        std::ofstream(d / "other.toml") << "name = \"gap vs ratio\"\n" << body;
    }
    const std::string bin = GRAINS_BINARY;
    for (const auto& [file, want] :
         {std::pair{"my fig.v2.toml", "my_fig_v2"}, std::pair{"other.toml", "gap_vs_ratio"}}) {
        const fs::path out = d / (std::string(want) + "_out");
        ASSERT_EQ(
            test_support::run_binary(
                bin, {"figure", "--scene", (d / file).string(), "--out", out.string()}, d / "log"),
            0)
            << test_support::slurp(d / "log");
        const nlohmann::json j = nlohmann::json::parse(test_support::slurp(out / "summary.json"));
        EXPECT_EQ(j["figure"], want) << file;
        EXPECT_TRUE(fs::exists(out / (std::string(want) + ".png"))) << file;
        EXPECT_TRUE(fs::exists(out / (std::string(want) + ".svg"))) << file;
        EXPECT_FALSE(fs::exists(out / "figure.png")) << file;
        EXPECT_NE(test_support::slurp(d / "log").find("figure " + std::string(want) + " ->"),
                  std::string::npos)
            << test_support::slurp(d / "log");
    }
    fs::remove_all(d);
}
