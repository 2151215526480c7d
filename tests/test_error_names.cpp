// Errors name what the user set: an extreme-value fuzz over many keys for
// gain, switch, run, spectrum, vacf and info through the built binary, and every hint a refusal
// gives ("use KEY <= V") followed to a scene that is no longer refused.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "io/checks.hpp"
#include "io/scene_file.hpp"
#include "measurements/measurements.hpp"
#include "protocols/scene.hpp"
#include "run_binary.hpp"

using namespace grains;
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kValues = {"0",    "5e-324", "1e-300",  "1e-30",
                                          "1e30", "1e300",  "1.8e308", "-1"};

struct Command {
    std::string name;
    std::vector<std::string> base; // keeps an accepted run short
    std::vector<std::string> keys; // fuzzed, each alone on top of base
};

const std::vector<std::string> kCommon = {"dynamics.dt",    "drive.omega",   "pressure.target",
                                          "model.eps",      "lattice.sigma", "dynamics.damping",
                                          "drive.amplitude"};

std::vector<std::string> with_common(std::vector<std::string> extra) {
    extra.insert(extra.begin(), kCommon.begin(), kCommon.end());
    return extra;
}

const std::vector<Command>& commands() {
    static const std::vector<Command> c = {
        {"gain", {"gain.periods=20"}, with_common({"gain.p_off", "gain.periods"})},
        {"switch",
         {"switch.before_periods=20", "switch.after_periods=20", "switch.window_periods=4",
          "switch.hop_periods=1"},
         with_common({"gain.p_off", "switch.before_periods", "switch.after_periods"})},
        {"run", {"run.periods=2"}, with_common({"run.periods", "run.duration"})},
        {"vacf", {"vacf.duration=2", "vacf.k0_per_n=[1e-8]"}, with_common({"vacf.duration"})},
        {"spectrum", {}, with_common({})},
        {"info", {}, with_common({})}};
    return c;
}

// The keys the built-in device's scene file sets (dotted).
std::set<std::string> scene_file_keys() {
    std::set<std::string> keys;
    const toml::table t = toml::parse(builtin_device_scene());
    for (const auto& [section, v] : t)
        if (const toml::table* s = v.as_table())
            for (const auto& [k, unused] : *s)
                keys.insert(std::string(section.str()) + "." + std::string(k.str()));
    return keys;
}

using ChildRun = test_support::TimedRun;

ChildRun run_with_timeout(const std::vector<std::string>& args, const fs::path& log,
                          double seconds) {
    return test_support::run_grains_timed(args, log, seconds);
}

std::string error_line(const std::string& log) {
    const std::size_t at = log.rfind("grains: error: ");
    if (at == std::string::npos)
        return "";
    return log.substr(at, log.find('\n', at) - at);
}

// Integers beyond 2^53 in magnitude (an overflowed count) and negative step counts.
std::string overflowed_numbers(const std::string& msg) {
    std::string bad;
    static const std::regex integer(R"((^|[^0-9.eE+-])(-?[0-9]{16,})(?![0-9.eE]))");
    for (auto it = std::sregex_iterator(msg.begin(), msg.end(), integer);
         it != std::sregex_iterator(); ++it)
        if (std::abs(std::stod((*it)[2].str())) > 9007199254740992.0)
            bad.append(" ").append((*it)[2].str());
    static const std::regex negative_steps(R"(-[0-9.e+]+ steps)");
    for (auto it = std::sregex_iterator(msg.begin(), msg.end(), negative_steps);
         it != std::sregex_iterator(); ++it)
        bad.append(" ").append(it->str());
    return bad;
}

std::string primary_key(const std::string& msg) {
    static const std::regex key(R"(key '([a-z_]+\.[a-z_0-9]+)')");
    std::smatch m;
    return std::regex_search(msg, m, key) ? m[1].str() : "";
}

} // namespace

TEST(ErrorNames, ExtremeValuesAreRefusedNamingTheKeySetOrRunFinite) {
    const fs::path dir =
        fs::temp_directory_path() / ("grains_error_names_" + std::to_string(getpid()));
    fs::create_directories(dir);
    const std::set<std::string> in_file = scene_file_keys();
    const auto t0 = std::chrono::steady_clock::now();
    int runs = 0, refused = 0;
    for (const Command& c : commands())
        for (const std::string& key : c.keys)
            for (const std::string& value : kValues) {
                std::vector<std::string> args = {c.name, "--threads", "1"};
                std::set<std::string> set = in_file;
                for (const std::string& b : c.base) {
                    args.insert(args.end(), {"--set", b});
                    set.insert(b.substr(0, b.find('=')));
                }
                args.insert(args.end(), {"--set", key + "=" + value});
                set.insert(key);
                // Its own folder: without --out vacf writes to out/vacf, shared by every test
                // that runs in ctest's working folder.
                if (c.name == "vacf")
                    args.insert(args.end(), {"--out", (dir / "out").string()});
                const std::string what = c.name + " " + key + "=" + value;
                const ChildRun r = run_with_timeout(args, dir / "log", 30);
                ++runs;
                // 0, 2, a key the command does not read (64, naming it), or a failure while
                // running (1, 3) that names the key set; never a crash.
                const bool names_key = error_line(r.log).find(key) != std::string::npos;
                ASSERT_TRUE(
                    r.rc == 0 || r.rc == 2 || ((r.rc == 1 || r.rc == 3) && names_key) ||
                    (r.rc == 64 && names_key && r.log.find("does not read") != std::string::npos))
                    << what << ": exit " << r.rc << "\n"
                    << r.log;
                if (r.rc == 0) {
                    static const std::regex non_finite(R"(\b(nan|inf|-nan|-inf)\b)",
                                                       std::regex::icase);
                    EXPECT_FALSE(std::regex_search(r.log, non_finite)) << what << "\n" << r.log;
                    continue;
                }
                ++refused;
                const std::string msg = error_line(r.log);
                ASSERT_FALSE(msg.empty()) << what << "\n" << r.log;
                EXPECT_EQ(overflowed_numbers(msg), "") << what << ": " << msg;
                EXPECT_NE(msg.find(key), std::string::npos)
                    << what << ": the error does not name the key set: " << msg;
                const std::string named = primary_key(msg);
                if (!named.empty()) {
                    EXPECT_TRUE(set.count(named)) << what << ": names '" << named
                                                  << "', set neither on the command line nor in "
                                                     "the scene file: "
                                                  << msg;
                }
            }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%d runs, %d refused, %.1f s\n", runs, refused, seconds);
    EXPECT_GT(refused, runs / 2);
    fs::remove_all(dir);
}

namespace {

// The error the device scene with these overrides gets before anything runs: parse, lattice,
// time step, the measurement's check, and for gain and switch the off state's parse and check.
std::string refusal(const std::vector<std::string>& sets, Measurement m) {
    try {
        const SceneText t{builtin_device_scene(), "<built-in device>"};
        const Scene sc = parse_scene(t.text, t.source, sets);
        check_measurement(sc, m);
        if ((m == Measurement::gain && sc.gain.p_off > 0.0) || m == Measurement::switching) {
            const Scene off = off_state_scene(t, sets, sc);
            as_off_state([&] { check_measurement(off, m); });
        }
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

} // namespace

// Every hint "use KEY >= V", "use KEY <= V" (or "use p >= V", said of the key refused) that a
// refusal of the fuzz gives is followed: the scene with KEY = V is not refused.
TEST(ErrorNames, EveryHintFollowedGivesASceneThatIsNotRefused) {
    static const std::regex hint(R"(use ([a-z_]+(?:\.[a-z_0-9]+)?) (<=|>=|<) ([-+0-9.e]+))");
    const std::vector<std::pair<std::string, Measurement>> ms = {{"gain", Measurement::gain},
                                                                 {"switch", Measurement::switching},
                                                                 {"run", Measurement::run},
                                                                 {"vacf", Measurement::vacf}};
    int hints = 0;
    for (const auto& [name, m] : ms) {
        const Command* c = nullptr;
        for (const Command& k : commands())
            if (k.name == name)
                c = &k;
        ASSERT_NE(c, nullptr);
        std::vector<std::string> keys = c->keys;
        keys.insert(keys.end(), {"gain.sample_every=100000", "run.duration", "vacf.sample_every"});
        for (const std::string& key : keys)
            for (const std::string& value : kValues) {
                if (key.find('=') != std::string::npos && value != kValues.front())
                    continue; // a fixed setting: once
                std::vector<std::string> sets = c->base;
                if (key == "run.duration")
                    sets.push_back("run.periods=0");
                sets.push_back(key.find('=') != std::string::npos ? key : key + "=" + value);
                const std::string msg = refusal(sets, m);
                std::smatch h;
                if (msg.empty() || !std::regex_search(msg, h, hint))
                    continue;
                std::string k = h[1].str();
                if (k.find('.') == std::string::npos) // "use p >= V", "use dt <= V"
                    k = primary_key(msg);
                std::string v = h[3].str();
                if (h[2].str() == "<") // an integer bound: the largest below it
                    v = std::to_string(std::stol(v) - 1);
                ++hints;
                std::vector<std::string> followed = sets;
                followed.push_back(k + "=" + v);
                // Followed, the hint cures its refusal: the scene is accepted, or refused for
                // another key (a scale change such as model.eps = 1e30 moves every time scale,
                // and each key that depends on one is refused in turn, each with its own hint).
                const std::string after = refusal(followed, m);
                EXPECT_TRUE(after.empty() || primary_key(after) != k)
                    << name << " " << sets.back() << ": " << msg << "\n  followed: " << k << "="
                    << v << "\n  then: " << after;
            }
    }
    // Refusals the one-key fuzz does not reach: fewer than two steps a drive period at a set dt
    // (the automatic dt gives dynamics.steps_per_period), a subnormal amplitude or one of more
    // than half a diameter (the driven grain inside its neighbours), a fixed part of
    // a switch too long, a square wave of too many cycles.
    const std::vector<std::pair<std::vector<std::string>, Measurement>> more = {
        {{"gain.periods=20", "drive.omega=1000", "dynamics.dt=0.004"}, Measurement::gain},
        {{"gain.periods=20", "drive.omega=1000", "dynamics.dt=0.0021", "gain.sample_every=2"},
         Measurement::gain},
        {{"gain.periods=20", "drive.amplitude=1e-320"}, Measurement::gain},
        {{"gain.periods=20", "drive.amplitude=10"}, Measurement::gain},
        {{"drive.amplitude=0.6"}, Measurement::switching},
        {{"switch.before_periods=1e12"}, Measurement::switching},
        {{"switch.mode=square", "switch.half_periods=1e9", "switch.cycles=100000"},
         Measurement::switching},
        {{"run.periods=1e-9"}, Measurement::run},
        {{"run.periods=0", "run.duration=1e-9"}, Measurement::run},
        {{"run.periods=0", "run.duration=1e20"}, Measurement::run},
        {{"vacf.duration=1e20"}, Measurement::vacf}};
    for (const auto& [sets, m] : more) {
        const std::string msg = refusal(sets, m);
        std::smatch h;
        ASSERT_TRUE(std::regex_search(msg, h, hint)) << sets.back() << ": " << msg;
        std::string k = h[1].str(), v = h[3].str();
        if (h[2].str() == "<")
            v = std::to_string(std::stol(v) - 1);
        std::vector<std::string> followed = sets;
        followed.push_back(k + "=" + v);
        const std::string after = refusal(followed, m);
        EXPECT_TRUE(after.empty() || primary_key(after) != k)
            << sets.back() << ": " << msg << "\n  followed: " << k << "=" << v
            << "\n  then: " << after;
        ++hints;
    }
    EXPECT_GT(hints, 10);
}

// The off state's errors name gain.p_off, the key the user set, with its limit in its units.
TEST(ErrorNames, OffStateErrorsNameGainPOff) {
    for (const char* v : {"1e-300", "1e308", "1e-20", "5"}) {
        for (Measurement m : {Measurement::gain, Measurement::switching}) {
            const std::string msg = refusal({std::string("gain.p_off=") + v}, m);
            EXPECT_NE(msg.find("key 'gain.p_off'"), std::string::npos) << v << ": " << msg;
            EXPECT_EQ(msg.find("pressure.target"), std::string::npos) << v << ": " << msg;
        }
    }
    // Errors from relaxing the off state say the same.
    EXPECT_EQ(off_state_error("dev: key 'pressure.target' = 0.3: the relaxed packing is "
                              "unstable; lower pressure.target"),
              "dev: key 'gain.p_off' (the off state's pressure) = 0.3: the relaxed packing is "
              "unstable; lower gain.p_off");
}

// A count of steps is formed in floating point first: the overflowing time steps and drive
// frequencies (dynamics.dt = 5e-324, drive.omega = 1e-300) are refused naming dynamics.dt or
// drive.omega, with bounds that work.
TEST(ErrorNames, StepCountsNameTheTimeStepOrTheDriveFrequency) {
    struct Case {
        std::string set;
        Measurement m;
        std::string key;
    };
    for (const Case& c : {Case{"dynamics.dt=4.9e-324", Measurement::gain, "dynamics.dt"},
                          Case{"dynamics.dt=1e-300", Measurement::switching, "dynamics.dt"},
                          Case{"dynamics.dt=1e-300", Measurement::run, "dynamics.dt"},
                          Case{"drive.omega=1e-300", Measurement::gain, "drive.omega"},
                          Case{"drive.omega=1e-300", Measurement::switching, "drive.omega"},
                          Case{"drive.omega=1e-300", Measurement::run, "drive.omega"},
                          Case{"gain.periods=1e300", Measurement::gain, "gain.periods"},
                          Case{"switch.cycles=100000", Measurement::switching, "switch.cycles"}}) {
        std::vector<std::string> sets = {c.set};
        if (c.key == "switch.cycles")
            sets = {"switch.mode=square", "switch.half_periods=1e9", c.set};
        const std::string msg = refusal(sets, c.m);
        EXPECT_EQ(primary_key(msg), c.key) << c.set << ": " << msg;
        EXPECT_EQ(overflowed_numbers(msg), "") << c.set << ": " << msg;
    }
}

// gain.p_off = 0.3 relaxes to an unstable packing: refused naming gain.p_off before the on
// state is driven (it was reported as pressure.target after the whole on-state run).
TEST(ErrorNames, AnUnstableOffStateIsRefusedBeforeTheOnStateIsDriven) {
    const fs::path dir =
        fs::temp_directory_path() / ("grains_error_names_off_" + std::to_string(getpid()));
    fs::create_directories(dir);
    for (const char* threads : {"1", "2"}) {
        const ChildRun r = run_with_timeout(
            {"gain", "--threads", threads, "--set", "gain.p_off=0.3"}, dir / "log", 60);
        EXPECT_EQ(r.rc, 2) << r.log;
        EXPECT_NE(error_line(r.log).find("key 'gain.p_off'"), std::string::npos) << r.log;
        EXPECT_NE(error_line(r.log).find("unstable"), std::string::npos) << r.log;
        EXPECT_EQ(r.log.find("gain p="), std::string::npos) << "the on state was driven: " << r.log;
    }
    fs::remove_all(dir);
}

// A hint that does not work is not given: a periodic 4 x 6 cell that the relaxation inflates
// beyond what it holds said "lower pressure.target or enlarge lattice.nx / lattice.ny", yet a
// lower target (0.6) is refused the same way and a wider cell (nx = 6) does not reach the target.
TEST(ErrorNames, TheCellRefusalGivesNoHintThatFails) {
    const fs::path dir =
        fs::temp_directory_path() / ("grains_error_names_cell_" + std::to_string(getpid()));
    fs::create_directories(dir);
    auto info = [&](const std::string& p, const std::string& nx) {
        return run_with_timeout({"info", "--set", "lattice.boundary=periodic", "--set",
                                 "lattice.nx=" + nx, "--set", "lattice.ny=6", "--set",
                                 "masses.pattern=uniform", "--set", "pressure.target=" + p},
                                dir / "log", 60);
    };
    const ChildRun r = info("1.1", "4");
    ASSERT_EQ(r.rc, 2) << r.log;
    const std::string msg = error_line(r.log);
    EXPECT_NE(msg.find("inflates the grains beyond what the cell holds"), std::string::npos) << msg;
    EXPECT_EQ(msg.find("lower "), std::string::npos) << msg;
    EXPECT_EQ(msg.find("enlarge"), std::string::npos) << msg;
    // Why: neither way out the old hint named makes the scene run.
    EXPECT_NE(error_line(info("0.6", "4").log).find("beyond what the cell holds"),
              std::string::npos);
    EXPECT_EQ(info("1.1", "6").rc, 2);
    fs::remove_all(dir);
}

// The qualitative hints of the scene's own checks, followed: "enlarge the lattice" (a periodic
// side below twice the neighbour range) and "use run.duration" (run.periods without a drive).
TEST(ErrorNames, TheScenesQualitativeHintsWork) {
    const fs::path dir =
        fs::temp_directory_path() / ("grains_error_names_scene_" + std::to_string(getpid()));
    fs::create_directories(dir);
    const std::vector<std::string> cell = {"info",
                                           "--set",
                                           "lattice.boundary=periodic",
                                           "--set",
                                           "lattice.ny=6",
                                           "--set",
                                           "masses.pattern=uniform",
                                           "--set",
                                           "pressure.target=0.05",
                                           "--set"};
    auto with = [](std::vector<std::string> a, const std::vector<std::string>& more) {
        a.insert(a.end(), more.begin(), more.end());
        return a;
    };
    ChildRun r = run_with_timeout(with(cell, {"lattice.nx=2"}), dir / "log", 60);
    ASSERT_EQ(r.rc, 2) << r.log;
    EXPECT_NE(error_line(r.log).find("key 'lattice.nx'"), std::string::npos) << r.log;
    EXPECT_NE(error_line(r.log).find("enlarge the lattice"), std::string::npos) << r.log;
    EXPECT_EQ(run_with_timeout(with(cell, {"lattice.nx=4"}), dir / "log", 60).rc, 0);
    r = run_with_timeout({"info", "--set", "drive.enabled=false"}, dir / "log", 60);
    ASSERT_EQ(r.rc, 2) << r.log;
    EXPECT_NE(error_line(r.log).find("use run.duration"), std::string::npos) << r.log;
    r = run_with_timeout({"info", "--set", "drive.enabled=false", "--set", "run.periods=0", "--set",
                          "run.duration=1"},
                         dir / "log", 60);
    EXPECT_EQ(r.rc, 0) << r.log;
    fs::remove_all(dir);
}

TEST(ErrorNames, CrystallizeExtremeValuesAreRefusedNamingTheKeyOrRun) {
    // Both kinds of shipped crystallisation scene, every time, temperature, damping, pressure,
    // barostat, time-step and knob key at extreme values: a short run that ends (exit 0), or a
    // refusal before any work (exit 2) naming that key, with no overflowed count and no number
    // printed in %f's hundreds of digits.
    const fs::path dir =
        fs::temp_directory_path() / ("grains_error_names_cr_" + std::to_string(getpid()));
    fs::create_directories(dir);
    const std::vector<std::string> values = {"0",       "5e-324", "1e-300", "1e300",
                                             "1.8e308", "-1",     "nan",    "inf"};
    const std::vector<std::string> keys = {"crystallize.melt_time",
                                           "crystallize.max_time",
                                           "crystallize.round_time",
                                           "crystallize.start_temperature",
                                           "crystallize.stop_temperature",
                                           "crystallize.damping",
                                           "crystallize.rotational_damping",
                                           "crystallize.pressure",
                                           "crystallize.barostat_mass",
                                           "crystallize.barostat_damping",
                                           "dynamics.dt",
                                           "dynamics.dt_safety",
                                           "knobs.offset",
                                           "knobs.inertia"};
    static const std::regex long_number(R"([0-9]{20,})");
    int runs = 0, refused = 0;
    for (const char* scene : {"crystallize.toml", "crystallize_umbrella.toml"})
        for (const std::string& key : keys)
            for (const std::string& value : values) {
                std::vector<std::string> args = {
                    "crystallize", std::string(GRAINS_SOURCE_DIR) + "/scenes/" + scene,
                    "--threads",   "1",
                    "--set",       "crystallize.initial_conditions=1",
                    "--set",       "crystallize.copies=2",
                    "--set",       "crystallize.melt_time=5",
                    "--set",       "crystallize.max_time=10",
                    "--set",       "crystallize.round_time=5",
                    "--set",       key + "=" + value};
                // Its own folder: without --out crystallize writes to out/crystallize.
                args.insert(args.end(), {"--out", (dir / "out").string()});
                const std::string what = std::string(scene) + " " + key + "=" + value;
                const ChildRun r = run_with_timeout(args, dir / "log", 60);
                ++runs;
                ASSERT_TRUE(r.rc == 0 || r.rc == 2) << what << ": exit " << r.rc << "\n" << r.log;
                // No key takes NaN or an infinity, and no phase 1e300 time units: those runs
                // would skip the phase (an overflowed step count) or never end.
                const bool umbrella = std::string(scene) == "crystallize_umbrella.toml";
                const bool phase = key == "crystallize.melt_time" ||
                                   key == "crystallize.max_time" ||
                                   (umbrella && key == "crystallize.round_time");
                const bool huge = value == "1e300" || value == "1.8e308";
                if (value == "nan" || value == "inf" || (phase && huge)) {
                    EXPECT_EQ(r.rc, 2) << what << " ran:\n" << r.log;
                }
                if (r.rc == 0)
                    continue;
                ++refused;
                const std::string msg = error_line(r.log);
                EXPECT_EQ(overflowed_numbers(msg), "") << what << ": " << msg;
                EXPECT_FALSE(std::regex_search(msg, long_number)) << what << ": " << msg;
                EXPECT_NE(msg.find(key), std::string::npos)
                    << what << ": the error does not name the key set: " << msg;
            }
    std::printf("%d runs, %d refused\n", runs, refused);
    fs::remove_all(dir);
}

TEST(ErrorNames, OverridesOutOfRangeAreNumbersNotWords) {
    // A --set number TOML cannot hold was taken as a word ("must be a number, got string").
    for (const char* v : {"99999999999999999999", "1e999", "-1e999"}) {
        try {
            (void)parse_scene(builtin_device_scene(), "<built-in device>",
                              {std::string("dynamics.damping=") + v});
            ADD_FAILURE() << v << " accepted";
        } catch (const SceneError& e) {
            EXPECT_NE(std::string(e.what()).find("is a number out of range"), std::string::npos)
                << e.what();
        }
    }
    // A bare word is still a string.
    EXPECT_NO_THROW(
        (void)parse_scene(builtin_device_scene(), "<built-in device>", {"masses.pattern=d"}));
}

TEST(ErrorNames, ASkinTooLongForTheBoxIsNamedAndItsHintWorks) {
    // dynamics.skin = 10 was blamed on lattice.lx ("enlarge the lattice").
    const fs::path dir =
        fs::temp_directory_path() / ("grains_error_names_skin_" + std::to_string(getpid()));
    fs::create_directories(dir);
    const std::vector<std::string> base = {
        "crystallize", std::string(GRAINS_SOURCE_DIR) + "/scenes/crystallize.toml",
        "--threads",   "1",
        "--set",       "crystallize.initial_conditions=1",
        "--set",       "crystallize.max_time=20",
        "--set",       "crystallize.melt_time=5",
        "--out",       (dir / "out").string()}; // not out/crystallize, shared by every test
    std::vector<std::string> a = base;
    a.insert(a.end(), {"--set", "dynamics.skin=10"});
    ChildRun r = run_with_timeout(a, dir / "log", 60);
    ASSERT_EQ(r.rc, 2) << r.log;
    const std::string msg = error_line(r.log);
    EXPECT_EQ(primary_key(msg), "dynamics.skin") << msg;
    // The schema's range ([1e-06, 1]) or, for a box too small for the skin, a bound of its own.
    const std::size_t at = msg.find("use dynamics.skin <= ");
    const std::string bound = at != std::string::npos ? msg.substr(at + 21) : "1";
    EXPECT_TRUE(at != std::string::npos || msg.find("[1e-06, 1]") != std::string::npos) << msg;
    std::vector<std::string> b = base;
    b.insert(b.end(), {"--set", "dynamics.skin=" + bound});
    r = run_with_timeout(b, dir / "log", 60);
    EXPECT_EQ(r.rc, 0) << "dynamics.skin=" << bound << ":\n" << r.log;
    fs::remove_all(dir);
}
