// Scene validation: every bad input gets one clear error naming the file, the key and the limit;
// nothing is run and nothing is written. Checked through the library and through the CLI.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "io/scene_file.hpp"
#include "protocols/prepare_scene.hpp"
#include "protocols/scene.hpp"

using namespace grains;
namespace fs = std::filesystem;

namespace {

std::string device_with(const std::vector<std::string>& sets) {
    try {
        const Scene sc = parse_scene(builtin_device_scene(), "dev.toml", sets);
        const Snapshot s = build_snapshot(sc);
        choose_time_step(sc, s);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

struct BadCase {
    const char* name;
    std::vector<std::string> sets;
    std::vector<std::string> must_contain;
};

class BadScene : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScene, GivesOneClearError) {
    const BadCase c = GetParam();
    const std::string msg = device_with(c.sets);
    ASSERT_FALSE(msg.empty()) << c.name << " was accepted";
    EXPECT_EQ(msg.rfind("dev.toml", 0), 0u) << msg; // names the file first
    for (const std::string& part : c.must_contain)
        EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' missing in: " << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadScene,
    ::testing::Values(
        BadCase{"unknown_key", {"dynamics.dampin=0.1"}, {"unknown key 'dynamics.dampin'"}},
        BadCase{"unknown_table", {"foo.bar=1"}, {"unknown key 'foo.bar'"}},
        BadCase{"wrong_type", {"masses.ratio=\"ten\""}, {"masses.ratio", "must be a number"}},
        BadCase{"wrong_type_int", {"lattice.nx=6.5"}, {"lattice.nx", "integer"}},
        BadCase{"negative_mass",
                {"masses.m_small=-0.01"},
                {"masses.m_small", "must lie in [1e-100, 1e+100], got -0.01"}},
        BadCase{"zero_ratio",
                {"masses.ratio=0"},
                {"masses.ratio", "must lie in [1e-08, 1e+08], got 0"}},
        BadCase{"zero_size",
                {"lattice.sigma=0"},
                {"lattice.sigma", "must lie in [1e-06, 1e+06], got 0"}},
        BadCase{"bad_list",
                {"masses.pattern=list", "masses.list=[1.0, 2.0]"},
                {"masses.list", "one mass per grain (30)"}},
        BadCase{"negative_list_mass",
                {"masses.pattern=list",
                 "masses.list=[" +
                     std::string("1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,-1]")},
                {"masses.list", "> 0"}},
        BadCase{"lattice_does_not_fit", {"lattice.lx=5.5"}, {"lattice.lx", "does not fit", "6"}},
        BadCase{"walls_overlap", {"lattice.ly=4.3"}, {"lattice.ly", "overlap", "max_wall_overlap"}},
        BadCase{"odd_periodic", {"lattice.boundary=periodic"}, {"lattice.ny", "even"}},
        BadCase{"bad_boundary", {"lattice.boundary=sphere"}, {"lattice.boundary", "\"walls\""}},
        BadCase{"dt_above_limit",
                {"dynamics.dt=0.06", "dynamics.damping=0"},
                {"dynamics.dt", "stability limit", "0.05"}},
        BadCase{"overdamped_dt",
                {"dynamics.dt=0.01", "dynamics.damping=10"},
                {"dynamics.dt", "overdamped", "0.002"}},
        BadCase{"port_out_of_range", {"ports.input_column=6"}, {"ports.input_column", "[0, 5]"}},
        BadCase{"drive_without_omega", {"drive.omega=0"}, {"drive.omega", "> 0"}},
        BadCase{"bad_set_syntax", {"novalue"}, {"key=value"}}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Scene, BuiltinDeviceMatchesFileAndOverridesApply) {
    std::ifstream in(std::string(GRAINS_SOURCE_DIR) + "/scenes/device.toml");
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(ss.str(), builtin_device_scene());
    const Scene sc = parse_scene(builtin_device_scene(), "dev",
                                 {"dynamics.damping=0.05", "pressure.target=1e-3"});
    EXPECT_DOUBLE_EQ(sc.dynamics.damping, 0.05);
    EXPECT_DOUBLE_EQ(sc.pressure.target, 1e-3);
}

int run_cli(const std::string& args, std::string& err) {
    // ctest runs tests in parallel processes: each process has its own log.
    const fs::path log =
        fs::temp_directory_path() / ("grains_cli_test_" + std::to_string(getpid()) + ".log");
    const int rc = std::system(
        (std::string(GRAINS_BINARY) + " " + args + " 2>" + log.string() + " >/dev/null").c_str());
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    err = ss.str();
    return WEXITSTATUS(rc);
}

} // namespace

TEST(Cli, BadInputWritesNothingAndNamesTheKey) {
    const fs::path out =
        fs::temp_directory_path() / ("grains_cli_bad_out_" + std::to_string(getpid()));
    fs::remove_all(out);
    std::string err;
    const int rc = run_cli("run --set masses.ratio=-3 --out " + out.string(), err);
    EXPECT_EQ(rc, 2);
    EXPECT_NE(err.find("masses.ratio"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << "one error line: " << err;
    EXPECT_FALSE(fs::exists(out)) << "nothing may be written on bad input";
    EXPECT_EQ(run_cli("info /nonexistent/scene.toml", err), 2);
    EXPECT_NE(err.find("/nonexistent/scene.toml"), std::string::npos) << err;
}

TEST(Cli, InfoWritesSummaryWithRequiredFields) {
    const fs::path out =
        fs::temp_directory_path() / ("grains_cli_info_out_" + std::to_string(getpid()));
    fs::remove_all(out);
    std::string err;
    ASSERT_EQ(run_cli("info --out " + out.string(), err), 0) << err;
    std::ifstream in(out / "summary.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const char* k : {"n_grains", "n_contacts", "n_wall_contacts", "pressure",
                          "packing_fraction", "omega_max_estimate", "dt_stable", "scene"})
        EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_EQ(j["n_grains"], 30);
    EXPECT_EQ(j["n_contacts"], 90);
    EXPECT_EQ(j["n_wall_contacts"], 12);
    EXPECT_NEAR(j["pressure"].get<double>(), 0.1, 1e-6);
    EXPECT_EQ(j["scene"]["masses"]["ratio"], 10.0);
    fs::remove_all(out);
}

TEST(Cli, SpectrumWritesCsvAndSummary) {
    const fs::path out =
        fs::temp_directory_path() / ("grains_cli_spectrum_out_" + std::to_string(getpid()));
    fs::remove_all(out);
    std::string err;
    ASSERT_EQ(run_cli("spectrum --set pressure.target=0.032 --out " + out.string(), err), 0) << err;
    std::ifstream in(out / "summary.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const char* k : {"n_grains", "n_contacts", "pressure", "packing_fraction", "omega_max",
                          "gap_width", "gap_low", "gap_high", "max_residual", "wall_seconds"})
        EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_LT(j["max_residual"].get<double>(), 1e-10);
    EXPECT_TRUE(j["target_in_gap"].get<bool>()) << "omega = 14.9 lies in the gap at p = 0.032";
    std::ifstream csv(out / "spectrum.csv");
    int lines = 0;
    for (std::string l; std::getline(csv, l);)
        ++lines;
    EXPECT_EQ(lines, 61); // header + 2N modes
    fs::remove_all(out);
}
