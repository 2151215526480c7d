// Issue 24, class 5: a key's range in the schema is what runs. Every key of the crystallize and
// knobs tables, the pressure keys and gain.p_off, at its range's ends and a few points inside,
// on the shipped crystallisation scenes (walls: scenes/crystallize.toml, periodic:
// scenes/crystallize_pressure.toml, umbrella: scenes/crystallize_umbrella.toml): each value
// either runs to its end (exit 0, a summary.json of finite numbers) or is refused before any
// work (exit 2, one line naming the key, no output folder, quick). The built grains runs as a
// child, on short runs (one initial condition, 5 + 20 time units, two umbrella copies).
#include <algorithm>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "run_binary.hpp"

namespace {

namespace fs = std::filesystem;

enum class Want { run, refuse, unread };

struct RangeCase {
    std::string name;  // the test's name
    std::string scene; // under scenes/
    std::vector<std::string> sets;
    Want want = Want::run;
    std::string key; // refused: the key the one line names
};

const char* kWalls = "crystallize.toml";
const char* kPeriodic = "crystallize_pressure.toml";
const char* kUmbrella = "crystallize_umbrella.toml";

// The walled scene with the piston at a pressure it takes.
// The piston at p = 0.01 unless `more` sets the pressure itself (a key is --set once).
std::vector<std::string> piston(std::vector<std::string> more) {
    std::vector<std::string> s = {"crystallize.ensemble=constant_pressure"};
    if (std::none_of(more.begin(), more.end(), [](const std::string& kv) {
            return kv.rfind("crystallize.pressure=", 0) == 0;
        }))
        s.push_back("crystallize.pressure=0.01");
    s.insert(s.end(), more.begin(), more.end());
    return s;
}

void PrintTo(const RangeCase& c, std::ostream* os) {
    *os << c.name;
}

// GRAINS_TEST_BINARY=/path/to/grains runs the cases against another build (an older one, to
// see them fail there).
std::string grains_binary() {
    const char* other = std::getenv("GRAINS_TEST_BINARY");
    return other && *other ? other : GRAINS_BINARY;
}

RangeCase run(std::string name, std::string scene, std::vector<std::string> sets) {
    return {std::move(name), std::move(scene), std::move(sets), Want::run, ""};
}
RangeCase refuse(std::string name, std::string scene, std::vector<std::string> sets,
                 std::string key) {
    return {std::move(name), std::move(scene), std::move(sets), Want::refuse, std::move(key)};
}

// A valid value of a key crystallize does not read: refused as a usage error (it would change
// nothing), naming the key, before any work.
RangeCase unread(std::string name, std::string scene, std::vector<std::string> sets,
                 std::string key) {
    return {std::move(name), std::move(scene), std::move(sets), Want::unread, std::move(key)};
}

std::vector<RangeCase> cases() {
    std::vector<RangeCase> c;
    // knobs.n: one of 0, 3, 6 (the schema said [0, 6]; 1, 2, 4, 5 were refused only later).
    for (const char* n : {"0", "3", "6"}) {
        c.push_back(
            run(std::string("KnobsN") + n + "Walls", kWalls, {std::string("knobs.n=") + n}));
        c.push_back(
            run(std::string("KnobsN") + n + "Periodic", kPeriodic, {std::string("knobs.n=") + n}));
    }
    c.push_back(refuse("KnobsN4", kWalls, {"knobs.n=4"}, "knobs.n"));
    c.push_back(refuse("KnobsN1Periodic", kPeriodic, {"knobs.n=1"}, "knobs.n"));
    c.push_back(refuse("KnobsN7", kWalls, {"knobs.n=7"}, "knobs.n"));
    c.push_back(refuse("KnobsNMinus1", kWalls, {"knobs.n=-1"}, "knobs.n"));
    // knobs.count: [0, the number of grains].
    c.push_back(run("KnobsCount0", kWalls, {"knobs.count=0"}));
    c.push_back(run("KnobsCountAllWalls", kWalls, {"knobs.count=30"}));
    c.push_back(run("KnobsCountAllPeriodic", kPeriodic, {"knobs.count=30"}));
    c.push_back(refuse("KnobsCountAboveGrains", kWalls, {"knobs.count=31"}, "knobs.count"));
    // knobs.offset: [0, 1], long knobs between walls included (failed from 0.8 up).
    const std::vector<std::pair<const char*, const char*>> offsets = {
        {"0", "0"}, {"0_25", "0.25"}, {"0_75", "0.75"}, {"0_8", "0.8"}, {"0_9", "0.9"}, {"1", "1"}};
    for (const auto& [tag, v] : offsets) {
        c.push_back(run(std::string("KnobsOffset") + tag + "Walls", kWalls,
                        {std::string("knobs.offset=") + v}));
        c.push_back(run(std::string("KnobsOffset") + tag + "Periodic", kPeriodic,
                        {std::string("knobs.offset=") + v}));
    }
    c.push_back(run("KnobsOffset1Piston", kWalls, piston({"knobs.offset=1"})));
    c.push_back(run("KnobsOffset1Umbrella", kUmbrella, {"knobs.offset=1"}));
    c.push_back(run("KnobsOffset1CountAllWalls", kWalls, {"knobs.offset=1", "knobs.count=30"}));
    c.push_back(run("SixKnobsOffset0_75Walls", kWalls, {"knobs.n=6", "knobs.offset=0.75"}));
    c.push_back(run("SixKnobsOffset1Periodic", kPeriodic, {"knobs.n=6", "knobs.offset=1"}));
    c.push_back(
        refuse("SixKnobsOffset1Walls", kWalls, {"knobs.n=6", "knobs.offset=1"}, "knobs.offset"));
    c.push_back(refuse("KnobsOffsetAbove1", kWalls, {"knobs.offset=1.01"}, "knobs.offset"));
    c.push_back(refuse("KnobsOffsetNegative", kWalls, {"knobs.offset=-0.1"}, "knobs.offset"));
    // knobs.inertia: 0 (m sigma^2 / 8), at least 1/100 of that, no upper end.
    c.push_back(run("KnobsInertiaLowest", kWalls, {"knobs.inertia=0.00125"}));
    c.push_back(run("KnobsInertiaHuge", kPeriodic, {"knobs.inertia=1e100"}));
    c.push_back(refuse("KnobsInertiaTiny", kWalls, {"knobs.inertia=1e-12"}, "knobs.inertia"));
    c.push_back(refuse("KnobsInertiaNegative", kWalls, {"knobs.inertia=-1"}, "knobs.inertia"));
    // crystallize.initial_conditions, seed.
    c.push_back(run("InitialConditions3", kWalls, {"crystallize.initial_conditions=3"}));
    c.push_back(refuse("InitialConditions0", kWalls, {"crystallize.initial_conditions=0"},
                       "crystallize.initial_conditions"));
    c.push_back(refuse("InitialConditionsAboveEnd", kWalls,
                       {"crystallize.initial_conditions=100001"},
                       "crystallize.initial_conditions"));
    c.push_back(run("Seed0", kWalls, {"crystallize.seed=0"}));
    c.push_back(run("SeedMax", kPeriodic, {"crystallize.seed=9223372036854775807"}));
    c.push_back(refuse("SeedNegative", kWalls, {"crystallize.seed=-1"}, "crystallize.seed"));
    // crystallize.start_temperature: > 0, at most the time step's limit and, between walls,
    // eps / 40.
    c.push_back(
        run("StartTemperatureTiny", kWalls,
            {"crystallize.start_temperature=1e-300", "crystallize.stop_temperature=1e-302"}));
    // The stop below the start: cooling would end at once and report the liquid.
    c.push_back(refuse("StopTemperatureAtTheStart", kWalls, {"crystallize.stop_temperature=1e-3"},
                       "crystallize.stop_temperature"));
    c.push_back(run("StartTemperatureWallLimit", kWalls, {"crystallize.start_temperature=0.025"}));
    c.push_back(run("StartTemperatureWallLimitLongKnobs", kWalls,
                    {"crystallize.start_temperature=0.025", "knobs.offset=1"}));
    c.push_back(
        run("StartTemperatureHotPeriodic", kPeriodic, {"crystallize.start_temperature=0.7"}));
    c.push_back(refuse("StartTemperatureAboveWallLimit", kWalls,
                       {"crystallize.start_temperature=0.03"}, "crystallize.start_temperature"));
    c.push_back(refuse("StartTemperatureTooHotForDt", kPeriodic,
                       {"crystallize.start_temperature=1"}, "crystallize.start_temperature"));
    c.push_back(refuse("StartTemperature0", kWalls, {"crystallize.start_temperature=0"},
                       "crystallize.start_temperature"));
    // crystallize.melt_time, damping, rotational_damping, stop_temperature, max_time,
    // sample_every.
    c.push_back(run("MeltTime0", kWalls, {"crystallize.melt_time=0"}));
    c.push_back(
        refuse("MeltTimeNegative", kWalls, {"crystallize.melt_time=-1"}, "crystallize.melt_time"));
    c.push_back(run("DampingTiny", kWalls, {"crystallize.damping=1e-300"}));
    c.push_back(run("DampingHuge", kPeriodic, {"crystallize.damping=1e6"}));
    c.push_back(refuse("Damping0", kWalls, {"crystallize.damping=0"}, "crystallize.damping"));
    c.push_back(run("RotationalDamping0", kWalls, {"crystallize.rotational_damping=0"}));
    c.push_back(run("RotationalDampingHuge", kWalls, {"crystallize.rotational_damping=1e6"}));
    c.push_back(run("StopTemperatureTiny", kWalls, {"crystallize.stop_temperature=1e-300"}));
    c.push_back(refuse("StopTemperatureHuge", kPeriodic, {"crystallize.stop_temperature=1e300"},
                       "crystallize.stop_temperature"));
    c.push_back(refuse("StopTemperature0", kWalls, {"crystallize.stop_temperature=0"},
                       "crystallize.stop_temperature"));
    c.push_back(run("MaxTimeTiny", kWalls, {"crystallize.max_time=1e-9"}));
    c.push_back(refuse("MaxTime0", kWalls, {"crystallize.max_time=0"}, "crystallize.max_time"));
    c.push_back(run("SampleEvery1", kWalls, {"crystallize.sample_every=1"}));
    c.push_back(run("SampleEveryMax", kPeriodic, {"crystallize.sample_every=1000000000000"}));
    c.push_back(
        refuse("SampleEvery0", kWalls, {"crystallize.sample_every=0"}, "crystallize.sample_every"));
    // crystallize.ensemble.
    c.push_back(
        run("EnsembleConstantVolumePeriodic", kPeriodic, {"crystallize.ensemble=constant_volume"}));
    c.push_back(refuse("EnsembleConstantPressureWithoutPressure", kWalls,
                       {"crystallize.ensemble=constant_pressure"}, "crystallize.pressure"));
    c.push_back(refuse("EnsembleUnknown", kWalls, {"crystallize.ensemble=isobaric"},
                       "crystallize.ensemble"));
    // crystallize.pressure: > 0 up to the limit the box takes (periodic 1.04, walls 0.107);
    // 100 (periodic) and 1, 1e4 (walls) failed after the melt, only ~1e8 was refused.
    for (const auto& [tag, v] : std::vector<std::pair<const char*, const char*>>{
             {"Tiny", "1e-6"}, {"0_005", "0.005"}, {"0_5", "0.5"}, {"AtLimit", "1.04"}})
        c.push_back(run(std::string("PressurePeriodic") + tag, kPeriodic,
                        {std::string("crystallize.pressure=") + v}));
    c.push_back(run("PressurePeriodicAtLimitLongKnobs", kPeriodic,
                    {"crystallize.pressure=1.04", "knobs.offset=1"}));
    c.push_back(run("PressurePeriodicAtLimitNoKnobReach", kPeriodic,
                    {"crystallize.pressure=1.04", "knobs.offset=0"}));
    c.push_back(run("PressureUmbrellaAtLimit", kUmbrella, {"crystallize.pressure=1.04"}));
    for (const auto& [tag, v] : std::vector<std::pair<const char*, const char*>>{
             {"AboveLimit", "1.05"}, {"100", "100"}, {"1e30", "1e30"}})
        c.push_back(refuse(std::string("PressurePeriodic") + tag, kPeriodic,
                           {std::string("crystallize.pressure=") + v}, "crystallize.pressure"));
    c.push_back(refuse("PressureUmbrellaAboveLimit", kUmbrella, {"crystallize.pressure=1.05"},
                       "crystallize.pressure"));
    c.push_back(
        refuse("PressurePeriodic0", kPeriodic, {"crystallize.pressure=0"}, "crystallize.pressure"));
    for (const auto& [tag, v] : std::vector<std::pair<const char*, const char*>>{
             {"Tiny", "1e-6"}, {"0_05", "0.05"}, {"AtLimit", "0.107"}})
        c.push_back(run(std::string("PressurePiston") + tag, kWalls,
                        piston({std::string("crystallize.pressure=") + v})));
    c.push_back(run("PressurePistonAtLimitSixKnobs", kWalls,
                    piston({"crystallize.pressure=0.107", "knobs.n=6", "knobs.offset=0.75"})));
    for (const auto& [tag, v] : std::vector<std::pair<const char*, const char*>>{
             {"AboveLimit", "0.108"}, {"1", "1"}, {"1e4", "1e4"}})
        c.push_back(refuse(std::string("PressurePiston") + tag, kWalls,
                           piston({std::string("crystallize.pressure=") + v}),
                           "crystallize.pressure"));
    // crystallize.barostat_mass, barostat_damping (box barostat and piston).
    c.push_back(run("BarostatMassHugePeriodic", kPeriodic, {"crystallize.barostat_mass=1e300"}));
    c.push_back(run("BarostatMassHugePiston", kWalls, piston({"crystallize.barostat_mass=1e300"})));
    c.push_back(
        run("BarostatMassLightestPeriodic", kPeriodic, {"crystallize.barostat_mass=0.0077"}));
    c.push_back(
        run("BarostatMassLightestPiston", kWalls, piston({"crystallize.barostat_mass=0.3"})));
    c.push_back(refuse("BarostatMassTinyPeriodic", kPeriodic, {"crystallize.barostat_mass=1e-12"},
                       "crystallize.barostat_mass"));
    c.push_back(refuse("BarostatMassTinyPiston", kWalls,
                       piston({"crystallize.barostat_mass=1e-12"}), "crystallize.barostat_mass"));
    c.push_back(run("BarostatDamping0Periodic", kPeriodic, {"crystallize.barostat_damping=0"}));
    c.push_back(run("BarostatDamping0Piston", kWalls, piston({"crystallize.barostat_damping=0"})));
    c.push_back(refuse("BarostatDampingHugePeriodic", kPeriodic,
                       {"crystallize.barostat_damping=1e300"}, "crystallize.barostat_damping"));
    c.push_back(refuse("BarostatDampingHugePiston", kWalls,
                       piston({"crystallize.barostat_damping=1e300"}),
                       "crystallize.barostat_damping"));
    // crystallize.pressure_tolerance: [1e-6, 1].
    c.push_back(run("PressureToleranceLowest", kPeriodic, {"crystallize.pressure_tolerance=1e-6"}));
    c.push_back(run("PressureToleranceHighestPiston", kWalls,
                    piston({"crystallize.pressure_tolerance=1"})));
    c.push_back(refuse("PressureToleranceBelow", kPeriodic, {"crystallize.pressure_tolerance=1e-7"},
                       "crystallize.pressure_tolerance"));
    c.push_back(refuse("PressureToleranceAbove", kPeriodic, {"crystallize.pressure_tolerance=1.5"},
                       "crystallize.pressure_tolerance"));
    // crystallize.method and the umbrella keys.
    c.push_back(run("MethodCoolingOnUmbrellaScene", kUmbrella, {"crystallize.method=cooling"}));
    c.push_back(run("MethodUmbrellaWalls", kWalls, {"crystallize.method=umbrella"}));
    c.push_back(
        refuse("MethodUnknown", kWalls, {"crystallize.method=anneal"}, "crystallize.method"));
    c.push_back(run("Copies1", kUmbrella, {"crystallize.copies=1"}));
    c.push_back(refuse("Copies0", kUmbrella, {"crystallize.copies=0"}, "crystallize.copies"));
    c.push_back(
        refuse("CopiesAboveEnd", kUmbrella, {"crystallize.copies=10001"}, "crystallize.copies"));
    c.push_back(run("DeltaNLowest", kUmbrella, {"crystallize.delta_n=1e-4"}));
    c.push_back(run("DeltaN1", kUmbrella, {"crystallize.delta_n=1"}));
    c.push_back(
        refuse("DeltaNBelow", kUmbrella, {"crystallize.delta_n=5e-5"}, "crystallize.delta_n"));
    c.push_back(
        refuse("DeltaNAbove", kUmbrella, {"crystallize.delta_n=1.5"}, "crystallize.delta_n"));
    c.push_back(run("RoundTimeTiny", kUmbrella, {"crystallize.round_time=1e-9"}));
    c.push_back(
        refuse("RoundTime0", kUmbrella, {"crystallize.round_time=0"}, "crystallize.round_time"));
    c.push_back(run("WatchEvery1", kUmbrella, {"crystallize.watch_every=1"}));
    c.push_back(run("WatchEveryMax", kUmbrella, {"crystallize.watch_every=1000000000000"}));
    c.push_back(
        refuse("WatchEvery0", kUmbrella, {"crystallize.watch_every=0"}, "crystallize.watch_every"));
    c.push_back(run("SnapshotNkk", kWalls, {"crystallize.snapshot_nkk=[0, 3, 100]"}));
    c.push_back(refuse("SnapshotNkkNegative", kWalls, {"crystallize.snapshot_nkk=[-1]"},
                       "crystallize.snapshot_nkk"));
    // pressure.* (the device's inflation; crystallize does not use it) and gain.p_off: a value
    // out of range is refused by the scene, a valid one as a key crystallize does not read.
    c.push_back(unread("PressureTargetAtCap", kWalls, {"pressure.target=1.7"}, "pressure.target"));
    c.push_back(refuse("PressureTargetAboveCap", kWalls, {"pressure.target=2"}, "pressure.target"));
    c.push_back(unread("PressureIncludeWallsFalse", kWalls, {"pressure.include_walls=false"},
                       "pressure.include_walls"));
    c.push_back(unread("PressureControlSingle", kPeriodic, {"pressure.control=single"},
                       "pressure.control"));
    c.push_back(
        refuse("PressureControlUnknown", kWalls, {"pressure.control=some"}, "pressure.control"));
    c.push_back(unread("PressureControlDeltaEnds", kWalls, {"pressure.control_delta=-0.49"},
                       "pressure.control_delta"));
    c.push_back(refuse("PressureControlDeltaAtOpenEnd", kWalls, {"pressure.control_delta=0.5"},
                       "pressure.control_delta"));
    c.push_back(unread("GainPOff", kPeriodic, {"gain.p_off=1"}, "gain.p_off"));
    c.push_back(refuse("GainPOffNegative", kWalls, {"gain.p_off=-1"}, "gain.p_off"));
    return c;
}

struct Result {
    int rc = -1;
    std::string log;
    double seconds = 0.0;
    fs::path out;
};

fs::path fresh_dir(const std::string& name) {
    const fs::path d =
        fs::temp_directory_path() / ("grains_ranges_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(d);
    return d;
}

// Short runs: the case's own values come after, so they win.
Result run_crystallize(const std::string& scene, const std::vector<std::string>& sets,
                       const std::string& name) {
    Result r;
    r.out = fresh_dir(name);
    std::vector<std::string> args = {
        "crystallize", std::string(GRAINS_SOURCE_DIR) + "/scenes/" + scene, "--threads", "1"};
    // The short run's defaults, each unless the case sets that key itself (a key is --set once).
    for (const char* d :
         {"crystallize.initial_conditions=1", "crystallize.melt_time=5", "crystallize.max_time=20",
          "crystallize.copies=2", "crystallize.round_time=5"}) {
        const std::string key = std::string(d).substr(0, std::string(d).find('='));
        if (std::none_of(sets.begin(), sets.end(),
                         [&](const std::string& kv) { return kv.rfind(key + "=", 0) == 0; }))
            args.insert(args.end(), {"--set", d});
    }
    for (const std::string& s : sets) {
        args.push_back("--set");
        args.push_back(s);
    }
    args.push_back("--out");
    args.push_back(r.out.string());
    const fs::path log = fs::temp_directory_path() /
                         ("grains_ranges_" + std::to_string(::getpid()) + "_" + name + ".log");
    const auto t0 = std::chrono::steady_clock::now();
    r.rc = test_support::run_binary(grains_binary(), args, log);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.log = test_support::slurp(log);
    fs::remove(log);
    return r;
}

// Every number in the document, recursively; where one is not finite.
void expect_finite(const nlohmann::json& j, const std::string& where) {
    if (j.is_number_float())
        EXPECT_TRUE(std::isfinite(j.get<double>())) << where;
    else if (j.is_object())
        for (const auto& [k, v] : j.items())
            expect_finite(v, where + "." + k);
    else if (j.is_array())
        for (std::size_t i = 0; i < j.size(); ++i)
            expect_finite(j[i], where + "[" + std::to_string(i) + "]");
}

std::size_t line_count(const std::string& s) {
    std::size_t n = 0;
    bool in_line = false;
    for (char ch : s) {
        if (ch == '\n') {
            n += in_line;
            in_line = false;
        } else {
            in_line = true;
        }
    }
    return n + in_line;
}

class SchemaRanges : public ::testing::TestWithParam<RangeCase> {};

TEST_P(SchemaRanges, RunsToItsEndOrIsRefusedBeforeAnyWork) {
    const RangeCase& c = GetParam();
    const Result r = run_crystallize(c.scene, c.sets, c.name);
    if (c.want == Want::run) {
        ASSERT_EQ(r.rc, 0) << r.log;
        const fs::path summary = r.out / "summary.json";
        ASSERT_TRUE(fs::exists(summary)) << r.log;
        const nlohmann::json j = nlohmann::json::parse(test_support::slurp(summary));
        expect_finite(j, "summary");
        EXPECT_TRUE(fs::exists(r.out / "crystallize.csv"));
    } else if (c.want == Want::unread) {
        EXPECT_EQ(r.rc, 64) << r.log;
        EXPECT_EQ(line_count(r.log), 1u) << r.log;
        EXPECT_NE(r.log.find(c.key), std::string::npos) << r.log;
        EXPECT_NE(r.log.find("does not read"), std::string::npos) << r.log;
        EXPECT_FALSE(fs::exists(r.out)) << "a refused run wrote " << r.out;
    } else {
        EXPECT_EQ(r.rc, 2) << r.log;
        EXPECT_EQ(line_count(r.log), 1u) << r.log;
        EXPECT_NE(r.log.find("'" + c.key + "'"), std::string::npos) << r.log;
        EXPECT_FALSE(fs::exists(r.out)) << "a refused scene wrote " << r.out;
        EXPECT_LT(r.seconds, 5.0) << "refused only after " << r.seconds << " s";
    }
    fs::remove_all(r.out);
}

INSTANTIATE_TEST_SUITE_P(CrystallizeKeys, SchemaRanges, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<RangeCase>& i) { return i.param.name; });

// The number after `marker` in `text` (NaN when absent).
double number_after(const std::string& text, const std::string& marker) {
    const std::size_t at = text.find(marker);
    if (at == std::string::npos)
        return std::nan("");
    return std::strtod(text.c_str() + at + marker.size(), nullptr);
}

// "use at most T (or a smaller dynamics.dt)": both ways out run.
TEST(SchemaRangesHints, TooHotForTheStepHintIsEffective) {
    const Result hot = run_crystallize(kPeriodic, {"crystallize.start_temperature=1"}, "hot");
    ASSERT_EQ(hot.rc, 2) << hot.log;
    const double t_max = number_after(hot.log, "use at most ");
    const double dt = number_after(hot.log, "too hot for the time step ");
    ASSERT_TRUE(std::isfinite(t_max) && t_max > 0.0) << hot.log;
    ASSERT_TRUE(std::isfinite(dt) && dt > 0.0) << hot.log;
    ASSERT_NE(hot.log.find("or a smaller dynamics.dt"), std::string::npos) << hot.log;
    const Result cooler = run_crystallize(
        kPeriodic, {"crystallize.start_temperature=" + std::to_string(0.99 * t_max)}, "cooler");
    EXPECT_EQ(cooler.rc, 0) << cooler.log;
    // t_max ~ 1 / dt^2: the step that lets T = 1 through, with a margin.
    const double dt_small = 0.9 * dt * std::sqrt(t_max);
    const Result smaller = run_crystallize(
        kPeriodic, {"crystallize.start_temperature=1", "dynamics.dt=" + std::to_string(dt_small)},
        "smaller_dt");
    EXPECT_EQ(smaller.rc, 0) << smaller.log;
    fs::remove_all(cooler.out);
    fs::remove_all(smaller.out);
}

// "(a heavier or less damped piston)": a box barostat damped too hard for the step runs
// heavier, and less damped; a too light one is refused naming the lightest that runs.
TEST(SchemaRangesHints, BarostatHintsAreEffective) {
    const Result damped =
        run_crystallize(kPeriodic, {"crystallize.barostat_damping=1e3"}, "damped");
    ASSERT_EQ(damped.rc, 2) << damped.log;
    ASSERT_NE(damped.log.find("a heavier or less damped piston"), std::string::npos) << damped.log;
    const Result heavier = run_crystallize(
        kPeriodic, {"crystallize.barostat_damping=1e3", "crystallize.barostat_mass=10"}, "heavy");
    EXPECT_EQ(heavier.rc, 0) << heavier.log;
    // The automatic mass (from the coupling time) is ~1e-5 here: 1e-3 is still well damped.
    const Result less =
        run_crystallize(kPeriodic, {"crystallize.barostat_damping=1e-3"}, "less_damped");
    EXPECT_EQ(less.rc, 0) << less.log;
    const Result light = run_crystallize(kPeriodic, {"crystallize.barostat_mass=5e-8"}, "light");
    ASSERT_EQ(light.rc, 2) << light.log;
    const double w_min = number_after(light.log, "must be at least ");
    ASSERT_TRUE(std::isfinite(w_min) && w_min > 0.0) << light.log;
    const Result lightest = run_crystallize(
        kPeriodic, {"crystallize.barostat_mass=" + std::to_string(w_min * (1.0 + 1e-5))},
        "lightest");
    EXPECT_EQ(lightest.rc, 0) << lightest.log;
    for (const Result* r : {&heavier, &less, &lightest})
        fs::remove_all(r->out);
}

// A refused pressure names its limit; the limit itself runs, on both geometries.
TEST(SchemaRangesHints, PressureRefusalNamesALimitThatRuns) {
    for (const auto& [scene, sets] : std::vector<std::pair<const char*, std::vector<std::string>>>{
             {kPeriodic, {"crystallize.pressure=100"}},
             {kWalls, piston({"crystallize.pressure=1e4"})}}) {
        const Result high = run_crystallize(scene, sets, "high");
        ASSERT_EQ(high.rc, 2) << high.log;
        const double limit = number_after(high.log, "is above ");
        ASSERT_TRUE(std::isfinite(limit) && limit > 0.0) << high.log;
        std::vector<std::string> at = sets;
        at.back() = "crystallize.pressure=" + std::to_string(limit * (1.0 - 1e-5));
        const Result ok = run_crystallize(scene, at, "at_limit");
        EXPECT_EQ(ok.rc, 0) << ok.log;
        fs::remove_all(ok.out);
    }
}

// A refused six-knob offset between walls names its limit; the limit runs.
TEST(SchemaRangesHints, SixKnobOffsetRefusalNamesALimitThatRuns) {
    const Result far = run_crystallize(kWalls, {"knobs.n=6", "knobs.offset=1"}, "six_far");
    ASSERT_EQ(far.rc, 2) << far.log;
    const double limit = number_after(far.log, "must be at most ");
    ASSERT_TRUE(std::isfinite(limit) && limit > 0.5) << far.log;
    const Result ok = run_crystallize(
        kWalls, {"knobs.n=6", "knobs.offset=" + std::to_string(limit * (1.0 - 1e-5))}, "six_at");
    EXPECT_EQ(ok.rc, 0) << ok.log;
    fs::remove_all(ok.out);
}

} // namespace
