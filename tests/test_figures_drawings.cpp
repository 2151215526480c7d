// `grains nkk FILE` on placements with known counts and on bad files, and the drawing figures
// Knobs, EigenFreq and ThreePort end to end (small runs): their data checked against the knob
// geometry's closed form, the paper's mass counts and the device's contact count.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "helpers.hpp"
#include "io/configuration_file.hpp"
#include "model/knobbed_body.hpp"
#include "model/lattice.hpp"
#include "run_binary.hpp"

using namespace grains;
namespace fs = std::filesystem;

namespace {

int run_grains(const std::vector<std::string>& args, const fs::path& log) {
    return test_support::run_binary(GRAINS_BINARY, args, log);
}

std::string text_of(const fs::path& p) {
    return test_support::slurp(p);
}

nlohmann::json json_of(const fs::path& p) {
    return nlohmann::json::parse(text_of(p));
}

fs::path scratch(const std::string& name) {
    const fs::path d =
        fs::temp_directory_path() / ("grains_draw_" + std::to_string(getpid()) + "_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// A lattice as a configuration file, the grains in `knobbed` given 3 knobs.
void write_lattice(const fs::path& path, const Snapshot& s, const std::vector<bool>& knobbed) {
    Configuration c;
    c.box = s.box;
    for (std::size_t i = 0; i < s.size(); ++i)
        c.grains.push_back({knobbed[i] ? "K" : "S", s.x[i], s.y[i], s.diameter[i], s.mass[i], 0.0,
                            knobbed[i] ? 3 : 0});
    write_configuration(path.string(), c);
}

// The figure's PNG and SVG, each a whole file (the plot writes them last, after the data).
void expect_drawn(const fs::path& d, const std::string& name) {
    for (const char* ext : {".png", ".svg"}) {
        const fs::path f = d / (name + ext);
        ASSERT_TRUE(fs::exists(f)) << f;
        EXPECT_GT(fs::file_size(f), 1000u) << f;
    }
    EXPECT_NE(text_of(d / (name + ".svg")).find("</svg>"), std::string::npos);
}

} // namespace

TEST(NkkCommand, DeviceOfPatternDHasNoKnobbedContacts) {
    // The device's 9 light grains (pattern d) knobbed: each surrounded by heavy grains.
    const fs::path d = scratch("nkk_d");
    const Snapshot s = test::device_lattice(0.01, 10.0);
    std::vector<bool> light(s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
        light[i] = s.mass[i] < 0.05;
    write_lattice(d / "device.xyz", s, light);
    ASSERT_EQ(
        run_grains({"nkk", (d / "device.xyz").string(), "--out", (d / "o").string()}, d / "log"), 0)
        << text_of(d / "log");
    const nlohmann::json j = json_of(d / "o" / "summary.json");
    EXPECT_EQ(j["n_kk"], 0);
    EXPECT_EQ(j["n_knobbed"], 9);
    EXPECT_EQ(j["n_kk_over_n"].get<double>(), 0.0);
    EXPECT_TRUE(j["pairs"].empty());
    EXPECT_EQ(j["n_edges"], 78); // 6 per row in 5 rows, 12 between each of 4 row pairs
    EXPECT_EQ(j["edges"].size(), 78u);
    EXPECT_EQ(j["file"], (d / "device.xyz").string());
    EXPECT_NE(text_of(d / "log").find("N_kk = 0"), std::string::npos);
    fs::remove_all(d);
}

TEST(NkkCommand, HandCountedRowPlusOneGrain) {
    // Periodic 6 x 4 lattice: row 0 knobbed (a ring of 6 edges) and the grain at row 1, column
    // 2, over row-0 columns 2 and 3 (2 more): N_kk = 8, the pairs counted by hand.
    const fs::path d = scratch("nkk_row");
    const LatticeSpec l{6, 4, 1.0, false};
    const Snapshot s = hexagonal_lattice(l);
    std::vector<bool> k(s.size(), false);
    for (int c = 0; c < 6; ++c)
        k[lattice_index(l, 0, c)] = true;
    k[lattice_index(l, 1, 2)] = true;
    write_lattice(d / "row.xyz", s, k);
    ASSERT_EQ(run_grains({"nkk", (d / "row.xyz").string(), "--out", (d / "o").string()}, d / "log"),
              0)
        << text_of(d / "log");
    const nlohmann::json j = json_of(d / "o" / "summary.json");
    EXPECT_EQ(j["n_kk"], 8);
    EXPECT_DOUBLE_EQ(j["n_kk_over_n"].get<double>(), 8.0 / 24.0);
    const nlohmann::json want = {{0, 1}, {0, 5}, {1, 2}, {2, 3}, {2, 8}, {3, 4}, {3, 8}, {4, 5}};
    EXPECT_EQ(j["pairs"], want);
    EXPECT_EQ(j["n_edges"], 72); // 3 N on a periodic hexagonal lattice
    EXPECT_NE(text_of(d / "log").find("pairs (grain indices from 0): 0-1 0-5 1-2"),
              std::string::npos);
    fs::remove_all(d);
}

TEST(NkkCommand, RefusesBadFilesNamingFileAndLine) {
    const fs::path d = scratch("nkk_bad");
    const Snapshot s = test::device_lattice(0.01, 10.0);
    write_lattice(d / "good.xyz", s, std::vector<bool>(s.size(), false));
    std::string t = text_of(d / "good.xyz");
    // Line 5 (grain 2): a mass that is not a number.
    std::istringstream in(t);
    std::string out, l;
    for (int n = 1; std::getline(in, l); ++n) {
        if (n == 5) {
            std::istringstream f(l);
            std::vector<std::string> w;
            for (std::string x; f >> x;)
                w.push_back(x);
            w[6] = "heavy";
            l.clear();
            for (const auto& x : w)
                l += x + " ";
        }
        out += l + "\n";
    }
    std::ofstream(d / "bad.xyz") << out;
    EXPECT_EQ(run_grains({"nkk", (d / "bad.xyz").string(), "--out", (d / "o").string()}, d / "log"),
              2);
    EXPECT_NE(
        text_of(d / "log").find((d / "bad.xyz").string() + ":5: mass is not a number: 'heavy'"),
        std::string::npos)
        << text_of(d / "log");
    EXPECT_FALSE(fs::exists(d / "o")) << "nothing written for a refused file";
    // Well formed, but no Voronoi diagram: two grains at one point.
    Configuration two;
    two.box = Box{6.0, 4.0, true, false};
    two.grains = {{"S", 1.0, 1.0, 1.0, 1.0, 0.0, 0}, {"S", 1.0, 1.0, 1.0, 1.0, 0.0, 0}};
    write_configuration((d / "same.xyz").string(), two);
    EXPECT_EQ(run_grains({"nkk", (d / "same.xyz").string()}, d / "log"), 2);
    EXPECT_NE(text_of(d / "log").find((d / "same.xyz").string() + ": no Voronoi N_kk"),
              std::string::npos)
        << text_of(d / "log");
    EXPECT_EQ(run_grains({"nkk", (d / "none.xyz").string()}, d / "log"), 2);
    EXPECT_NE(text_of(d / "log").find("cannot read configuration"), std::string::npos);
    fs::remove_all(d);
}

TEST(FiguresDrawings, KnobsSitesFollowTheClosedForm) {
    const fs::path d = scratch("knobs");
    ASSERT_EQ(run_grains({"figure", "Knobs", "--out", (d / "o").string()}, d / "log"), 0)
        << text_of(d / "log");
    // knob_sites.csv: per n the core at the origin then n knobs of diameter (2/sqrt3 - 1) sigma
    // whose centres lie on the core's perimeter, 2 pi / n apart.
    std::ifstream in(d / "o" / "knob_sites.csv");
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "n_knobs,site,x,y,diameter");
    std::map<int, std::vector<std::vector<double>>> by_n;
    while (std::getline(in, line)) {
        std::vector<double> v;
        std::stringstream ss(line);
        for (std::string f; std::getline(ss, f, ',');)
            v.push_back(std::stod(f));
        by_n[static_cast<int>(v[0])].push_back(v);
    }
    const double dk = 2.0 / std::sqrt(3.0) - 1.0;
    for (const int n : {0, 3, 6}) {
        const auto& s = by_n[n];
        ASSERT_EQ(s.size(), static_cast<std::size_t>(n + 1)) << n;
        EXPECT_EQ(s[0][4], 1.0);
        for (int k = 1; k <= n; ++k) {
            EXPECT_NEAR(std::hypot(s[k][2], s[k][3]), 0.5, 1e-15);
            EXPECT_NEAR(s[k][4], dk, 1e-15);
            const double a0 = std::atan2(s[1][3], s[1][2]), a = std::atan2(s[k][3], s[k][2]);
            const double step = std::remainder(a - a0 - 2.0 * M_PI * (k - 1) / n, 2.0 * M_PI);
            EXPECT_NEAR(step, 0.0, 1e-14) << "n " << n << " knob " << k;
        }
    }
    const nlohmann::json j = json_of(d / "o" / "summary.json");
    EXPECT_NEAR(j["hole_fit_residual"].get<double>(), 0.0, 1e-15);
    expect_drawn(d / "o", "Knobs");
    fs::remove_all(d);
}

TEST(FiguresDrawings, EigenFreqPackingsHaveThePapersMassCounts) {
    const fs::path d = scratch("eigenfreq");
    ASSERT_EQ(run_grains({"figure", "EigenFreq", "--out", (d / "o").string()}, d / "log"), 0)
        << text_of(d / "log");
    const nlohmann::json j = json_of(d / "o" / "summary.json");
    ASSERT_EQ(j["packings"].size(), 4u);
    const int heavy_want[] = {0, 25, 50, 75}; // the caption's N_L of (a) to (d)
    for (std::size_t i = 0; i < 4; ++i) {
        const Configuration c =
            read_configuration((d / "o" / j["packings"][i]["file"].get<std::string>()).string());
        ASSERT_EQ(c.size(), 100u);
        int heavy = 0;
        for (const ConfiguredGrain& g : c.grains)
            heavy += g.mass > 0.05 ? 1 : 0; // m_S = 0.01, m_L = 0.1
        EXPECT_EQ(heavy, heavy_want[i]) << i;
        EXPECT_EQ(j["packings"][i]["n_heavy"], heavy_want[i]);
        EXPECT_NEAR(j["packings"][i]["pressure"].get<double>(), 1e-3, 1e-3 * 1e-3);
    }
    expect_drawn(d / "o", "EigenFreq");
    fs::remove_all(d);
}

TEST(FiguresDrawings, ThreePortCountsContactsAndTheirBreaking) {
    // (a): 78 grain-grain contacts (6 per row, 12 between rows) and 12 wall contacts = 90 at
    // both pressures. (b): a drive far below the overlap (Delta ~ 6e-7 at p = 1e-6) breaks none;
    // the paper's A0 = 1e-6 (above the overlap) breaks some.
    const fs::path d = scratch("threeport");
    ASSERT_EQ(run_grains({"figure", "ThreePort", "--set", "run.periods=20", "--set",
                          "drive.amplitude=1e-9", "--out", (d / "small").string()},
                         d / "log"),
              0)
        << text_of(d / "log");
    const nlohmann::json j = json_of(d / "small" / "summary.json");
    ASSERT_EQ(j["a"].size(), 2u);
    for (const auto& a : j["a"])
        EXPECT_EQ(a["n_contacts"], 90);
    EXPECT_EQ(j["b"]["n_contacts_undriven"], 90);
    EXPECT_EQ(j["b"]["max_broken"], 0);
    EXPECT_EQ(j["b"]["ever_broken"], 0);
    EXPECT_EQ(j["b"]["samples"], 20 * 16);
    expect_drawn(d / "small", "ThreePort");

    ASSERT_EQ(run_grains({"figure", "ThreePort", "--set", "run.periods=60", "--out",
                          (d / "paper").string()},
                         d / "log"),
              0)
        << text_of(d / "log");
    const nlohmann::json k = json_of(d / "paper" / "summary.json");
    EXPECT_GT(k["b"]["max_broken"].get<int>(), 0);
    // The snapshot's contacts are the undriven ones less those broken, plus any new ones.
    const Configuration snap = read_configuration((d / "paper" / "snapshot.xyz").string());
    EXPECT_EQ(snap.size(), 30u);
    std::ifstream broken(d / "paper" / "broken.csv");
    std::size_t rows = 0;
    for (std::string l; std::getline(broken, l);)
        ++rows;
    EXPECT_EQ(rows, 1u + k["b"]["max_broken"].get<std::size_t>());
    fs::remove_all(d);
}

TEST(FiguresDrawings, ThreePortIsTheSameOnOneAndTwoThreads) {
    const fs::path d = scratch("threeport_threads");
    for (const char* th : {"1", "2"})
        ASSERT_EQ(run_grains({"figure", "ThreePort", "--set", "run.periods=30", "--threads", th,
                              "--out", (d / th).string()},
                             d / "log"),
                  0)
            << text_of(d / "log");
    for (const char* f : {"snapshot.xyz", "outline_0.xyz", "outline_1.xyz", "broken.csv",
                          "broken_timeline.csv", "contacts_0.csv", "snapshot_contacts.csv"})
        EXPECT_EQ(text_of(d / "1" / f), text_of(d / "2" / f)) << f;
    EXPECT_EQ(json_of(d / "1" / "summary.json")["b"], json_of(d / "2" / "summary.json")["b"]);
    fs::remove_all(d);
}
