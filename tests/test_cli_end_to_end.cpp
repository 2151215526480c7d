// The command line end to end on small scenes: each command's exit status, summary.json keys
// and CSV columns; the trajectory read back; --threads 2 writes the same files as --threads 1
// (byte for byte for data, and summary.json equal once wall times are removed).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "measurements/measurements.hpp"
#include "run_binary.hpp"

namespace fs = std::filesystem;

extern char** environ;

namespace {

int run_cli(const std::vector<std::string>& args, const fs::path& log) {
    return test_support::run_binary(GRAINS_BINARY, args, log);
}

using test_support::slurp;

std::string first_line(const fs::path& p) {
    std::ifstream in(p);
    std::string l;
    std::getline(in, l);
    return l;
}

// A fresh folder of this test process (tests run in parallel under ctest).
fs::path scratch(const std::string& name) {
    const fs::path d =
        fs::temp_directory_path() / ("grains_e2e_" + std::to_string(getpid()) + "_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// summary.json without what legitimately differs between runs: wall times and thread counts.
nlohmann::json without_timing(nlohmann::json j) {
    if (j.is_object()) {
        nlohmann::json o = nlohmann::json::object();
        for (auto& [k, v] : j.items()) {
            if (k.find("seconds") != std::string::npos || k.find("ns_per") != std::string::npos ||
                k.find("per_second") != std::string::npos || k == "threads" || k == "timing")
                continue;
            o[k] = without_timing(v);
        }
        return o;
    }
    if (j.is_array()) {
        nlohmann::json a = nlohmann::json::array();
        for (auto& v : j)
            a.push_back(without_timing(v));
        return a;
    }
    return j;
}

// A CSV without its wall-time columns (the header names them: "...seconds").
std::string without_timing_columns(const std::string& csv) {
    std::istringstream in(csv);
    std::string line, out;
    std::vector<bool> keep;
    while (std::getline(in, line)) {
        std::vector<std::string> cells;
        std::stringstream ls(line);
        for (std::string c; std::getline(ls, c, ',');)
            cells.push_back(c);
        if (keep.empty())
            for (const std::string& c : cells)
                keep.push_back(c.find("seconds") == std::string::npos);
        for (std::size_t k = 0; k < cells.size(); ++k)
            if (k >= keep.size() || keep[k])
                out += cells[k] + ",";
        out += "\n";
    }
    return out;
}

nlohmann::json read_json(const fs::path& p) {
    return nlohmann::json::parse(slurp(p));
}

// Runs one command with 1 and with 2 threads into separate folders; expects exit 0, the same
// data files byte for byte and the same summary.json up to timing. Returns the 1-thread folder.
fs::path run_both(const std::string& name, std::vector<std::string> args) {
    const fs::path base = scratch(name);
    for (const char* t : {"1", "2"}) {
        std::vector<std::string> a = args;
        a.insert(a.end(), {"--threads", t, "--out", (base / t).string()});
        const int rc = run_cli(a, base / (std::string("log") + t));
        EXPECT_EQ(rc, 0) << name << " threads " << t << ": "
                         << slurp(base / (std::string("log") + t));
    }
    for (const auto& e : fs::recursive_directory_iterator(base / "1")) {
        if (!e.is_regular_file())
            continue;
        const fs::path rel = fs::relative(e.path(), base / "1");
        const fs::path other = base / "2" / rel;
        EXPECT_TRUE(fs::exists(other)) << name << ": " << rel << " only with 1 thread";
        if (rel.extension() == ".csv") {
            EXPECT_EQ(without_timing_columns(slurp(e.path())), without_timing_columns(slurp(other)))
                << name << ": " << rel << " differs";
        } else if (rel.extension() == ".xyz") {
            EXPECT_EQ(slurp(e.path()), slurp(other)) << name << ": " << rel << " differs";
        } else if (rel.extension() == ".json") {
            nlohmann::json a = read_json(e.path()), b = read_json(other);
            // A checkpoint's checksum covers its parts' timing fields too.
            if (rel.filename().string().find("_checkpoint") != std::string::npos) {
                a.erase("checksum");
                b.erase("checksum");
            }
            EXPECT_EQ(without_timing(a), without_timing(b))
                << name << ": " << rel << " differs beyond timing";
        }
    }
    return base / "1";
}

} // namespace

namespace {

// A sweep.csv as rows of named cells (text; the status column is text).
std::vector<std::map<std::string, std::string>> read_sweep(const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::string> head;
    std::vector<std::map<std::string, std::string>> out;
    for (std::string line; std::getline(in, line);) {
        std::vector<std::string> cells;
        std::stringstream ls(line);
        for (std::string c; std::getline(ls, c, ',');)
            cells.push_back(c);
        if (head.empty()) {
            head = cells;
            continue;
        }
        EXPECT_EQ(cells.size(), head.size()) << line;
        std::map<std::string, std::string> row;
        for (std::size_t k = 0; k < head.size() && k < cells.size(); ++k)
            row[head[k]] = cells[k];
        out.push_back(row);
    }
    return out;
}

double num(const std::map<std::string, std::string>& row, const std::string& k) {
    const auto it = row.find(k);
    EXPECT_NE(it, row.end()) << "no column " << k;
    return it == row.end() ? NAN : std::stod(it->second);
}

} // namespace

TEST(CliEndToEnd, GainWritesAmplitudesErrorsAndSpectra) {
    const fs::path d =
        run_both("gain", {"gain", "--set", "gain.periods=300", "--set", "gain.record=true"});
    const nlohmann::json j = read_json(d / "summary.json");
    for (const char* k : {"on", "off", "gain_ratio", "gain_ratio_error", "scene", "version"})
        EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_FALSE(j.contains("gain")) << "the on state's fields live under 'on' only";
    for (const char* k : {"gain", "error_estimate", "error_parts", "F1_amplitude", "F3_amplitude",
                          "gain_linear", "a0_break_linear", "wall_seconds"})
        EXPECT_TRUE(j["on"].contains(k)) << k;
    EXPECT_NEAR(j["on"]["F3_amplitude"].get<double>(), 1e-6, 2e-8) << "|u3| is the drive amplitude";
    EXPECT_EQ(first_line(d / "fourier_on.csv"), "omega,F1,F3");
    EXPECT_EQ(first_line(d / "fourier_off.csv"), "omega,F1,F3");
    // The spectra are amplitudes: the drive A0 sin(omega0 t) over whole periods reads A0 on its
    // bin, and the output's bin reads |u1| = G A0 (the closed form of a sine on a DFT bin).
    double peak = 0.0, f1 = 0.0;
    for (const auto& row : read_sweep(d / "fourier_on.csv"))
        if (num(row, "F3") > peak) {
            peak = num(row, "F3");
            f1 = num(row, "F1");
        }
    EXPECT_NEAR(peak, 1e-6, 1e-9);
    EXPECT_NEAR(f1, j["on"]["F1_amplitude"].get<double>(), 1e-3 * f1);
}

// A spectrum whose widest spacing is below analysis.gap_threshold has no band gap, and its line
// says so (a uniform lattice's 0.19 read as "widest gap 0.19"); the device's gap is named.
TEST(CliEndToEnd, ASpacingBelowTheGapThresholdIsNoBandGap) {
    const fs::path d = scratch("no_gap");
    std::ofstream(d / "uniform.toml") << "name = \"uniform\"\n";
    ASSERT_EQ(run_cli({"spectrum", (d / "uniform.toml").string(), "--no-plot"}, d / "log"), 0)
        << slurp(d / "log");
    EXPECT_NE(slurp(d / "log").find("no band gap (the widest spacing, 0.189"), std::string::npos)
        << slurp(d / "log");
    EXPECT_EQ(slurp(d / "log").find("widest gap"), std::string::npos) << slurp(d / "log");
    ASSERT_EQ(run_cli({"spectrum", "--no-plot"}, d / "log2"), 0) << slurp(d / "log2");
    EXPECT_NE(slurp(d / "log2").find("widest gap 7.93973"), std::string::npos) << slurp(d / "log2");
    fs::remove_all(d);
}

// Progress and warnings share stderr: --quiet drops the bars and the finished points' lines and
// keeps every warning, so `2>log` holds what must be read.
TEST(CliEndToEnd, QuietDropsTheProgressAndKeepsTheWarnings) {
    const fs::path d = scratch("quiet");
    // A drive far below the output's floor: G is not determined, which stderr warns of.
    ASSERT_EQ(
        run_cli({"gain", "--set", "drive.amplitude=1e-20", "--set", "gain.periods=100", "--quiet"},
                d / "log"),
        0);
    const std::string gain = slurp(d / "log");
    EXPECT_EQ(gain.find("ETA"), std::string::npos) << gain;
    EXPECT_NE(gain.find("grains: warning: the on state's gain error"), std::string::npos) << gain;
    for (const char* quiet : {"--quiet", ""}) {
        std::vector<std::string> args = {
            "sweep",     "--measure",   "gain",
            "--over",    "drive.omega", "--values",
            "14,15",     "--set",       "gain.periods=100",
            "--no-plot", "--out",       (d / (*quiet ? "q" : "v")).string()};
        if (*quiet)
            args.push_back(quiet);
        ASSERT_EQ(run_cli(args, d / "log2"), 0);
        const std::string sweep = slurp(d / "log2");
        EXPECT_EQ(sweep.find("ETA") == std::string::npos, *quiet != 0) << sweep;
        EXPECT_EQ(sweep.find("point 1 of 2 finished:") == std::string::npos, *quiet != 0) << sweep;
    }
    EXPECT_EQ(without_timing_columns(slurp(d / "q" / "sweep.csv")),
              without_timing_columns(slurp(d / "v" / "sweep.csv")));
    // The plot script's "plot: wrote" lines are progress too; the figure is drawn all the same.
    for (const char* quiet : {"--quiet", ""}) {
        std::vector<std::string> args = {"spectrum", "--out",
                                         (d / (*quiet ? "sq" : "sv")).string()};
        if (*quiet)
            args.push_back(quiet);
        ASSERT_EQ(run_cli(args, d / "log3"), 0) << slurp(d / "log3");
        const std::string log = slurp(d / "log3");
        if (log.find("no figure drawn") != std::string::npos)
            continue; // no matplotlib here
        EXPECT_EQ(log.find("plot: wrote") == std::string::npos, *quiet != 0) << log;
        EXPECT_TRUE(fs::exists(d / (*quiet ? "sq" : "sv") / "spectrum.png"));
    }
    fs::remove_all(d);
}

// grains with its stdout on `out_fd` (a pipe's write end) or, where it is -1, opened from
// `out_path`, and its stderr into `err`: the raw wait status.
int run_with_stdout(const std::vector<std::string>& args, int out_fd, const char* out_path,
                    const fs::path& err) {
    const int status =
        test_support::spawn_and_wait(GRAINS_BINARY, args, [&](posix_spawn_file_actions_t& fa) {
            if (out_fd >= 0)
                posix_spawn_file_actions_adddup2(&fa, out_fd, 1);
            else
                posix_spawn_file_actions_addopen(&fa, 1, out_path, O_WRONLY, 0);
            posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                             0644);
        });
    if (out_fd >= 0)
        close(out_fd);
    return status;
}

// A reader that leaves early (`grains gain | head`) killed the run before its files were
// written, without a word. Now the run goes on (SIGPIPE ignored), writes them whole, exits 0
// and says on stderr that the printed output was cut. The pipe's read end is closed before the
// run starts, so every write to stdout fails.
TEST(CliEndToEnd, AClosedStdoutCutsThePrintedOutputNotTheRun) {
    const fs::path d = scratch("sigpipe");
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    close(fds[0]);
    int status = run_with_stdout({"gain", "--set", "gain.periods=100", "--out", (d / "o").string()},
                                 fds[1], nullptr, d / "err");
    const std::string err = slurp(d / "err");
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status) << "\n" << err;
    EXPECT_EQ(WEXITSTATUS(status), 0) << err;
    EXPECT_TRUE(fs::exists(d / "o" / "summary.json"));
    EXPECT_NE(err.find("the printed output was cut"), std::string::npos) << err;
    // A stdout that is a file that cannot be written (a full disk) is a failed output.
    status = run_with_stdout({"info"}, -1, "/dev/full", d / "err2");
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 4) << slurp(d / "err2");
    EXPECT_NE(slurp(d / "err2").find("writing to stdout failed"), std::string::npos);
    fs::remove_all(d);
}

TEST(CliEndToEnd, GainRatioOfAnOutputThatNeverMovedIsRefused) {
    // Far above the band neither output moves: G = 0, and a ratio 0 / 0 has no meaning. One
    // line names the state, its G and the linear response's; nothing is written.
    const fs::path d = scratch("gain_far_above_band");
    const fs::path out = d / "out";
    const int rc = run_cli(
        {"gain", "--set", "drive.omega=1e9", "--set", "gain.periods=50", "--out", out.string()},
        d / "log");
    EXPECT_NE(rc, 0);
    const std::string log = slurp(d / "log");
    EXPECT_NE(log.find("state's output did not move (G = 0 +- "), std::string::npos) << log;
    EXPECT_NE(log.find("the linear response gives"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(out / "summary.json"));
    fs::remove_all(d);
}

// A gain whose error is larger than itself (b = 1e3 swallows the drive: |u1| ~ 1e-19 over a
// window that resolves 1e-15) is printed with a warning that it was not measured.
TEST(CliEndToEnd, AGainBelowItsOwnErrorIsSaidNotToBeDetermined) {
    const fs::path d = scratch("gain_undetermined");
    ASSERT_EQ(run_cli({"gain", "--set", "dynamics.damping=1e3", "--set", "gain.periods=100",
                       "--set", "gain.p_off=0"},
                      d / "log"),
              0);
    const std::string log = slurp(d / "log");
    EXPECT_NE(log.find("the on state's gain error"), std::string::npos) << log;
    EXPECT_NE(log.find("that G is not determined"), std::string::npos) << log;
    EXPECT_NE(log.find("(not determined: the error is not below G)"), std::string::npos) << log;
    ASSERT_EQ(run_cli({"gain", "--set", "gain.periods=300", "--set", "gain.p_off=0"}, d / "log2"),
              0);
    EXPECT_EQ(slurp(d / "log2").find("not determined"), std::string::npos) << slurp(d / "log2");
    // The same in a sweep: a drive far below the output's floor (|u1| ~ 1e-19 whatever A0)
    // gives digits with an error above them; its row says so (column and note) and summary.json
    // carries it, while a drive that is resolved is determined in every column.
    ASSERT_EQ(run_cli({"sweep", "--measure", "gain", "--over", "drive.amplitude", "--values",
                       "1e-20,1e-6", "--set", "gain.periods=300", "--no-plot", "--out",
                       (d / "sw").string()},
                      d / "log3"),
              0);
    const auto rows = read_sweep(d / "sw" / "sweep.csv");
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(rows[0].at("determined"), "0");
    EXPECT_EQ(rows[0].at("off_determined"), "0");
    EXPECT_EQ(rows[0].at("ratio_determined"), "0");
    EXPECT_GE(std::stod(rows[0].at("error_estimate")), std::stod(rows[0].at("gain")));
    for (const char* c : {"determined", "off_determined", "ratio_determined"})
        EXPECT_EQ(rows[1].at(c), "1") << c;
    EXPECT_NE(slurp(d / "log3").find("on G, off G and ratio not determined (error >= value)"),
              std::string::npos)
        << slurp(d / "log3");
    EXPECT_NE(slurp(d / "log3")
                  .find("grains: warning: 1 of 2 points have a G or ratio whose "
                        "error is not below it (not determined) at "
                        "drive.amplitude = 1e-20"),
              std::string::npos)
        << slurp(d / "log3");
    const nlohmann::json sj = read_json(d / "sw" / "summary.json");
    EXPECT_FALSE(sj["points"][0]["determined"].get<bool>()) << sj["points"][0].dump();
    fs::remove_all(d);
}

TEST(CliEndToEnd, SwitchWritesWindowsAndTimes) {
    const fs::path d =
        run_both("switch",
                 {"switch", "--set", "switch.before_periods=60", "--set", "switch.after_periods=60",
                  "--set", "switch.window_periods=5", "--set", "dynamics.damping=0.01"});
    const nlohmann::json j = read_json(d / "summary.json");
    for (const char* k : {"F1_on", "F1_off", "t_s1_periods", "t_s2_periods",
                          "fixed_network_fell_back_on_to_off", "fixed_network_fell_back_off_to_on"})
        EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_GT(j["F1_on"].get<double>(), j["F1_off"].get<double>());
    EXPECT_TRUE(j["switches"].get<bool>());
    EXPECT_EQ(first_line(d / "switch.csv"), "t_minus_tstar_periods,F1_on_to_off,F1_off_to_on");
}

// At b = 0.1 the on state's F1 is below the off state's: nothing switches, and the switching
// times (crossings between two near-equal levels) are flagged in summary.json and on stderr.
TEST(CliEndToEnd, ASwitchWhoseOnIsNotAboveOffIsFlagged) {
    const fs::path d = scratch("switch_none");
    ASSERT_EQ(run_cli({"switch", "--set", "dynamics.damping=0.1", "--threads", "1", "--out",
                       (d / "o").string()},
                      d / "log"),
              0)
        << slurp(d / "log");
    const nlohmann::json j = read_json(d / "o" / "summary.json");
    EXPECT_LE(j["F1_on"].get<double>(), j["F1_off"].get<double>());
    EXPECT_FALSE(j["switches"].get<bool>());
    // No switching time where nothing switches: null, its errors and resolution too (never a
    // number that reads as a time), the crossing kept apart.
    for (const char* k : {"t_s1", "t_s2"}) {
        const std::string n = k;
        for (const char* f : {"_periods", "_error_periods", "_error_lower_periods",
                              "_error_upper_periods", "_resolved"})
            EXPECT_TRUE(j[n + f].is_null()) << n << f << ": " << j[n + f];
        EXPECT_TRUE(j.contains(n + "_crossing_without_switch_periods")) << n;
        EXPECT_TRUE(j.contains(n + "_first_crossing_periods")) << n;
    }
    EXPECT_NE(slurp(d / "log").find("nothing switches"), std::string::npos) << slurp(d / "log");
    fs::remove_all(d);
}

// Driven far above the band (omega0 = 1e3), both levels lie at the noise floor and their ratio
// (3.2) is within their errors (92% and 220%): no threshold lies between them, so there are no
// switching times (the crossings kept apart), as at b = 0, and the line and stderr say why.
TEST(CliEndToEnd, ASwitchWhoseLevelsAreNotToldApartHasNoTimes) {
    const fs::path d = scratch("switch_noise");
    ASSERT_EQ(run_cli({"switch", "--set", "drive.omega=1e3", "--set", "dynamics.damping=0.1",
                       "--threads", "1", "--no-plot", "--out", (d / "o").string()},
                      d / "log"),
              0)
        << slurp(d / "log");
    const nlohmann::json j = read_json(d / "o" / "summary.json");
    const double ratio = j["F1_on"].get<double>() / j["F1_off"].get<double>();
    EXPECT_GT(ratio, 1.0); // the on level is above: not the nothing-switches case
    EXPECT_LT(std::log(ratio), j["F1_on_error"].get<double>() + j["F1_off_error"].get<double>());
    EXPECT_FALSE(j["levels_resolved"].get<bool>());
    EXPECT_FALSE(j["switching_times_defined"].get<bool>());
    for (const char* k : {"t_s1_periods", "t_s2_periods", "t_s1_error_periods"})
        EXPECT_TRUE(j[k].is_null()) << k << ": " << j[k];
    EXPECT_TRUE(j["t_s1_first_crossing_periods"].is_number());
    const std::string log = slurp(d / "log");
    EXPECT_NE(log.find("not told apart"), std::string::npos) << log;
    EXPECT_NE(log.find("no switching times"), std::string::npos) << log;
    // The device's own switch tells its levels apart (ln ratio 4.8 against errors of 0.01).
    ASSERT_EQ(
        run_cli({"switch", "--threads", "1", "--no-plot", "--out", (d / "p").string()}, d / "log2"),
        0)
        << slurp(d / "log2");
    const nlohmann::json k = read_json(d / "p" / "summary.json");
    EXPECT_TRUE(k["levels_resolved"].get<bool>());
    EXPECT_TRUE(k["t_s1_periods"].is_number());
    fs::remove_all(d);
}

// A switch sweep's points print no result line of their own (six of them went to stdout before
// the table, so `sweep ... | head -3` showed them, not the table): the rows hold it all.
TEST(CliEndToEnd, ASwitchSweepPrintsItsTableNotEachPointsLine) {
    const fs::path d = scratch("switch_sweep_lines");
    ASSERT_EQ(run_cli({"sweep", "--measure", "switch", "--over", "dynamics.damping", "--values",
                       "0.01,0.02", "--set", "switch.before_periods=60", "--set",
                       "switch.after_periods=60", "--set", "switch.window_periods=5", "--no-plot",
                       "--quiet", "--out", (d / "o").string()},
                      d / "log"),
              0)
        << slurp(d / "log");
    const std::string log = slurp(d / "log");
    EXPECT_EQ(log.find("switch (b = "), std::string::npos) << log;
    EXPECT_NE(log.find("dynamics.damping F1_on"), std::string::npos) << log;
    // Its unresolved times are counted in one warning, as the rows' res1 / res2 = 0 say.
    std::size_t zeros = 0;
    for (const auto& row : read_sweep(d / "o" / "sweep.csv"))
        for (const char* k : {"t_s1_resolved", "t_s2_resolved"})
            zeros += row.at(k) == "0" ? 1 : 0;
    const std::string warn = "grains: warning: " + std::to_string(zeros) +
                             " of 4 switching "
                             "times are not resolved";
    EXPECT_EQ(zeros > 0, log.find(warn) != std::string::npos) << zeros << "\n" << log;
    fs::remove_all(d);
}

// A constant-pressure cooling swept over its damping with the automatic barostat time melts a
// different liquid at every point (the barostat couples the melt): warned before the run,
// naming the value to fix; with it fixed, no warning, and the liquids are the same.
TEST(CliEndToEnd, ADampingSweepAtConstantPressureWarnsOfItsLiquids) {
    const fs::path d = scratch("crystallize_damping_sweep");
    const std::string scene = std::string(GRAINS_SOURCE_DIR) + "/scenes/crystallize_pressure.toml";
    std::vector<std::string> args = {"sweep",     scene,
                                     "--measure", "crystallize",
                                     "--over",    "crystallize.damping",
                                     "--values",  "0.1,0.02",
                                     "--set",     "crystallize.initial_conditions=1",
                                     "--set",     "crystallize.melt_time=20",
                                     "--set",     "crystallize.max_time=20",
                                     "--no-plot", "--quiet"};
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--out", (d / "auto").string()});
    ASSERT_EQ(run_cli(a, d / "log"), 0) << slurp(d / "log");
    EXPECT_NE(slurp(d / "log").find("grains: warning: crystallize.barostat_time is automatic"),
              std::string::npos)
        << slurp(d / "log");
    // The automatic value at b = 0.1 for unit masses: min(max(2, melt_time / 10), m / (10 b)).
    EXPECT_NE(slurp(d / "log").find("--set crystallize.barostat_time=1 (about the automatic value "
                                    "at the largest damping swept, 0.1)"),
              std::string::npos)
        << slurp(d / "log");
    a = args;
    a.insert(a.end(), {"--set", "crystallize.barostat_time=2", "--out", (d / "fixed").string()});
    ASSERT_EQ(run_cli(a, d / "log2"), 0) << slurp(d / "log2");
    EXPECT_EQ(slurp(d / "log2").find("barostat_time is automatic"), std::string::npos);
    const auto rows = read_sweep(d / "fixed" / "sweep.csv");
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(rows[0].at("liquid_nkk_over_n"), rows[1].at("liquid_nkk_over_n"));
    fs::remove_all(d);
}

// --resume onto the folder of another command's result names what the folder holds: "there is
// no checkpoint (a run stopped before it wrote one starts again)" invited a fresh run into it,
// and a figure listed six key differences with a sweep.
TEST(CliEndToEnd, AResumeOfAnotherCommandsFolderSaysWhatItHolds) {
    const fs::path d = scratch("resume_wrong_folder");
    const std::string sw = (d / "sw").string(), g = (d / "g").string();
    ASSERT_EQ(
        run_cli({"sweep", "--over", "drive.omega", "--values", "1,2", "--no-plot", "--out", sw},
                d / "log"),
        0);
    ASSERT_EQ(run_cli({"info", "--out", g}, d / "log"), 0) << slurp(d / "log");
    EXPECT_EQ(run_cli({"figure", "BandGap", "--resume", sw}, d / "log"), 2);
    EXPECT_NE(slurp(d / "log").find("that folder holds the result of a spectrum sweep"),
              std::string::npos)
        << slurp(d / "log");
    EXPECT_EQ(slurp(d / "log").find("figure BandGap ->"), std::string::npos) << slurp(d / "log");
    EXPECT_EQ(
        run_cli({"sweep", "--over", "drive.omega", "--values", "1,2", "--resume", g}, d / "log"),
        2);
    EXPECT_NE(slurp(d / "log").find("that folder holds another command's result"),
              std::string::npos)
        << slurp(d / "log");
    fs::remove_all(d);
}

TEST(CliEndToEnd, SwitchReportsAFallback) {
    // A0 = 3e-7 is 10x above A0* of the state at p = 1e-6 (~3e-8): the fixed network gives way
    // long before t*, and the report must keep that fallback across the switch's resize. (The
    // resize itself also makes the network give way again here, so the regression of reading
    // the fallback after the resize is caught by FixedNetwork.FallbackCountSurvivesInvalidation.)
    const fs::path d = scratch("switch_cb");
    ASSERT_EQ(run_cli({"switch", "--set", "pressure.target=1e-6", "--set", "gain.p_off=1e-4",
                       "--set", "drive.omega=16", "--set", "drive.amplitude=3e-7", "--set",
                       "switch.before_periods=40", "--set", "switch.after_periods=20", "--set",
                       "switch.window_periods=5", "--out", (d / "o").string()},
                      d / "log"),
              0)
        << slurp(d / "log");
    const nlohmann::json j = read_json(d / "o" / "summary.json");
    EXPECT_TRUE(j["fixed_network_fell_back_on_to_off"].get<bool>());
}

TEST(CliEndToEnd, LargeRunSameFilesForOneAndTwoThreads) {
    // 4800 grains: above the size at which the force loop splits over threads.
    const fs::path d =
        run_both("run_large", {"run", "--set", "lattice.nx=80", "--set", "lattice.ny=60", "--set",
                               "run.periods=1", "--set", "run.trajectory_every=128"});
    EXPECT_EQ(read_json(d / "summary.json")["n_grains"], 4800);
}

TEST(CliEndToEnd, SweepWritesOneRowPerPoint) {
    const fs::path d =
        run_both("sweep", {"sweep", "--over", "drive.omega", "--values", "13:15:3", "--measure",
                           "gain", "--set", "gain.method=linear", "--set", "gain.p_off=0"});
    std::ifstream in(d / "sweep.csv");
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);)
        lines.push_back(l);
    ASSERT_EQ(lines.size(), 4u) << "header + 3 points";
    EXPECT_EQ(lines[0].rfind("value,pressure,gain,error_estimate", 0), 0u) << lines[0];
    // Header and rows come from one column list: every row has the header's fields.
    auto fields = [](const std::string& l) { return std::count(l.begin(), l.end(), ',') + 1; };
    for (const std::string& l : lines)
        EXPECT_EQ(fields(l), fields(lines[0])) << l;
    const nlohmann::json s = read_json(d / "summary.json");
    ASSERT_EQ(s["points"].size(), 3u);
    for (const auto& pt : s["points"])
        EXPECT_TRUE(pt.contains("value"));
    // Every sweep.csv column after `value` has its unit in the summary, in schema words.
    ASSERT_TRUE(s.contains("column_units"));
    EXPECT_EQ(s["column_units"]["pressure"], "eps / sigma^2");
    EXPECT_EQ(s["column_units"]["gain"], "");
    EXPECT_EQ(s["column_units"]["wall_seconds"], "s");
}

// A sweep of MD points says what it plans before any runs: gain.periods = 300 at 256 steps a
// period is 76800 steps per state, on and off, for each of two points.
TEST(CliEndToEnd, AnMdSweepSaysTheStepsItPlansFirst) {
    const fs::path d = scratch("planned_steps");
    ASSERT_EQ(
        run_cli({"sweep", "--over", "drive.omega", "--values", "14.9,15.1", "--measure", "gain",
                 "--set", "gain.periods=300", "--threads", "2", "--out", (d / "out").string()},
                d / "log"),
        0)
        << slurp(d / "log");
    const std::string err = slurp(d / "log");
    const std::string want = "sweep: 2 points plan 3.07e+05 MD steps in all, the most (1.54e+05)";
    EXPECT_NE(err.find(want), std::string::npos) << err;
    EXPECT_LT(err.find(want), err.find("point 1 of 2 finished")) << err;
    // Resumed, the plan counts only the points still to run: here none, so no plan is said.
    ASSERT_EQ(
        run_cli({"sweep", "--over", "drive.omega", "--values", "14.9,15.1", "--measure", "gain",
                 "--set", "gain.periods=300", "--threads", "2", "--resume", (d / "out").string()},
                d / "log2"),
        0)
        << slurp(d / "log2");
    EXPECT_EQ(slurp(d / "log2").find("MD steps"), std::string::npos) << slurp(d / "log2");
}

// --no-plot writes the data and no figure, and prints the command that draws it; that command
// then draws the figure the run would have.
TEST(CliEndToEnd, NoPlotWritesTheDataAndSaysHowToDrawIt) {
    const fs::path d = scratch("no_plot");
    ASSERT_EQ(run_cli({"sweep", "--over", "drive.omega", "--values", "13:15:3", "--measure", "gain",
                       "--set", "gain.method=linear", "--set", "gain.p_off=0", "--no-plot", "--out",
                       (d / "o").string()},
                      d / "log"),
              0)
        << slurp(d / "log");
    EXPECT_TRUE(fs::exists(d / "o" / "sweep.csv"));
    EXPECT_FALSE(fs::exists(d / "o" / "gain_sweep.png"));
    const std::string log = slurp(d / "log");
    const std::string lead = "no figure drawn (--no-plot); to draw it: ";
    const std::size_t at = log.find(lead);
    ASSERT_NE(at, std::string::npos) << log;
    const std::string command = log.substr(at + lead.size(), log.find('\n', at) - at - lead.size());
    EXPECT_NE(command.find("plot.py gain_sweep "), std::string::npos) << command;
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    EXPECT_TRUE(fs::exists(d / "o" / "gain_sweep.png")) << command;
    fs::remove_all(d);
}

TEST(CliEndToEnd, EachMeasurementsCommandComesFromTheRegistry) {
    const fs::path dir = scratch("registry");
    for (const grains::MeasurementEntry& m : grains::measurements()) {
        const fs::path log = dir / (m.name + ".help");
        if (m.help.empty()) { // sweeps and figures only
            EXPECT_EQ(run_cli({"help", m.name}, log), 64) << m.name;
            continue;
        }
        ASSERT_EQ(run_cli({"help", m.name}, log), 0) << m.name;
        for (const grains::CommandOption& opt : m.options) {
            EXPECT_NE(slurp(log).find(opt.flag), std::string::npos) << m.name << " " << opt.flag;
            EXPECT_NE(slurp(log).find(opt.key), std::string::npos) << m.name << " " << opt.key;
        }
        EXPECT_EQ(slurp(log).find("--resume") != std::string::npos, m.resumable || m.keeps_parts)
            << m.name;
    }
    // An entry's option is its key set: the same run, the same result.
    ASSERT_EQ(run_cli({"gain", "--method", "linear", "--set", "gain.p_off=0", "--out",
                       (dir / "a").string()},
                      dir / "a.log"),
              0);
    ASSERT_EQ(run_cli({"gain", "--set", "gain.method=linear", "--set", "gain.p_off=0", "--out",
                       (dir / "b").string()},
                      dir / "b.log"),
              0);
    EXPECT_EQ(without_timing(read_json(dir / "a" / "summary.json")),
              without_timing(read_json(dir / "b" / "summary.json")));
}

TEST(CliEndToEnd, FigureWritesSummaryAndData) {
    const fs::path d = run_both("figure", {"figure", "AllPart_w"});
    const nlohmann::json j = read_json(d / "summary.json");
    EXPECT_EQ(j["figure"], "AllPart_w");
    EXPECT_EQ(first_line(d / "spectra.csv"), "variant,k,omega");
    // The timing breakdown: every section, percentages of the whole, and the table on stdout.
    const nlohmann::json& t = j["timing"];
    double percent = 0.0;
    for (const char* k :
         {"forces", "neighbour lists", "integration", "sampling and analysis", "output", "other"}) {
        ASSERT_TRUE(t["sections"].contains(k)) << k;
        EXPECT_GE(t["sections"][k]["seconds"].get<double>(), 0.0) << k;
        percent += t["sections"][k]["percent"].get<double>();
    }
    EXPECT_NEAR(percent, 100.0, 1e-6);
    EXPECT_GT(t["wall_seconds"].get<double>(), 0.0);
    EXPECT_NE(slurp(d.parent_path() / "log1").find("timing: "), std::string::npos);
}

TEST(CliEndToEnd, VacfWritesSpectra) {
    const fs::path d = run_both(
        "vacf", {"vacf", "--set", "vacf.k0_per_n=[1e-12, 1e-10]", "--set", "vacf.duration=20"});
    EXPECT_EQ(first_line(d / "vacf.csv"), "k0_per_n,omega,D");
    EXPECT_TRUE(read_json(d / "summary.json").is_object());
}

TEST(CliEndToEnd, RunWritesATrajectoryThatReadsBack) {
    const fs::path d = run_both("run", {"run", "--set", "run.periods=4", "--set",
                                        "run.trajectory_every=256", "--set", "drive.enabled=true"});
    const nlohmann::json j = read_json(d / "summary.json");
    ASSERT_TRUE(j.contains("run"));
    for (const char* k : {"steps", "list_builds", "contacts_final", "trajectory_frames"})
        EXPECT_TRUE(j["run"].contains(k)) << k;
    EXPECT_LE(j["run"]["list_builds"].get<long>(), 1) << "a 1e-6 drive needs no rebuilds";
    // Extended XYZ: N, a comment line with the lattice and properties, N atom lines; repeated.
    std::ifstream in(d / "trajectory.xyz");
    int frames = 0;
    for (std::string l; std::getline(in, l);) {
        const int n = std::stoi(l);
        ASSERT_EQ(n, 30);
        std::string comment;
        ASSERT_TRUE(std::getline(in, comment));
        EXPECT_NE(comment.find("Lattice="), std::string::npos) << comment;
        EXPECT_NE(comment.find("Properties="), std::string::npos) << comment;
        for (int k = 0; k < n; ++k) {
            std::string atom;
            ASSERT_TRUE(std::getline(in, atom)) << "frame " << frames << " cut at atom " << k;
            std::istringstream as(atom);
            std::string species;
            double x = 0, y = 0;
            ASSERT_TRUE(as >> species >> x >> y) << atom;
        }
        ++frames;
    }
    EXPECT_EQ(frames, j["run"]["trajectory_frames"].get<int>());
    EXPECT_GE(frames, 4);
}

TEST(CliEndToEnd, ConvergenceWritesTheTable) {
    const fs::path d = scratch("convergence");
    ASSERT_EQ(run_cli({"convergence", "--set", "gain.periods=300", "--threads", "2", "--out",
                       (d / "o").string()},
                      d / "log"),
              0)
        << slurp(d / "log");
    EXPECT_EQ(first_line(d / "o" / "convergence.csv"),
              "axis,value,gain,rel_error_vs_linear,own_error_estimate,wall_seconds,requested,"
              "capped");
    // The device's stable step needs 81 steps per period: 32 and 64 run there, and their rows
    // say so, with the value they ran (the plot's x) and the one asked.
    const std::string log = slurp(d / "log");
    EXPECT_NE(log.find("dynamics.steps_per_period = 32 is below the 81 steps per period"),
              std::string::npos)
        << log;
    EXPECT_NE(log.find("dynamics.steps_per_period = 64 ran at 81 steps per period (capped)"),
              std::string::npos)
        << log;
    EXPECT_NE(log.find("(asked 32: below the stable minimum, capped)"), std::string::npos) << log;
    // The other parameters of each row are the scene's, the --set gain.periods=300 among them.
    EXPECT_NE(log.find("the others stay at omega0 T / 2 pi = 300 periods"), std::string::npos)
        << log;
    EXPECT_EQ(read_json(d / "o" / "summary.json")["base"]["gain.periods"].get<double>(), 300.0);
    const auto csv = read_sweep(d / "o" / "convergence.csv");
    int capped = 0;
    for (const auto& row : csv) {
        if (num(row, "axis") != 2.0) {
            EXPECT_EQ(num(row, "capped"), 0.0);
            continue;
        }
        const double asked = num(row, "requested"), used = num(row, "value");
        EXPECT_GE(used, asked);
        EXPECT_EQ(num(row, "capped"), used != asked ? 1.0 : 0.0);
        if (asked < 81.0) {
            EXPECT_EQ(used, 81.0) << asked;
            ++capped;
        } else {
            EXPECT_EQ(used, asked);
        }
    }
    EXPECT_EQ(capped, 2);
    const nlohmann::json j = read_json(d / "o" / "summary.json");
    for (const auto& p : j["points"]) {
        if (p["axis"] == "dynamics.steps_per_period") {
            EXPECT_EQ(p["capped"].get<bool>(),
                      p["requested"].get<double>() != p["steps_per_period"].get<double>());
        }
    }
    bool labelled = false;
    for (const auto& p : j["points"])
        labelled =
            labelled || (p["axis"] == "gain.sample_every" && p["axis_label"] == "steps per sample");
    EXPECT_TRUE(labelled) << "gain.sample_every is steps per sample";
    for (const auto& p : j["points"])
        EXPECT_GE(p["error_estimate"].get<double>(),
                  std::abs(p["gain"].get<double>() - p["gain_linear"].get<double>()))
            << p["axis"] << " " << p["gain"];
}

TEST(CliEndToEnd, FigureWithADocumentedRefusalSucceeds) {
    // vCorr (a)'s p = 1 cannot be reached by inflation: refused as documented, the rest drawn.
    const fs::path d = scratch("vcorr_a");
    ASSERT_EQ(run_cli({"figure", "vCorr_a", "--out", (d / "o").string()}, d / "log"), 0)
        << slurp(d / "log");
    const nlohmann::json j = read_json(d / "o" / "summary.json");
    ASSERT_EQ(j["variants"].size(), 3u);
    EXPECT_TRUE(j["variants"][1]["refusal_expected"].get<bool>());
    EXPECT_TRUE(j["variants"][1].contains("error"));
    EXPECT_FALSE(j["variants"][0].contains("error"));
    // Without the expectation the same refusal fails the figure.
    ASSERT_NE(run_cli({"figure", "vCorr_a", "--set", "figure.expect_refused=[]", "--out",
                       (d / "p").string()},
                      d / "log2"),
              0);
}

TEST(CliEndToEnd, BandKnobsGapWidensAsNkkFalls) {
    // Same files for 1 and 2 threads; <w> at N_kk = 0 above <w> at N_kk = 3 for every ratio; and
    // pattern (d) (the alternating lattice, N_kk = 0), whose gap the spectrum command measures
    // on its own, lies within 3 standard deviations of the N_kk = 0 mean.
    const fs::path d = run_both(
        "band_knobs", {"figure", "band_Knobs", "--set", "band_knobs.configurations=8", "--set",
                       "band_knobs.nkk_max=3", "--set", "band_knobs.ratios=[100.0, 5.0]"});
    const nlohmann::json j = read_json(d / "summary.json");
    ASSERT_EQ(j["curves"].size(), 2u);
    for (const auto& c : j["curves"]) {
        const auto& pts = c["points"];
        ASSERT_EQ(pts.size(), 4u);
        EXPECT_EQ(pts[0]["n_kk"].get<int>(), 0);
        EXPECT_GT(pts[0]["mean_w"].get<double>(), pts[3]["mean_w"].get<double>());
    }
    const fs::path s = scratch("band_knobs_d");
    ASSERT_EQ(run_cli({"spectrum", GRAINS_SOURCE_DIR "/scenes/paper/band_Knobs.toml", "--set",
                       "masses.ratio=100", "--out", (s / "out").string()},
                      s / "log"),
              0)
        << slurp(s / "log");
    const double w_d = read_json(s / "out" / "summary.json")["gap_width"].get<double>();
    const auto& p0 = j["curves"][0]["points"][0];
    EXPECT_NEAR(w_d, p0["mean_w"].get<double>(), 3.0 * p0["std_w"].get<double>() + 1e-9);
}

namespace {

// A short crystallize run of the scene in scenes/, with overrides.
std::vector<std::string> crystallize_args(std::vector<std::string> sets) {
    std::vector<std::string> a = {"crystallize", GRAINS_SOURCE_DIR "/scenes/crystallize.toml"};
    for (const std::string& s : sets)
        a.insert(a.end(), {"--set", s});
    return a;
}

} // namespace

TEST(CliEndToEnd, CrystallizeCoolsAndTheLiquidIsRandom) {
    // Same files for 1 and 2 threads (one task per initial condition, each on its own stream).
    const fs::path d =
        run_both("crystallize",
                 crystallize_args({"crystallize.initial_conditions=8", "crystallize.melt_time=300",
                                   "crystallize.sample_every=100", "crystallize.max_time=300"}));
    EXPECT_EQ(first_line(d / "crystallize.csv"), "ic,time,temperature,nkk_over_n");
    const nlohmann::json j = read_json(d / "summary.json");
    EXPECT_EQ(j["ensemble"].get<std::string>().rfind("constant volume", 0), 0u);
    ASSERT_EQ(j["initial_conditions"].size(), 8u);
    // Under damping T falls: every run ends colder than it started.
    for (const auto& c : j["initial_conditions"]) {
        EXPECT_LT(c["final_temperature"].get<double>(), 0.5 * c["start_temperature"].get<double>());
        EXPECT_GT(c["steps"].get<long>(), 0);
    }
    // The liquid: knobs on k of N grains at random on a Voronoi graph with E edges give
    // E[N_kk] = E k (k - 1) / (N (N - 1)); computed here from the measured mean edge count.
    const double n = j["n_grains"].get<double>(), k = j["n_knobbed"].get<double>();
    double edges = 0.0;
    for (const auto& c : j["initial_conditions"])
        edges += c["liquid_mean_edges"].get<double>();
    edges /= 8.0;
    EXPECT_GT(edges, 2.0 * n); // a 2D Voronoi graph of N points: about 3N less the walls
    const double expected = edges * k * (k - 1.0) / (n * (n - 1.0)) / n;
    const double got = j["liquid_nkk_over_n"]["mean"].get<double>();
    const double se = j["liquid_nkk_over_n"]["stderr"].get<double>();
    std::printf("[crystallize] liquid N_kk/N %.4f +- %.4f, random placement %.4f (E = %.1f)\n", got,
                se, expected, edges);
    EXPECT_NEAR(got, expected, std::max(4.0 * se, 0.05));
}

// One initial condition has no standard error: null in summary.json (not 0, which reads as
// exact), nan in a sweep's cells, and the report says so once instead of printing +- 0.
TEST(CliEndToEnd, OneInitialConditionHasNoStandardError) {
    const fs::path d = scratch("crystallize_one");
    std::vector<std::string> a =
        crystallize_args({"crystallize.initial_conditions=1", "crystallize.melt_time=100",
                          "crystallize.sample_every=100", "crystallize.max_time=100"});
    a.insert(a.end(), {"--threads", "1", "--no-plot", "--out", (d / "o").string()});
    ASSERT_EQ(run_cli(a, d / "log"), 0) << slurp(d / "log");
    const nlohmann::json j = read_json(d / "o" / "summary.json");
    for (const char* k : {"liquid_nkk_over_n", "final_nkk_over_n", "final_packing_fraction",
                          "final_psi6", "random_placement_final_nkk_over_n"}) {
        EXPECT_TRUE(j[k]["mean"].is_number()) << k;
        EXPECT_TRUE(j[k]["stderr"].is_null()) << k << ": " << j[k];
    }
    const std::string log = slurp(d / "log");
    EXPECT_NE(log.find("one initial condition: no standard errors"), std::string::npos) << log;
    EXPECT_EQ(log.find("+- 0.0000"), std::string::npos) << log;
    fs::remove_all(d);
}

// How far compaction lags cooling, from the summary, against the same number recomputed from
// the two CSVs: phi at the first cooling sample with T < 1e-4, over the last sample's phi.
TEST(CliEndToEnd, CrystallizeColdPackingFractionIsTheCsvsOwn) {
    const fs::path d = scratch("crystallize_cold");
    ASSERT_EQ(
        run_cli({"crystallize",
                 (fs::path(GRAINS_SOURCE_DIR) / "scenes" / "crystallize_pressure.toml").string(),
                 "--set", "crystallize.initial_conditions=2", "--threads", "1", "--no-plot",
                 "--out", (d / "o").string()},
                d / "log"),
        0)
        << slurp(d / "log");
    const auto table = [](const fs::path& f) {
        std::ifstream in(f);
        std::vector<std::vector<double>> rows;
        std::string line;
        std::getline(in, line);
        while (std::getline(in, line)) {
            std::vector<double> r;
            std::stringstream ss(line);
            for (std::string c; std::getline(ss, c, ',');)
                r.push_back(std::stod(c));
            rows.push_back(r);
        }
        return rows;
    };
    const auto t = table(d / "o" / "crystallize.csv");          // ic, time, T, nkk
    const auto e = table(d / "o" / "crystallize_ensemble.csv"); // ic, time, area, phi, phase
    ASSERT_EQ(t.size(), e.size());
    std::map<int, double> cold, last;
    for (std::size_t k = 0; k < t.size(); ++k) {
        const int ic = static_cast<int>(t[k][0]);
        if (!cold.count(ic) && e[k][4] != 0.0 && t[k][2] < 1e-4)
            cold[ic] = e[k][3];
        last[ic] = e[k][3];
    }
    const nlohmann::json j = read_json(d / "o" / "summary.json");
    ASSERT_EQ(cold.size(), 2u);
    double mean = 0.0;
    for (const auto& c : j["initial_conditions"]) {
        const int ic = c["ic"].get<int>();
        EXPECT_NEAR(c["cold_packing_fraction"].get<double>(), cold[ic], 1e-14);
        EXPECT_NEAR(c["cold_over_final_packing_fraction"].get<double>(), cold[ic] / last[ic],
                    1e-13);
        mean += cold[ic] / last[ic] / 2.0;
    }
    EXPECT_NEAR(j["cold_over_final_packing_fraction"]["mean"].get<double>(), mean, 1e-13);
    EXPECT_EQ(j["cold_over_final_packing_fraction"]["of"].get<int>(), 2);
    fs::remove_all(d);
}

TEST(CliEndToEnd, CrystallizeSaysWhenTheBudgetStopsIt) {
    const fs::path d = scratch("crystallize_budget");
    std::vector<std::string> a =
        crystallize_args({"crystallize.initial_conditions=1", "crystallize.melt_time=20",
                          "crystallize.max_time=5", "crystallize.stop_temperature=1e-12"});
    a.insert(a.end(), {"--out", (d / "o").string()});
    ASSERT_EQ(run_cli(a, d / "log"), 0) << slurp(d / "log");
    const nlohmann::json j = read_json(d / "o" / "summary.json");
    EXPECT_EQ(j["initial_conditions"][0]["stopped_by"], "budget");
    EXPECT_NEAR(j["initial_conditions"][0]["cooling_time"].get<double>(), 5.0,
                j["dt"].get<double>() * 1.01);
}

TEST(CliEndToEnd, CrystallizeRefusesBadKnobsAndBudgets) {
    for (const auto& [set, key] : std::vector<std::pair<std::string, std::string>>{
             {"knobs.count=31", "knobs.count"},
             {"knobs.n=4", "knobs.n"},
             {"crystallize.max_time=0", "crystallize.max_time"},
             {"crystallize.max_time=-1", "crystallize.max_time"},
             {"crystallize.start_temperature=1e10", "crystallize.start_temperature"},
             // At or above the start, cooling would stop at once and call the liquid cooled.
             {"crystallize.stop_temperature=2e-3", "crystallize.stop_temperature"},
             {"crystallize.stop_temperature=1e-3", "crystallize.stop_temperature"}}) {
        const fs::path d = scratch("crystallize_refuse");
        std::vector<std::string> a = crystallize_args({set});
        a.insert(a.end(), {"--out", (d / "o").string()});
        const int rc = run_cli(a, d / "log");
        EXPECT_NE(rc, 0) << set;
        const std::string log = slurp(d / "log");
        EXPECT_NE(log.find("'" + key + "'"), std::string::npos) << set << ": " << log;
        EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << set << ": " << log;
        EXPECT_FALSE(fs::exists(d / "o")) << set << ": something was written";
    }
}

TEST(CliEndToEnd, HelpOfACommandIsThatCommandsHelp) {
    // grains help CMD printed the top-level usage; it is CMD's own, as grains CMD --help.
    const fs::path dir = fs::temp_directory_path() / ("grains_help_" + std::to_string(getpid()));
    fs::create_directories(dir);
    ASSERT_EQ(run_cli({"help", "gain"}, dir / "a"), 0);
    ASSERT_EQ(run_cli({"gain", "--help"}, dir / "b"), 0);
    EXPECT_EQ(slurp(dir / "a"), slurp(dir / "b"));
    EXPECT_NE(slurp(dir / "a").find("--method"), std::string::npos);
    EXPECT_EQ(run_cli({"help", "nope"}, dir / "c"), 64);
    EXPECT_NE(slurp(dir / "c").find("unknown command 'nope'"), std::string::npos);
    fs::remove_all(dir);
}

// A bare --set KEY and a mistyped option are usage errors: one line naming the argument (and
// the form, or the nearest option the command has), exit 64, nothing run or written.
TEST(CliEndToEnd, ABareSetAndAMistypedOptionAreOneLineUsageErrors) {
    const fs::path dir = scratch("usage");
    const fs::path out = dir / "never";
    struct Case {
        std::vector<std::string> args;
        std::vector<std::string> says;
    };
    const std::vector<Case> cases = {
        {{"info", "--set", "dynamics.damping"},
         {"--set 'dynamics.damping' has no value", "--set KEY=VALUE"}},
        {{"gain", "--set", "gain.periods=300", "--set", "drive.omega", "--out", out.string()},
         {"--set 'drive.omega'", "--set KEY=VALUE"}},
        {{"figure", "BandGap", "--set", "lattice.nx", "--out", out.string()},
         {"--set 'lattice.nx'", "--set KEY=VALUE"}},
        {{"info", "--sett", "dynamics.damping=0.01"},
         {"unknown option '--sett' for grains info", "did you mean '--set'?"}},
        {{"gain", "--methd", "linear", "--out", out.string()},
         {"unknown option '--methd' for grains gain", "did you mean '--method'?"}},
        // A mistyped required option is named, not only the one found missing.
        {{"sweep", "--overr", "masses.ratio", "--values", "1,2", "--out", out.string()},
         {"unknown option '--overr' for grains sweep", "did you mean '--over'?"}},
        {{"info", "--frobnicate"}, {"unknown option '--frobnicate' for grains info"}},
        {{"sweep", "--over", "", "--values", "1,2", "--out", out.string()},
         {"--over is empty: give the dotted scene key to vary"}},
    };
    for (const Case& c : cases) {
        std::string what;
        for (const std::string& a : c.args)
            what += a + " ";
        const fs::path log = dir / "log";
        EXPECT_EQ(run_cli(c.args, log), 64) << what << slurp(log);
        const std::string text = slurp(log);
        EXPECT_EQ(text.rfind("grains: error: ", 0), 0u) << what << text;
        EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << what << "one line: " << text;
        for (const std::string& s : c.says)
            EXPECT_NE(text.find(s), std::string::npos) << what << text;
        EXPECT_FALSE(fs::exists(out)) << what << "wrote its folder";
    }
    // A far-off option gets no suggestion.
    EXPECT_EQ(run_cli({"info", "--frobnicate"}, dir / "log"), 64);
    EXPECT_EQ(slurp(dir / "log").find("did you mean"), std::string::npos) << slurp(dir / "log");
    fs::remove_all(dir);
}

// The device sets gain.p_off: a gain sweep has the off state and the ratio with their errors, by
// linear response and by MD, and each row is what `grains gain` gives at that point.
TEST(CliEndToEnd, GainSweepHasTheOffStateAndTheRatio) {
    for (const std::string method : {"linear", "md"}) {
        const fs::path d = scratch("sweep_off_" + method);
        std::vector<std::string> common = {"--set", "gain.method=" + method, "--set",
                                           "gain.periods=400"};
        std::vector<std::string> sweep = {"sweep",           "--measure",   "gain",
                                          "--over",          "drive.omega", "--values",
                                          "14.2,14.45,14.7", "--out",       (d / "s").string()};
        sweep.insert(sweep.end(), common.begin(), common.end());
        ASSERT_EQ(run_cli(sweep, d / "log"), 0) << slurp(d / "log");
        const auto rows = read_sweep(d / "s" / "sweep.csv");
        ASSERT_EQ(rows.size(), 3u);
        for (const auto& r : rows) {
            EXPECT_EQ(r.at("status"), "ok");
            const double on = num(r, "gain"), off = num(r, "off_gain");
            const double ratio = num(r, "gain_ratio"), err = num(r, "gain_ratio_error");
            EXPECT_GT(on, 0.0);
            EXPECT_GT(off, 0.0);
            EXPECT_NE(on, off);
            EXPECT_NEAR(num(r, "off_pressure"), 0.032, 1e-6);
            EXPECT_NEAR(num(r, "pressure"), 0.1, 1e-6);
            EXPECT_NEAR(ratio, on / off, 1e-12 * ratio + err) << method;
            const double rel = num(r, "error_estimate") / on + num(r, "off_error_estimate") / off;
            EXPECT_NEAR(err, ratio * rel, 1e-12 * ratio) << method;
            if (method == "md") {
                EXPECT_GT(err, 0.0);
            }
        }
        // The middle point against the single command at that omega.
        std::vector<std::string> single = {"gain", "--set", "drive.omega=14.45", "--out",
                                           (d / "g").string()};
        single.insert(single.end(), common.begin(), common.end());
        ASSERT_EQ(run_cli(single, d / "glog"), 0) << slurp(d / "glog");
        const nlohmann::json g = read_json(d / "g" / "summary.json");
        EXPECT_EQ(num(rows[1], "gain"), g["on"]["gain"].get<double>()) << method;
        EXPECT_EQ(num(rows[1], "off_gain"), g["off"]["gain"].get<double>()) << method;
        EXPECT_EQ(num(rows[1], "gain_ratio"), g["gain_ratio"].get<double>()) << method;
        EXPECT_EQ(num(rows[1], "gain_ratio_error"), g["gain_ratio_error"].get<double>()) << method;
    }
}

// Sweeping gain.p_off moves the off state (its own columns), not the on state.
TEST(CliEndToEnd, SweepOverTheOffPressureGivesRowsThatDiffer) {
    const fs::path d = scratch("sweep_poff");
    ASSERT_EQ(run_cli({"sweep", "--measure", "gain", "--over", "gain.p_off", "--values",
                       "0.02,0.032", "--set", "gain.method=linear", "--out", (d / "s").string()},
                      d / "log"),
              0)
        << slurp(d / "log");
    const auto rows = read_sweep(d / "s" / "sweep.csv");
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(num(rows[0], "gain"), num(rows[1], "gain"));
    EXPECT_NEAR(num(rows[0], "off_pressure"), 0.02, 1e-6);
    EXPECT_NEAR(num(rows[1], "off_pressure"), 0.032, 1e-6);
    EXPECT_NE(num(rows[0], "off_gain"), num(rows[1], "off_gain"));
    EXPECT_NE(num(rows[0], "gain_ratio"), num(rows[1], "gain_ratio"));
}

// A key the measurement does not read: one error naming what it reads, nothing run or written;
// a usage error (64) as the same key's --set is.
TEST(CliEndToEnd, SweepRefusesAKeyTheMeasurementDoesNotRead) {
    const fs::path d = scratch("sweep_unread");
    const fs::path out = d / "never";
    EXPECT_EQ(run_cli({"sweep", "--measure", "gain", "--over", "vacf.k0_per_n", "--values",
                       "1e-8,1e-6", "--out", out.string()},
                      d / "log"),
              64);
    EXPECT_EQ(run_cli({"gain", "--set", "vacf.k0_per_n=[1e-8]", "--out", out.string()}, d / "log3"),
              64)
        << slurp(d / "log3");
    // A key that does not exist, typed on the command line: 64 too, with the nearest key.
    EXPECT_EQ(run_cli({"gain", "--set", "drive.omgea=3", "--out", out.string()}, d / "log4"), 64);
    EXPECT_NE(slurp(d / "log4")
                  .find("--set drive.omgea=3: unknown key 'drive.omgea'; did you "
                        "mean 'drive.omega'?"),
              std::string::npos)
        << slurp(d / "log4");
    const std::string log = slurp(d / "log");
    EXPECT_FALSE(fs::exists(out)) << "a refused sweep created its folder";
    EXPECT_NE(log.find("'vacf.k0_per_n'"), std::string::npos) << log;
    EXPECT_NE(log.find("does not read"), std::string::npos) << log;
    EXPECT_NE(log.find("gain.*"), std::string::npos) << log;
    EXPECT_EQ(log.find("sweep vacf"), std::string::npos) << "a point ran: " << log;
    // The spectrum does not drive: its sweep over the drive's amplitude is refused too.
    EXPECT_EQ(run_cli({"sweep", "--over", "drive.amplitude", "--values", "1e-6,2e-6", "--out",
                       out.string()},
                      d / "log2"),
              64);
    EXPECT_FALSE(fs::exists(out));
}

// 10 x 8 rows slide beyond p ~ 0.3: those rows carry contacts_changed, the others not, and the
// contact counts (an independent column) agree.
TEST(CliEndToEnd, SweepFlagsAChangedContactNetwork) {
    const fs::path d = scratch("sweep_network");
    ASSERT_EQ(run_cli({"sweep", "--over", "pressure.target", "--values", "0.1,0.2,0.35", "--set",
                       "lattice.nx=10", "--set", "lattice.ny=8", "--out", (d / "s").string()},
                      d / "log"),
              0)
        << slurp(d / "log");
    const auto rows = read_sweep(d / "s" / "sweep.csv");
    ASSERT_EQ(rows.size(), 3u);
    EXPECT_EQ(rows[0].at("contacts_changed"), "0");
    EXPECT_EQ(rows[1].at("contacts_changed"), "0");
    EXPECT_EQ(rows[2].at("contacts_changed"), "1");
    EXPECT_EQ(rows[0].at("network"), "0");
    EXPECT_EQ(rows[1].at("network"), "0");
    EXPECT_EQ(rows[2].at("network"), "1");
    EXPECT_EQ(num(rows[0], "n_contacts"), num(rows[1], "n_contacts"));
    EXPECT_NE(num(rows[2], "n_contacts"), num(rows[0], "n_contacts"));
    const nlohmann::json s = read_json(d / "s" / "summary.json");
    EXPECT_TRUE(s["points"][2]["contacts_changed_from_base"].get<bool>());
    EXPECT_FALSE(s["points"][0]["contacts_changed_from_base"].get<bool>());
    EXPECT_NE(slurp(d / "log").find("contact network differs"), std::string::npos);
}

// A point that fails is a row with its status and reason; the others run; exit 1 names it.
TEST(CliEndToEnd, SweepRecordsAFailedPointAndGoesOn) {
    const fs::path d = scratch("sweep_failed");
    EXPECT_EQ(run_cli({"sweep", "--over", "pressure.target", "--values", "0.1,0.6,0.2", "--out",
                       (d / "s").string()},
                      d / "log"),
              1);
    const auto rows = read_sweep(d / "s" / "sweep.csv");
    ASSERT_EQ(rows.size(), 3u);
    EXPECT_EQ(rows[0].at("status"), "ok");
    EXPECT_EQ(rows[2].at("status"), "ok");
    EXPECT_EQ(rows[1].at("status").rfind("failed: ", 0), 0u) << rows[1].at("status");
    EXPECT_NE(rows[1].at("status").find("pressure.target"), std::string::npos);
    EXPECT_TRUE(std::isnan(num(rows[1], "omega_max")));
    EXPECT_GT(num(rows[2], "omega_max"), 0.0);
    const nlohmann::json s = read_json(d / "s" / "summary.json");
    ASSERT_EQ(s["points"].size(), 3u);
    EXPECT_EQ(s["points"][1]["status"], "failed");
    EXPECT_TRUE(s["points"][1].contains("error"));
    EXPECT_NE(slurp(d / "log").find("1 of 3 sweep points failed (pressure.target = 0.6)"),
              std::string::npos)
        << slurp(d / "log");
}

// --refine brackets the on/off ratio's narrow maximum against omega0 (narrower than the 0.1
// grid) to the stated tolerance: checked against an independent fine grid.
TEST(CliEndToEnd, SweepRefineFindsTheMaximumOfAFineGrid) {
    const fs::path d = scratch("sweep_refine");
    const double tol = 1e-3;
    ASSERT_EQ(run_cli({"sweep", "--measure", "gain", "--over", "drive.omega", "--values",
                       "12:17:51", "--set", "gain.method=linear", "--refine", "ratio",
                       "--refine-tol", "1e-3", "--out", (d / "r").string()},
                      d / "log"),
              0)
        << slurp(d / "log");
    const nlohmann::json r = read_json(d / "r" / "summary.json")["refine"];
    ASSERT_TRUE(r["bracketed"].get<bool>()) << r.dump();
    EXPECT_TRUE(r["converged"].get<bool>());
    EXPECT_EQ(r["column"], "gain_ratio");
    const double at = r["location"], best = r["value"], width = r["width"];
    EXPECT_LE(width, tol);
    EXPECT_LE(r["points"].get<int>(), 40);
    const auto rows = read_sweep(d / "r" / "sweep.csv");
    double grid_max = 0.0;
    int refined = 0;
    for (const auto& row : rows) {
        if (row.at("refined") == "1")
            ++refined;
        else
            grid_max = std::max(grid_max, num(row, "gain_ratio"));
    }
    EXPECT_EQ(refined, r["points"].get<int>());
    EXPECT_EQ(rows.size(), 51u + static_cast<std::size_t>(refined));
    EXPECT_GT(best, 1.1 * grid_max) << "the peak is narrower than the grid";
    // An independent fine grid, fixed beforehand: 601 points 1e-4 apart over [14.42, 14.48].
    ASSERT_EQ(
        run_cli({"sweep", "--measure", "gain", "--over", "drive.omega", "--values",
                 "14.42:14.48:601", "--set", "gain.method=linear", "--out", (d / "f").string()},
                d / "flog"),
        0)
        << slurp(d / "flog");
    const auto fine = read_sweep(d / "f" / "sweep.csv");
    std::size_t k = 0;
    for (std::size_t i = 0; i < fine.size(); ++i)
        if (num(fine[i], "gain_ratio") > num(fine[k], "gain_ratio"))
            k = i;
    ASSERT_GT(k, 0u);
    ASSERT_LT(k + 1, fine.size()) << "the fine grid's maximum is at its end";
    const double fine_at = num(fine[k], "value"), fine_max = num(fine[k], "gain_ratio");
    EXPECT_LE(std::abs(at - fine_at), tol + 1e-4) << at << " vs " << fine_at;
    EXPECT_GE(fine_at, r["bracket"][0].get<double>() - 1e-4);
    EXPECT_LE(fine_at, r["bracket"][1].get<double>() + 1e-4);
    // The refined value is the largest measured near the peak: at most what lies between the
    // fine grid's points above the fine maximum, and near it.
    std::printf("refined %.9g at %.9g (width %.3g); fine grid %.9g at %.9g\n", best, at, width,
                fine_max, fine_at);
    EXPECT_LE(best, fine_max * (1.0 + 1e-3));
    EXPECT_GE(best, fine_max * (1.0 - 1e-3));
    // The result says whose maximum it is: the grid's, within its range (the ratio peaks at
    // 1038 near omega0 = 4.275, outside it).
    EXPECT_NE(slurp(d / "log").find("the largest on this grid, drive.omega in [12, 17]"),
              std::string::npos)
        << slurp(d / "log");
}

// The messages a user reads: a changed scene is named with its changes, a frequency above the
// spectrum says so, and a linear-response gain prints no MD window, run time or error.
TEST(CliEndToEnd, MessagesNameWhatTheUserAskedFor) {
    const fs::path d = scratch("messages");
    ASSERT_EQ(
        run_cli({"info", "--set", "lattice.nx=8", "--set", "pressure.target=0.05"}, d / "info.log"),
        0);
    EXPECT_NE(slurp(d / "info.log")
                  .find("scene <built-in device> with --set lattice.nx=8, pressure.target=0.05"),
              std::string::npos)
        << slurp(d / "info.log");
    // A scene refused for what its changes do is named with them, not as the built-in device.
    EXPECT_NE(run_cli({"gain", "--set", "lattice.nx=8", "--set", "dynamics.damping=1e9"},
                      d / "damping.log"),
              0);
    EXPECT_NE(slurp(d / "damping.log")
                  .find("<built-in device> with --set lattice.nx=8, dynamics.damping=1e9: key "
                        "'dynamics.damping'"),
              std::string::npos)
        << slurp(d / "damping.log");

    ASSERT_EQ(run_cli({"spectrum", "--set", "analysis.target_omega=40", "--out",
                       (d / "spectrum").string()},
                      d / "spectrum.log"),
              0);
    const std::string spectrum = slurp(d / "spectrum.log");
    EXPECT_NE(spectrum.find("omega = 40 lies above the spectrum (highest mode 17.07"),
              std::string::npos)
        << spectrum;
    EXPECT_EQ(spectrum.find("in a band"), std::string::npos) << spectrum;
    const nlohmann::json j = read_json(d / "spectrum" / "summary.json");
    EXPECT_TRUE(j["target_above_spectrum"].get<bool>());
    EXPECT_FALSE(j["target_in_gap"].get<bool>());
    EXPECT_EQ(j["scene_overrides"], nlohmann::json::array({"analysis.target_omega=40"}));

    ASSERT_EQ(run_cli({"gain", "--set", "gain.method=linear"}, d / "gain.log"), 0);
    const std::string gain = slurp(d / "gain.log");
    EXPECT_NE(gain.find("linear response of the relaxed packing (no MD)"), std::string::npos)
        << gain;
    EXPECT_EQ(gain.find("periods"), std::string::npos) << gain;
    EXPECT_EQ(gain.find("+-"), std::string::npos) << gain;
    fs::remove_all(d);
}

// One configuration dialect: the trajectory `run` writes is read back by `grains nkk`, every
// frame checked, the last one counted, with its time.
TEST(CliEndToEnd, RunTrajectoryIsReadByNkk) {
    const fs::path d = scratch("trajectory_nkk");
    ASSERT_EQ(run_cli({"run", "--set", "run.periods=2", "--set", "run.trajectory_every=100",
                       "--out", (d / "run").string()},
                      d / "run.log"),
              0);
    const nlohmann::json r = read_json(d / "run" / "summary.json");
    const long frames = r["run"]["trajectory_frames"].get<long>();
    ASSERT_GT(frames, 1);
    ASSERT_EQ(
        run_cli({"nkk", (d / "run" / "trajectory.xyz").string(), "--out", (d / "nkk").string()},
                d / "nkk.log"),
        0)
        << slurp(d / "nkk.log");
    const nlohmann::json j = read_json(d / "nkk" / "summary.json");
    EXPECT_EQ(j["frames"].get<long>(), frames);
    EXPECT_GT(j["time"].get<double>(), 0.0) << "the last frame's time";
    EXPECT_EQ(j["n_grains"].get<long>(), 30);
    EXPECT_NE(slurp(d / "nkk.log").find("(the last of " + std::to_string(frames) + " frames"),
              std::string::npos)
        << slurp(d / "nkk.log");
    fs::remove_all(d);
}

// A --set of a key the measurement does not read would change nothing: refused before any work
// (exit 64, one line naming the keys it reads), for the single commands, the sweep and
// convergence; an option and a --set of the same key are refused naming both. A scene file's
// own tables are not judged.
TEST(CliEndToEnd, ASetTheMeasurementDoesNotReadIsRefused) {
    const fs::path d = scratch("unread_set");
    const fs::path out = d / "never";
    struct Case {
        std::vector<std::string> args;
        std::vector<std::string> says;
    };
    const std::vector<Case> cases = {
        {{"gain", "--set", "crystallize.damping=0.3"},
         {"--set crystallize.damping", "the gain measurement does not read this key",
          "gain reads model.*", "gain.*", "knobs.count"}},
        // An inline table is judged by the keys it sets.
        {{"gain", "--set", "crystallize={damping=0.3}"}, {"--set crystallize.damping"}},
        {{"gain", "--set", "gain.periods=300", "--set", "vacf.duration=2"},
         {"--set vacf.duration"}},
        {{"spectrum", "--set", "gain.method=linear"},
         {"--set gain.method", "the spectrum measurement", "spectrum reads", "analysis.*"}},
        {{"switch", "--set", "analysis.method=dense"}, {"--set analysis.method"}},
        {{"vacf", "--set", "gain.periods=3"}, {"--set gain.periods", "vacf reads"}},
        {{"sweep", "--measure", "gain", "--over", "drive.omega", "--values", "14,15", "--set",
          "crystallize.damping=0.3"},
         {"grains sweep --measure gain: --set crystallize.damping"}},
        {{"sweep", "--over", "pressure.target", "--values", "0.1,0.2", "--set", "gain.p_off=0.01"},
         {"grains sweep --measure spectrum: --set gain.p_off"}},
        {{"convergence", "--set", "switch.cycles=3"}, {"--set switch.cycles", "gain reads"}},
        // An option and a --set of its key, whatever their values.
        {{"gain", "--method", "linear", "--set", "gain.method=md"},
         {"--method linear and --set gain.method=md both set gain.method"}},
        {{"gain", "--method", "md", "--set", "gain={method=\"md\"}"}, {"both set gain.method"}},
        {{"sweep", "--over", "drive.omega", "--values", "14,15", "--set", "drive.omega=3"},
         {"--over drive.omega and --set drive.omega=3 both set drive.omega"}},
    };
    for (const Case& c : cases) {
        std::vector<std::string> args = c.args;
        args.insert(args.end(), {"--out", out.string()});
        std::string what;
        for (const std::string& a : args)
            what += a + " ";
        EXPECT_EQ(run_cli(args, d / "log"), 64) << what << slurp(d / "log");
        const std::string text = slurp(d / "log");
        EXPECT_EQ(text.rfind("grains: error: ", 0), 0u) << what << text;
        EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << what << "one line: " << text;
        for (const std::string& s : c.says)
            EXPECT_NE(text.find(s), std::string::npos) << what << text;
        EXPECT_FALSE(fs::exists(out)) << what << "wrote its folder";
    }
    // Keys it does read pass to the scene; a key outside the schema is the command line's
    // mistake too (64), with the nearest key.
    EXPECT_EQ(run_cli({"gain", "--method", "linear", "--set", "drive.omega=14.5", "--set",
                       "dynamics.damping=1e-3"},
                      d / "log"),
              0)
        << slurp(d / "log");
    EXPECT_EQ(run_cli({"gain", "--set", "gain.metod=md"}, d / "log"), 64) << slurp(d / "log");
    EXPECT_NE(slurp(d / "log").find("gain.method"), std::string::npos) << slurp(d / "log");
    // A scene file may hold tables the command does not read.
    std::ofstream(d / "scene.toml") << slurp(fs::path(GRAINS_SOURCE_DIR) / "scenes/device.toml")
                                    << "\n[crystallize]\ndamping = 0.3\n";
    EXPECT_EQ(run_cli({"gain", (d / "scene.toml").string(), "--method", "linear"}, d / "log"), 0)
        << slurp(d / "log");
    fs::remove_all(d);
}

// grains figure without a name lists the figures with what each shows, as its help says.
TEST(CliEndToEnd, FigureWithoutANameListsTheFigures) {
    const fs::path d = scratch("figure_list");
    ASSERT_EQ(run_cli({"figure"}, d / "log"), 0) << slurp(d / "log");
    const std::string text = slurp(d / "log");
    std::size_t listed = 0;
    for (const auto& e : fs::directory_iterator(fs::path(GRAINS_SOURCE_DIR) / "scenes/paper")) {
        if (e.path().extension() != ".toml")
            continue;
        ++listed;
        EXPECT_NE(text.find("\n  " + e.path().stem().string() + " "), std::string::npos)
            << e.path().stem() << " not listed: " << text;
    }
    // The head, the folder, a line per figure and its description's continuation lines
    // (indented under it, never cut with "..."), the run times' paragraph, the --scene line.
    std::size_t continued = 0, costs = 0;
    bool in_costs = false;
    for (std::istringstream in(text); !in.eof();) {
        std::string line;
        std::getline(in, line);
        continued +=
            line.rfind(std::string(25, ' '), 0) == 0 && line.size() > 25 && line[25] != ' ';
        in_costs = (in_costs || line.rfind("Most take seconds", 0) == 0) &&
                   line.rfind("grains figure --scene", 0) != 0;
        costs += in_costs ? 1 : 0;
    }
    EXPECT_GE(costs, 2u) << text;
    EXPECT_NE(text.find("NkkvsT about 11"), std::string::npos) << text;
    EXPECT_EQ(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')),
              listed + continued + costs + 3)
        << text;
    EXPECT_EQ(text.find(" ..."), std::string::npos) << "a description cut short: " << text;
    // One line each, from the scene's own comment, without the paper's figure name again.
    EXPECT_NE(text.find("AllPart_w"), std::string::npos);
    EXPECT_NE(text.find("the N = 30 device at p = 0.1 (on) and 3.2e-2 (off); omega = 14.9."),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("(a) b = 1e-2, p_on = 0.1"), std::string::npos) << text;
    EXPECT_EQ(text.find("Paper Fig."), std::string::npos) << text;
    for (std::istringstream in(text); !in.eof();) {
        std::string line;
        std::getline(in, line);
        if (line.find("/share/grains/scenes/paper") == std::string::npos) { // not the folder's
            EXPECT_LE(line.size(), 120u) << line;
        }
    }
    EXPECT_NE(slurp(d / "log").find("grains figure --scene FILE"), std::string::npos);
    // With options that only say how to run (--threads) it is the list too; with one that says
    // what to run or where (--out, --set) but no name it is refused, naming the figures.
    EXPECT_EQ(run_cli({"figure", "--threads", "1"}, d / "log"), 0) << slurp(d / "log");
    EXPECT_NE(slurp(d / "log").find("grains figure --scene FILE"), std::string::npos);
    EXPECT_EQ(run_cli({"figure", "--out", (d / "o").string()}, d / "log"), 64) << slurp(d / "log");
    EXPECT_NE(slurp(d / "log").find("needs a figure name"), std::string::npos);
    EXPECT_FALSE(fs::exists(d / "o"));
    fs::remove_all(d);
}

// At p = 0.175 and 0.2 the device's omega0 = 14.9 lies in a gap that is not the widest: the
// row names the gap that holds it, and says it is not the widest.
TEST(CliEndToEnd, SpectrumSweepNamesTheGapThatHoldsTheTarget) {
    const fs::path d = scratch("target_gap");
    ASSERT_EQ(run_cli({"sweep", "--over", "pressure.target", "--values", "0.05,0.175,0.2", "--out",
                       (d / "s").string()},
                      d / "log"),
              0)
        << slurp(d / "log");
    const std::string log = slurp(d / "log");
    EXPECT_NE(log.find("w0_gap_lo"), std::string::npos) << log;
    EXPECT_NE(log.find("lies in a narrower gap than the widest"), std::string::npos) << log;
    int held = 0;
    for (const auto& row : read_sweep(d / "s" / "sweep.csv")) {
        const double lo = num(row, "target_gap_low"), hi = num(row, "target_gap_high");
        if (num(row, "target_in_gap") == 1.0) {
            EXPECT_LE(lo, 14.9);
            EXPECT_GE(hi, 14.9);
            EXPECT_GT(hi - lo, 1.0); // analysis.gap_threshold
            held += !(num(row, "gap_low") <= 14.9 && 14.9 <= num(row, "gap_high"));
        } else {
            EXPECT_TRUE(std::isnan(lo) && std::isnan(hi)) << lo << " " << hi;
        }
    }
    EXPECT_GE(held, 1) << "a row whose widest gap does not hold the target: " << log;
    fs::remove_all(d);
}

// An MD refinement stopped by its values' error: both uncertainties stated and named, the
// headline giving the larger.
static void check_md_refine_uncertainties(const nlohmann::json& r, const std::string& log) {
    EXPECT_FALSE(r["converged"].get<bool>()) << r.dump();
    EXPECT_NE(r.value("stopped", "").find("more points cannot place it better"), std::string::npos)
        << r.dump();
    // Both uncertainties, named.
    EXPECT_NE(log.find("bracket_location_error"), std::string::npos) << log;
    EXPECT_NE(log.find("location_error_from_value"), std::string::npos) << log;
    EXPECT_DOUBLE_EQ(r["bracket_location_error"].get<double>(), r["location_error"].get<double>());
    const nlohmann::json& e = r["location_error_from_value"];
    ASSERT_TRUE(e["ok"].get<bool>()) << e.dump();
    EXPECT_DOUBLE_EQ(e["sigma"].get<double>(), r["error"].get<double>());
    EXPECT_NEAR(e["dx"].get<double>(),
                std::sqrt(2.0 * e["sigma"].get<double>() / -e["curvature"].get<double>()),
                1e-12 * e["dx"].get<double>());
    EXPECT_GE(e["dx"].get<double>(), r["bracket_location_error"].get<double>());
    // The headline gives the location with the larger of the two.
    char dx[32];
    std::snprintf(dx, sizeof dx, " +- %.2g after ", e["dx"].get<double>());
    const std::string head = log.substr(log.find("refine gain: maximum"));
    EXPECT_NE(head.substr(0, head.find('\n')).find(dx), std::string::npos) << dx << "\n" << head;
}

// --refine: each refinement point says on stderr which of about how many it is and its
// bracket; the rows print the swept key apart; the result states the bracket and, for MD, the
// location's uncertainty from the column's error, each named; MD stops once the bracket is inside
// that uncertainty (linear response, without an error, goes on to the tolerance).
TEST(CliEndToEnd, SweepRefineShowsProgressAndBothUncertainties) {
    const fs::path d = scratch("refine_progress");
    ASSERT_EQ(run_cli({"sweep", "--measure", "gain", "--over", "drive.omega", "--values",
                       "14.3:14.6:7", "--set", "gain.method=linear", "--refine", "gain",
                       "--refine-tol", "1e-5", "--out", (d / "r").string()},
                      d / "log"),
              0)
        << slurp(d / "log");
    const std::string log = slurp(d / "log");
    const nlohmann::json r = read_json(d / "r" / "summary.json")["refine"];
    EXPECT_TRUE(r["converged"].get<bool>()) << r.dump();
    EXPECT_FALSE(r.contains("stopped")) << r.dump();
    ASSERT_TRUE(r["bracketed"].get<bool>()) << r.dump();
    const int n = r["points"].get<int>();
    ASSERT_GE(n, 5);
    for (int k = 1; k <= n; ++k) {
        const std::string at = "sweep: refine gain: point " + std::to_string(k) + " of about ";
        EXPECT_NE(log.find(at), std::string::npos) << at << log;
        EXPECT_NE(log.find(" inside ["), std::string::npos) << log;
    }
    EXPECT_NE(log.find("finished: drive.omega = "), std::string::npos) << log;
    // The printed rows tell their values apart.
    std::vector<std::string> shown;
    for (std::istringstream in(log); !in.eof();) {
        std::string line;
        std::getline(in, line);
        if (line.find("(refine ") != std::string::npos || (line.rfind("14.", 0) == 0))
            shown.push_back(line.substr(0, line.find(' ')));
    }
    ASSERT_EQ(shown.size(), 7u + static_cast<std::size_t>(n)) << log;
    std::sort(shown.begin(), shown.end());
    EXPECT_EQ(std::adjacent_find(shown.begin(), shown.end()), shown.end()) << log;
    // MD, short runs: the values' error places the maximum more loosely than the grid's
    // bracket already does, so no point is added and the reason is given.
    ASSERT_EQ(run_cli({"sweep", "--measure", "gain", "--over", "drive.omega", "--values",
                       "14.3:14.6:7", "--set", "gain.periods=300", "--refine", "gain",
                       "--refine-tol", "1e-5", "--out", (d / "md").string()},
                      d / "log"),
              0)
        << slurp(d / "log");
    const std::string md_log = slurp(d / "log");
    const nlohmann::json md = read_json(d / "md" / "summary.json")["refine"];
    check_md_refine_uncertainties(md, md_log);
    // Its value is resolved (0.034 +- 0.019) but the location its error allows (+- 0.11) reaches
    // past the grid: no maximum is resolved, and the output says so.
    EXPECT_FALSE(md["resolved"].get<bool>()) << md.dump();
    EXPECT_NE(md_log.find("no maximum is resolved"), std::string::npos) << md_log;
    EXPECT_TRUE(r["resolved"].get<bool>()) << r.dump();
    EXPECT_EQ(log.find("no maximum is resolved"), std::string::npos) << log;
    fs::remove_all(d);
}

// A figure scene of the user's whose curves cannot run (the docs' gain_sweep example without the
// device's keys: no drive) is bad input: one error naming the key, exit 2, nothing written and
// no plot attempted (it failed late, as a failed part, with a Python traceback).
TEST(CliEndToEnd, AFigureSceneItsPartsCannotRunIsRefusedAsBadInput) {
    const fs::path d = scratch("figure_bad_parts");
    std::ofstream(d / "my fig.v2.toml") << "[figure]\nkind = \"gain_sweep\"\ntitle = \"gain\"\n"
                                           "over = \"drive.omega\"\nvalues = \"14:15:3\"\n"
                                           "labels = [\"device\"]\n";
    EXPECT_EQ(run_cli({"figure", "--scene", (d / "my fig.v2.toml").string(), "--out",
                       (d / "out").string()},
                      d / "log"),
              2);
    const std::string log = slurp(d / "log");
    EXPECT_NE(log.find("key 'drive.enabled' must be true to measure a gain"), std::string::npos)
        << log;
    EXPECT_EQ(log.find("Traceback"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(d / "out")) << log;
    fs::remove_all(d);
}
