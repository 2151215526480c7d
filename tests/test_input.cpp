// Bad input: each class of hostile input is refused with one line naming the key
// and the limit, with a distinct exit status, and nothing is run or written; or it now works.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "io/checks.hpp"
#include "io/scene_description.hpp"
#include "io/scene_file.hpp"
#include "measurements/measure.hpp"
#include "measurements/measurements.hpp"
#include "measurements/sweep.hpp"
#include "parallel/parallel_jobs.hpp"
#include "parallel/progress.hpp"
#include "protocols/prepare_scene.hpp"
#include "protocols/scene.hpp"
#include "relax.hpp"

using namespace grains;
namespace fs = std::filesystem;

namespace {

// The error a device scene with these overrides gets on load (parse, lattice, time step), or "".
std::string load_error(const std::vector<std::string>& sets) {
    try {
        const Scene sc = parse_scene(builtin_device_scene(), "dev.toml", sets);
        choose_time_step(sc, build_snapshot(sc));
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

// The error check_measurement gives, or "".
std::string measurement_error(const std::vector<std::string>& sets, Measurement m) {
    try {
        check_measurement(parse_scene(builtin_device_scene(), "dev.toml", sets), m);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

struct Cli {
    int rc = -1;
    std::string out, err;
};

Cli run_cli(const std::string& args) {
    // ctest runs tests in parallel processes: each call has its own files.
    static int calls = 0;
    const fs::path dir = fs::temp_directory_path();
    const std::string tag = std::to_string(getpid()) + "_" + std::to_string(++calls);
    const std::string o = (dir / ("grains_input_" + tag + ".out")).string(),
                      e = (dir / ("grains_input_" + tag + ".err")).string();
    const int rc =
        std::system((std::string(GRAINS_BINARY) + " " + args + " >" + o + " 2>" + e).c_str());
    auto slurp = [](const std::string& p) {
        std::ifstream in(p);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    };
    Cli r{WEXITSTATUS(rc), slurp(o), slurp(e)};
    fs::remove(o);
    fs::remove(e);
    return r;
}

// A folder of this test process's own for a command that writes to out/NAME without --out
// (ctest runs tests in parallel in one working folder).
fs::path own_out(const std::string& name) {
    const fs::path d =
        fs::temp_directory_path() / ("grains_input_out_" + std::to_string(getpid()) + "_" + name);
    fs::remove_all(d);
    return d;
}

#define EXPECT_HAS(text, part) EXPECT_NE((text).find(part), std::string::npos) << (text)

std::size_t lines(const std::string& s) {
    return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

} // namespace

// Class 1: integer keys were read as long and cast to int (4294967302 ran as 6).
TEST(Input, IntegerKeysAreRangeCheckedBeforeNarrowing) {
    const struct {
        std::vector<std::string> sets;
        const char* key;
        const char* range;
    } cases[] = {
        {{"lattice.nx=4294967302"}, "lattice.nx", "[1, 100000]"},
        {{"lattice.ny=-4294967291"}, "lattice.ny", "[1, 100000]"},
        {{"dynamics.steps_per_period=4294967552"}, "dynamics.steps_per_period", "[8, 1000000]"},
        {{"masses.pattern=c", "masses.n_large=4294967297"}, "masses.n_large", "[0, 30]"},
        {{"ports.control_row=4294967298"}, "ports.control_row", "[-1, 4]"},
        {{"analysis.partial_modes=4294967297"}, "analysis.partial_modes", "[1, 100000]"},
        {{"switch.cycles=4294967297"}, "switch.cycles", "[1, 100000]"},
        {{"masses.seed=-1"}, "masses.seed", "[0, "},
    };
    for (const auto& c : cases) {
        const std::string m = load_error(c.sets);
        EXPECT_HAS(m, std::string("'") + c.key + "'");
        EXPECT_HAS(m, c.range);
    }
    const Cli r = run_cli("info --set lattice.nx=4294967302");
    EXPECT_EQ(r.rc, kExitScene);
    EXPECT_HAS(r.err, "lattice.nx");
    EXPECT_EQ(lines(r.err), 1u) << r.err;
}

// Class 4: a port column of -1 was accepted although the message said [0, 5].
TEST(Input, PortColumnMinusOneIsRefused) {
    for (const char* key : {"ports.input_column", "ports.output_column"}) {
        const std::string m = load_error({std::string(key) + "=-1"});
        EXPECT_HAS(m, key);
        EXPECT_HAS(m, "[0, 5], got -1");
    }
    EXPECT_EQ(load_error({"ports.control_column=-1"}), "") << "-1: the central column";
    EXPECT_HAS(load_error({"ports.control_column=-2"}), "[-1, 5]");
}

// Class 2: step counts overflowed to zero and ran 0 steps with exit 0.
TEST(Input, StepCountsThatDoNotFitOrAreZeroAreRefused) {
    EXPECT_HAS(measurement_error({"run.periods=1e20"}, Measurement::run), "'run.periods'");
    EXPECT_HAS(measurement_error({"run.periods=1e20"}, Measurement::run), "above the limit");
    const std::string tiny = measurement_error({"dynamics.dt=1e-300"}, Measurement::run);
    EXPECT_HAS(tiny, "dynamics.dt");
    EXPECT_HAS(tiny, "above the limit");
    EXPECT_HAS(measurement_error({"drive.enabled=false", "run.periods=0", "run.duration=1e-9"},
                                 Measurement::run),
               "zero steps");
    EXPECT_HAS(measurement_error({"run.periods=0", "run.duration=0"}, Measurement::run),
               "zero steps");
    EXPECT_HAS(measurement_error({"run.sample_every=1000000"}, Measurement::run),
               "'run.sample_every'");
    const Cli r = run_cli("run --set run.periods=1e20");
    EXPECT_EQ(r.rc, kExitScene);
    EXPECT_HAS(r.err, "run.periods");
    EXPECT_EQ(r.out.find("steps/s"), std::string::npos) << "nothing may run";
}

// Class 3: measurements that cannot be made gave NaN or inf with exit 0.
TEST(Input, ImpossibleMeasurementsAreRefusedUpFront) {
    const struct {
        std::vector<std::string> sets;
        Measurement m;
        const char* key;
    } cases[] = {
        {{"gain.periods=1e-3"}, Measurement::gain, "'gain.periods'"},
        {{"gain.periods=1e20"}, Measurement::gain, "'gain.periods'"},
        {{"gain.sample_every=100000000"}, Measurement::gain, "'gain.sample_every'"},
        {{"gain.sample_every=200"}, Measurement::gain, "Nyquist"},
        {{"drive.amplitude=0"}, Measurement::gain, "'drive.amplitude'"},
        {{"drive.enabled=false", "run.periods=0"}, Measurement::gain, "'drive.enabled'"},
        {{"switch.window_periods=5000"}, Measurement::switching, "'switch.window_periods'"},
        {{"switch.window_periods=0.1"}, Measurement::switching, "'switch.window_periods'"},
        {{"switch.hop_periods=1000"}, Measurement::switching, "'switch.hop_periods'"},
        // Below one sample (1/256 period at the default sampling) a hop was one sample, silently.
        {{"switch.hop_periods=1e-9"}, Measurement::switching, "below one sample"},
        // Far above every mode the drive is what is out of place, not the damping it names.
        {{"drive.omega=1e9"},
         Measurement::switching,
         "'drive.omega' = 1e+09 lies above every mode"},
        {{"gain.p_off=0"}, Measurement::switching, "'gain.p_off'"},
        {{"drive.amplitude=0"}, Measurement::switching, "'drive.amplitude'"},
        {{"vacf.duration=0.01"}, Measurement::vacf, "'vacf.duration'"},
        {{"vacf.k0_per_n=[]"}, Measurement::vacf, "'vacf.k0_per_n'"},
    };
    for (const auto& c : cases)
        EXPECT_HAS(measurement_error(c.sets, c.m), c.key);
    EXPECT_EQ(measurement_error({}, Measurement::gain), "") << "the device's own gain";
    EXPECT_EQ(measurement_error({}, Measurement::switching), "");
    EXPECT_EQ(measurement_error({}, Measurement::vacf), "") << "the device has k0_per_n";
    const Cli r = run_cli("gain --set drive.amplitude=0");
    EXPECT_EQ(r.rc, kExitScene);
    EXPECT_HAS(r.err, "drive.amplitude");
}

TEST(Input, APistonTooStiffForTheStepNamesThePressure) {
    // The piston rings faster with the pressure: a huge crystallize.pressure is refused before
    // anything runs, naming that key and its value beside the piston's own.
    const Cli r = run_cli(
        std::string("crystallize ") + GRAINS_SOURCE_DIR +
        "/scenes/paper/NkkvsT.toml --set crystallize.pressure=1e30 --set "
        "crystallize.initial_conditions=1 --out " +
        (fs::temp_directory_path() / ("grains_input_piston_" + std::to_string(getpid()))).string());
    EXPECT_EQ(r.rc, kExitScene);
    EXPECT_HAS(r.err, "'crystallize.pressure' = 1e+30");
    EXPECT_HAS(r.err, "or a lower crystallize.pressure");
}

// Class 3: a non-finite result is an error, never a number in summary.json.
TEST(Input, NonFiniteResultsAreErrors) {
    nlohmann::json j = {{"gain", 0.5}, {"off", {{"F1", std::nan("")}}}};
    try {
        require_finite(j, "grains gain");
        FAIL() << "NaN passed";
    } catch (const NonFiniteResult& e) {
        EXPECT_HAS(std::string(e.what()), "off.F1");
    }
    j["off"]["F1"] = 1.0;
    j["a0_break_linear"] = INFINITY; // no contact ever opens: infinity means something here
    EXPECT_NO_THROW(require_finite(j, "grains gain"));
    j["points"] = {{{"gain", INFINITY}}};
    EXPECT_THROW(require_finite(j, "grains gain"), NonFiniteResult);
}

// Class 5: info warned "the rows slid" at p = 0 after 0 FIRE steps.
TEST(Input, NoNetworkChangeWarningAtZeroPressure) {
    const Scene sc = parse_scene(builtin_device_scene(), "dev", {"pressure.target=0"});
    const PreparedScene p = prepare_scene(sc, 1);
    EXPECT_TRUE(p.network_intact);
    EXPECT_TRUE(p.warning.empty()) << p.warning;
    const Cli r = run_cli(std::string("info ") + GRAINS_SOURCE_DIR + "/scenes/paper/vCorr.toml");
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(r.err.find("slid"), std::string::npos) << r.err;
}

// Class 6: --threads 0 printed a 300-digit range, --threads 1000 reported 1000 threads.
TEST(Input, ThreadCountOutsideTheHardwareIsRefused) {
    for (const char* t : {"0", "1000", "-3"}) {
        const Cli r = run_cli(std::string("info --threads ") + t);
        EXPECT_EQ(r.rc, kExitUsage) << t;
        EXPECT_HAS(r.err, "--threads must lie in [1, ");
        EXPECT_EQ(r.err.find("1.79"), std::string::npos) << r.err;
        EXPECT_EQ(lines(r.err), 1u) << r.err;
    }
}

// An option's value of the wrong type names what the option takes and echoes the value, not
// CLI11's "Could not convert".
TEST(Input, AnOptionOfTheWrongTypeNamesWhatItTakes) {
    struct Case {
        std::string args, says;
    };
    for (const Case& c : std::vector<Case>{
             {"info --threads abc", "--threads takes a whole number of worker threads in [1, "},
             {"info --threads 2.5", "got '2.5'"},
             {"info --threads ''", "--threads takes a whole number"},
             {"info --threads 99999999999999999999", "got '99999999999999999999'"},
             {"sweep --over drive.omega --values 1,2 --refine ratio --refine-max many",
              "--refine-max takes a whole number of extra points in [1, 1000], got 'many'"},
             {"sweep --over drive.omega --values 1,2 --refine ratio --refine-tol tiny",
              "--refine-tol takes a number >= 0"}}) {
        const Cli r = run_cli(c.args);
        EXPECT_EQ(r.rc, kExitUsage) << c.args << ": " << r.err;
        EXPECT_HAS(r.err, c.says);
        EXPECT_EQ(r.err.find("Could not convert"), std::string::npos) << r.err;
        EXPECT_EQ(lines(r.err), 1u) << r.err;
    }
    EXPECT_HAS(run_cli("info --threads abc").err, "got 'abc' (grains help info lists its options)");
}

// Every type error of the scene reader echoes the value it read, whatever the key's type.
TEST(Input, SchemaTypeErrorsEchoTheValue) {
    struct Case {
        std::string set, says;
    };
    for (const Case& c : std::vector<Case>{
             {"dynamics.damping=1e-3x", "must be a number, got string '1e-3x'"},
             {"dynamics.damping=", "must be a number, got string ''"},
             {"dynamics.damping=true", "must be a number, got boolean true"},
             {"dynamics.damping=[1, 2]", "got array [ 1, 2 ]"},
             {"lattice.nx=six", "must be an integer, got string 'six'"},
             {"lattice.nx=6.5", "must be an integer, got floating-point 6.5"},
             {"gain.record=3", "must be true or false, got integer 3"},
             {"gain.method=3", "must be a string, got integer 3"},
             {"masses.list=heavy", "must be an array of numbers, got string 'heavy'"},
             {"masses.list=[1, \"x\"]", "got an element of type string 'x'"},
             {"figure.labels=x", "must be an array of strings, got string 'x'"},
             {"figure.labels=[1]", "got an element of type integer 1"},
             {"figure.variants=x", "must be an array of arrays of strings, got string 'x'"},
             {"figure.variants=[1]", "got an element of type integer 1"},
             {"figure.variants=[[1]]", "got an element of type integer 1"},
             {"drive=3", "lies under 'drive', which must be a table, got integer 3"}}) {
        const std::string e = load_error({c.set});
        EXPECT_HAS(e, c.says);
    }
    // A long value is cut, a control byte is not printed raw.
    const std::string e = load_error({"dynamics.damping=" + std::string(500, 'x')});
    EXPECT_HAS(e, "...");
    EXPECT_LT(e.size(), 200u) << e;
    EXPECT_EQ(load_error({"dynamics.damping=\"a\\u001bb\""}).find('\x1b'), std::string::npos);
}

// A string row's choices map to the enum's values in order, and anything else is refused.
TEST(Input, ChoiceRowsGiveTheEnumValueTheyName) {
    using C = Scene::Crystallize;
    const auto parsed = [](const std::string& set) {
        return parse_scene(builtin_device_scene(), "dev.toml", {set}).crystallize;
    };
    EXPECT_EQ(parsed("crystallize.selection=instantaneous").selection, C::Selection::instantaneous);
    EXPECT_EQ(parsed("crystallize.selection=persistent").selection, C::Selection::persistent);
    EXPECT_EQ(parsed("crystallize.selection=inherent").selection, C::Selection::inherent);
    EXPECT_EQ(parsed("crystallize.thermostat=bussi").thermostat, C::Thermostat::bussi);
    EXPECT_EQ(parsed("crystallize.thermostat=langevin").thermostat, C::Thermostat::langevin);
    EXPECT_HAS(load_error({"crystallize.thermostat=nose_hoover"}), "nose_hoover");
}

// Class 7: grains run broke contacts and said nothing.
TEST(Input, RunReportsAChangedContactNetwork) {
    const fs::path out =
        fs::temp_directory_path() / ("grains_input_run_cb_" + std::to_string(getpid()));
    fs::remove_all(out);
    const Cli r =
        run_cli("run --set drive.amplitude=0.1 --set run.periods=50 --out " + out.string());
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_HAS(r.err, "the contact network changed during the run");
    std::ifstream in(out / "summary.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_TRUE(j["run"]["contacts_changed"].get<bool>());
    EXPECT_LT(j["run"]["contacts_min"].get<int>(), 90);
    const Cli quiet = run_cli("run --set run.periods=50");
    EXPECT_EQ(quiet.err.find("contact network changed"), std::string::npos) << quiet.err;
    fs::remove_all(out);
}

// Class 8: impossible geometries died in the cell grid naming no key.
TEST(Input, ImpossibleGeometriesNameTheKeyAndTheLimit) {
    const struct {
        std::vector<std::string> sets;
        const char* key;
    } cases[] = {
        {{"masses.pattern=uniform", "lattice.nx=1", "lattice.ny=1"}, "'lattice.nx'"},
        {{"masses.pattern=uniform", "lattice.nx=2", "lattice.ny=2"}, "'lattice.nx'"},
        {{"masses.pattern=uniform", "lattice.nx=2", "lattice.ny=1"}, "'lattice.nx'"},
        {{"lattice.boundary=periodic", "lattice.ny=2"}, "'lattice.ny'"},
        {{"pressure.target=1e3"}, "'pressure.target'"},
        {{"model.eps=1e-6"}, "'pressure.target'"},
        {{"lattice.sigma=10"}, "'pressure.target'"},
        {{"model.eps=1e300"}, "'model.eps'"},
        {{"pressure.target=1e-20"}, "'pressure.target'"},
    };
    for (const auto& c : cases) {
        const std::string m = load_error(c.sets);
        EXPECT_HAS(m, c.key);
        EXPECT_EQ(m.find("box Lx"), std::string::npos) << "internal message: " << m;
    }
    // The skin scales with sigma: these relax and report the scaled pressure.
    for (const std::vector<std::string>& sets :
         {std::vector<std::string>{"lattice.sigma=0.1"},
          std::vector<std::string>{"lattice.sigma=10", "pressure.target=1e-3"},
          std::vector<std::string>{"model.eps=1e-3", "pressure.target=1e-4"},
          std::vector<std::string>{"model.eps=1e100", "pressure.target=1e99"},
          std::vector<std::string>{"model.eps=1e-100", "pressure.target=1e-101"}}) {
        const Scene sc = parse_scene(builtin_device_scene(), "dev", sets);
        const PreparedScene p = prepare_scene(sc, 1);
        EXPECT_NEAR(p.contacts.pressure / sc.pressure.target, 1.0, 1e-5) << sets[0];
        EXPECT_TRUE(p.network_intact) << sets[0];
    }
}

// Class 9: a directory ran the device with exit 0, "" used the device, /dev/zero grew memory.
TEST(Input, SceneFilesThatAreNotFilesAreRefused) {
    const fs::path big =
        fs::temp_directory_path() / ("grains_input_big_" + std::to_string(getpid()) + ".toml");
    {
        std::ofstream o(big);
        o << "# " << std::string(2 << 20, 'x') << "\n";
    }
    const struct {
        std::string arg;
        const char* says;
    } cases[] = {{fs::temp_directory_path().string(), "is a directory"},
                 {"''", "the scene path is empty"},
                 {"/dev/zero", "not a regular file"},
                 {big.string(), "limited to"}};
    for (const auto& c : cases) {
        const Cli r = run_cli("info " + c.arg);
        EXPECT_EQ(r.rc, kExitScene) << c.arg;
        EXPECT_HAS(r.err, c.says);
        EXPECT_EQ(r.out.find("N   "), std::string::npos) << "nothing may run";
    }
    fs::remove(big);
}

// Class 10: one line each for unknown commands, bad vacf keys, a vacf without a scene.
TEST(Input, UsageAndVacfErrorsAreOneClearLine) {
    Cli r = run_cli("frobnicate");
    EXPECT_EQ(r.rc, kExitUsage);
    EXPECT_HAS(r.err, "unknown command 'frobnicate'");
    EXPECT_HAS(r.err, "info, run");
    EXPECT_EQ(lines(r.err), 1u);
    r = run_cli("help");
    EXPECT_EQ(r.rc, 0);
    EXPECT_HAS(r.out, "info");
    r = run_cli("info --no-such-flag");
    EXPECT_EQ(r.rc, kExitUsage);
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_HAS(load_error({"vacf.k0_per_n=[inf]"}), "'vacf.k0_per_n'");
    EXPECT_HAS(load_error({"vacf.k0_per_n=[nan]"}), "'vacf.k0_per_n'");
    r = run_cli("vacf --set vacf.duration=0.01 --out " + own_out("vacf_short").string());
    EXPECT_EQ(r.rc, kExitScene);
    EXPECT_HAS(r.err, "vacf.duration");
    EXPECT_FALSE(parse_scene(builtin_device_scene(), "dev").vacf.k0_per_n.empty());
}

// Class 11: info printed the limit after relaxing, run refused with the one before.
TEST(Input, OneStabilityLimitEverywhere) {
    const Scene sc = parse_scene(builtin_device_scene(), "dev", {"dynamics.damping=0"});
    const PreparedScene p = prepare_scene(sc, 1);
    const double limit = p.time_step.dt_limit;
    const TimeStepChoice before = choose_time_step(sc, p.lattice);
    EXPECT_LE(limit, before.dt_limit);
    std::ostringstream lim;
    lim.precision(12);
    lim << limit;
    for (double f : {1.0001, 1.5}) {
        std::ostringstream dt;
        dt.precision(17);
        dt << "dynamics.dt=" << f * limit;
        try {
            const Scene s2 =
                parse_scene(builtin_device_scene(), "dev", {"dynamics.damping=0", dt.str()});
            prepare_scene(s2, 1);
            FAIL() << dt.str() << " was accepted above the stated limit " << limit;
        } catch (const SceneError& e) {
            EXPECT_HAS(std::string(e.what()), "stability limit 2/omega_max = " + lim.str());
        }
    }
    std::ostringstream ok;
    ok.precision(17);
    ok << "dynamics.dt=" << 0.999 * limit;
    const Scene s3 = parse_scene(builtin_device_scene(), "dev", {"dynamics.damping=0", ok.str()});
    EXPECT_NO_THROW(prepare_scene(s3, 1));
}

// Class 12: legal pressures 1e-12 .. 1e-10 were refused as "not reached".
TEST(Input, VerySmallPressuresAreReachedToTheStatedTolerance) {
    for (double p : {1e-12, 1e-11, 1e-10}) {
        std::ostringstream kv;
        kv << "pressure.target=" << p;
        const Scene sc = parse_scene(builtin_device_scene(), "dev", {kv.str()});
        const PreparedScene ps = prepare_scene(sc, 1);
        EXPECT_GE(ps.relax.rel_tol, 1e-6);
        EXPECT_LE(ps.relax.rel_tol, 1e-3 * (1 + 1e-12)) << p;
        EXPECT_LE(std::abs(ps.contacts.pressure / p - 1.0), ps.relax.rel_tol) << p;
        EXPECT_TRUE(describe(sc, ps).contains("pressure_rel_tolerance"));
    }
}

// Class 13: relaxation ran 60 x 2e6 FIRE steps with no output; it has a budget now.
TEST(Input, RelaxationStopsAtItsBudgetWithAClearError) {
    const Scene sc = parse_scene(builtin_device_scene(), "dev");
    Snapshot s = build_snapshot(sc);
    Simulation sim(State::from_snapshot(s), sc.law, 1e-3);
    PressureTarget t;
    t.pressure = 0.1;
    t.max_fire_steps = 50;
    int calls = 0;
    t.on_iteration = [&](int, double, double, long) { ++calls; };
    try {
        relax_to_pressure(sim, t);
        FAIL() << "50 FIRE steps cannot relax the device";
    } catch (const std::runtime_error& e) {
        EXPECT_HAS(std::string(e.what()), "budget of 50 FIRE steps");
    }
    EXPECT_GE(calls, 1) << "progress is reported per trial size";
}

// Class 13: FIRE stalled at the rounding floor of the forces on tall lattices (80 x 80,
// 30 x 100, 10 x 120 hung for minutes: the largest force never dropped below 1e-14 at
// coordinates ~ 100); it stops at the floor now, after a bounded number of steps.
// GRAINS_OLD_FIRE=1 turns the rule off: the budget of 1e6 steps is then spent.
TEST(Input, FireStopsAtTheRoundingFloor) {
    const Scene sc = parse_scene(builtin_device_scene(), "dev",
                                 {"lattice.nx=10", "lattice.ny=120", "masses.pattern=uniform"});
    Snapshot s = build_snapshot(sc);
    Simulation sim(State::from_snapshot(s), sc.law, 1e-3);
    FireParams fp;
    if (std::getenv("GRAINS_OLD_FIRE")) // the rule off: shows the stall this test guards
        fp.stall_steps = 1L << 60;
    PressureTarget t;
    t.pressure = 0.1;
    t.max_fire_steps = 1000000;
    const RelaxResult r = relax_to_pressure(sim, t, fp);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(r.fire_steps, 400000);
    EXPECT_NEAR(r.pressure / 0.1, 1.0, 1e-6);
}

// A grid gives its ends as typed and a log grid of whole decades gives the decades, to the
// last bit (against the literals, which the compiler rounds correctly): a last digit can
// decide a point's result.
TEST(Input, SweepGridsGiveTheirEndsAndDecadesExactly) {
    EXPECT_EQ(parse_values("1e-3:1e3:7:log"),
              (std::vector<double>{1e-3, 1e-2, 1e-1, 1.0, 1e1, 1e2, 1e3}));
    EXPECT_EQ(parse_values("1e-10:1e-5:11:log").back(), 1e-5);
    EXPECT_EQ(parse_values("1e-9:1e-3:7:log")[1], 1e-8);
    const std::vector<double> lin = parse_values("0.005:0.29:115");
    EXPECT_EQ(lin.front(), 0.005);
    EXPECT_EQ(lin.back(), 0.29);
    // One point is both ends only where they agree: 2:3:1 would drop the 3 without a word.
    EXPECT_EQ(parse_values("2:2:1"), std::vector<double>{2.0});
    try {
        (void)parse_values("14:15:1");
        ADD_FAILURE() << "14:15:1 accepted";
    } catch (const UsageError& e) {
        EXPECT_HAS(std::string(e.what()), "n = 1 gives one point, which cannot be both 14 and 15");
    }
    // Interior points are their 15-digit decimals, so a point typed back as --set KEY=VALUE
    // runs the same: a + f (b - a) is 0.37500000000000006 in binary, the grid gives 0.375.
    ASSERT_NE(0.05 + (13.0 / 14.0) * (0.4 - 0.05), 0.375);
    EXPECT_EQ(parse_values("0.05:0.4:15")[13], 0.375);
    EXPECT_EQ(parse_values("0.05:0.4:8")[5], 0.3);
    EXPECT_EQ(parse_values("0:1:4")[1], 0.333333333333333); // not a short decimal: 15 digits
}

// Class 14: nx = 1e9 died with bad_alloc; --values 1:3:2.7 was truncated; 1:2:1e9 ate memory.
TEST(Input, MemoryAndSweepSizesAreBoundedUpFront) {
    EXPECT_HAS(load_error({"lattice.nx=1000000000"}), "[1, 100000]");
    const std::string m = load_error({"lattice.nx=100000", "lattice.ny=100000"});
    EXPECT_HAS(m, "above the limit");
    const std::string mem = load_error({"lattice.nx=100000", "lattice.ny=900"});
    EXPECT_HAS(mem, "GiB");
    EXPECT_HAS(mem, "this machine's memory");
    EXPECT_THROW(parse_values("1:3:2.7"), UsageError);
    EXPECT_THROW(parse_values("1:2:1e9"), UsageError);
    EXPECT_THROW(parse_values("1,inf"), UsageError);
    EXPECT_THROW(parse_values("1:nan:3"), UsageError);
    EXPECT_EQ(parse_values("1:3:3").size(), 3u);
    const fs::path out = own_out("sweep_failed");
    const Cli r = run_cli("sweep --over pressure.target --values 0.7,0.8 --out " + out.string());
    EXPECT_EQ(r.rc, kExitRuntime);
    EXPECT_HAS(r.err, "2 of 2 sweep points failed");
    fs::remove_all(out);
}

// sweep --measure takes the registry's names (vacf included) and refuses any other, naming them.
TEST(Input, SweepMeasuresAreTheRegistrysNames) {
    const Cli bad = run_cli("sweep --over masses.ratio --values 5 --measure bogus");
    EXPECT_EQ(bad.rc, kExitUsage);
    for (const std::string& n : measurement_names())
        EXPECT_HAS(bad.err, n);
    const fs::path out = own_out("sweep_vacf");
    const Cli vacf = run_cli("sweep --over masses.ratio --values 5,10 --measure vacf --set "
                             "'vacf.k0_per_n=[1e-12]' --set vacf.duration=20 --out " +
                             out.string());
    EXPECT_EQ(vacf.rc, 0) << vacf.err;
    EXPECT_HAS(vacf.out, "onset K0/N");
    fs::remove_all(out);
    EXPECT_THROW(find_measurement("bogus"), std::invalid_argument);
}

// Results come back in index order whatever order the jobs finish in, each error with its job.
TEST(ParallelJobs, IndexOrderAndOneErrorPerJob) {
    const std::vector<JobResult> r = run_parallel_jobs(
        8, 2, "test",
        [](std::size_t i) -> nlohmann::json {
            std::this_thread::sleep_for(std::chrono::milliseconds(2 * (8 - i))); // last first
            if (i == 3 || i == 5)
                throw SceneError("job " + std::to_string(i));
            return i;
        },
        false);
    ASSERT_EQ(r.size(), 8u);
    for (std::size_t i = 0; i < r.size(); ++i) {
        EXPECT_EQ(r[i].ok(), i != 3 && i != 5) << i;
        if (r[i].ok()) {
            EXPECT_EQ(r[i].value.get<std::size_t>(), i);
        } else {
            EXPECT_EQ(r[i].message, "job " + std::to_string(i));
        }
    }
    try {
        rethrow_first_error(r);
        ADD_FAILURE() << "no error rethrown";
    } catch (const SceneError& e) {
        EXPECT_STREQ(e.what(), "job 3") << "the lowest index, with its type";
    }
}

// With costs the bar counts work: after a job of cost 1 of 1 + 3 it stands at 25% (or 75%,
// had the other finished first), not at the half a count of jobs gives; a restored job (cost 0)
// adds nothing. Stderr is not a terminal here, so the bar prints a line per decile.
TEST(ParallelJobs, TheProgressBarWeighsJobsByTheirCosts) {
    const auto job = [](std::size_t i) -> nlohmann::json { return i; };
    testing::internal::CaptureStderr();
    run_parallel_jobs(2, 1, "weighed", job, true, 0, {1.0, 3.0});
    const std::string bar = testing::internal::GetCapturedStderr();
    EXPECT_TRUE(bar.find(" 25.0%") != std::string::npos || bar.find(" 75.0%") != std::string::npos)
        << bar;
    EXPECT_EQ(bar.find(" 50.0%"), std::string::npos) << bar;
    testing::internal::CaptureStderr();
    run_parallel_jobs(3, 1, "restored", job, true, 1, {0.0, 1.0, 1.0});
    const std::string restored = testing::internal::GetCapturedStderr();
    EXPECT_EQ(restored.find(" 33.3%"), std::string::npos) << restored;
    EXPECT_THROW(run_parallel_jobs(2, 1, "bad", job, false, 0, {1.0}), std::logic_error);
}

// Class 15: exit codes are distinct and documented.
TEST(Input, ExitCodesAreDistinctAndDocumented) {
    const std::set<int> codes = {kExitOk,        kExitRuntime, kExitScene,
                                 kExitNonFinite, kExitOutput,  kExitUsage};
    EXPECT_EQ(codes.size(), 6u);
    std::ifstream in(std::string(GRAINS_SOURCE_DIR) + "/README.md");
    std::stringstream ss;
    ss << in.rdbuf();
    for (int c : codes)
        EXPECT_HAS(ss.str(), "| " + std::to_string(c) + " |");
}

// A figure name that misses names the one meant; a path points to --scene (and to the paper's
// figure of that name); a --set with no key is the command line's error, as one with no value.
TEST(Input, FigureNamesThatMissAndKeylessSetsAreNamed) {
    Cli r = run_cli("figure AllPart_W");
    EXPECT_EQ(r.rc, kExitUsage); // the command line names what does not exist, as an option
    EXPECT_HAS(r.err, "did you mean 'AllPart_w'?");
    r = run_cli("figure BandGp");
    EXPECT_HAS(r.err, "did you mean 'BandGap'?");
    r = run_cli("figure scenes/paper/BandGap.toml");
    EXPECT_HAS(r.err, "the paper's figure is grains figure BandGap");
    EXPECT_HAS(r.err, "grains figure --scene scenes/paper/BandGap.toml");
    r = run_cli("figure Zzzzzzzzzzzz");
    EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << r.err;
    r = run_cli("gain --set =3");
    EXPECT_EQ(r.rc, kExitUsage);
    EXPECT_HAS(r.err, "--set '=3' has no key");
    r = run_cli("figur");
    EXPECT_EQ(r.rc, kExitUsage);
    EXPECT_HAS(r.err, "did you mean 'figure'?");
    // A choice of CLI11's and the sweep's own options: the same exit and the same hint.
    r = run_cli("sweep --measure gian --over drive.omega --values 1,2");
    EXPECT_EQ(r.rc, kExitUsage);
    EXPECT_HAS(r.err, "did you mean 'gain'?");
    // A choice the value begins, where it begins only one ("lin": three edits from "linear").
    r = run_cli("gain --method lin");
    EXPECT_EQ(r.rc, kExitUsage);
    EXPECT_HAS(r.err, "did you mean 'linear'?");
    r = run_cli("sweep --measure gain --over drive.omega --values 1,2,3 --refine ratoi");
    EXPECT_EQ(r.rc, kExitUsage);
    EXPECT_HAS(r.err, "did you mean 'ratio'?");
    r = run_cli("sweep --over drive.omega --values 1,x");
    EXPECT_EQ(r.rc, kExitUsage);
    EXPECT_HAS(r.err, "'x' is not a number");
    // The same values in a figure scene are the scene's: exit 2, naming the key.
    r = run_cli("figure BandGap --set figure.values=1,x --out " + own_out("bad_values").string());
    EXPECT_EQ(r.rc, kExitScene);
    EXPECT_HAS(r.err, "key 'figure.values' '1,x': 'x' is not a number");
}

// A damping that overdamps every grain at omega0 gives a tiny G by the physics: the output says
// so (and summary.json holds b / (2 m omega0) of the heaviest grain); the device's b does not.
TEST(Input, AnOverdampedDriveSaysWhyItsGainIsTiny) {
    const fs::path out = own_out("overdamped");
    Cli r = run_cli("gain --method linear --set dynamics.damping=1e6 --out " + out.string());
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_HAS(r.err, "overdamps every grain at omega0");
    const nlohmann::json s = nlohmann::json::parse(std::ifstream(out / "summary.json"));
    // The device's heaviest grain: m_L = 0.1 (docs/model.md).
    EXPECT_NEAR(s["on"]["damping_ratio_at_omega0"].get<double>(), 1e6 / (2.0 * 0.1 * 14.9),
                1e-6 * 1e6 / (2.0 * 0.1 * 14.9));
    r = run_cli("gain --method linear --out " + out.string());
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(r.err.find("overdamps"), std::string::npos) << r.err;
    fs::remove_all(out);
}

// A sweep whose key changes nothing the measurement reports (the spectrum's damping; gain.periods
// under linear response) passes the key check but says so when every point comes out the same;
// a sweep whose rows differ says nothing.
TEST(Input, ASweepWhosePointsAllAgreeSaysTheKeyChangedNothing) {
    const fs::path out = own_out("same_rows");
    for (const std::string& args :
         {std::string("sweep --over dynamics.damping --values 1,2"),
          std::string("sweep --measure gain --over gain.periods --values 100,1000 --set "
                      "gain.method=linear")}) {
        const Cli r = run_cli(args + " --no-plot --out " + out.string());
        EXPECT_EQ(r.rc, 0) << args << ": " << r.err;
        EXPECT_HAS(r.err, "every point gave the same result");
        const nlohmann::json s = nlohmann::json::parse(std::ifstream(out / "summary.json"));
        EXPECT_TRUE(s.value("every_point_the_same", false)) << args;
        fs::remove_all(out);
    }
    const Cli r =
        run_cli("sweep --over pressure.target --values 0.05,0.1 --no-plot --out " + out.string());
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(r.err.find("every point gave the same"), std::string::npos) << r.err;
    EXPECT_FALSE(nlohmann::json::parse(std::ifstream(out / "summary.json"))
                     .contains("every_point_the_same"));
    EXPECT_EQ(r.err.find("repeats"), std::string::npos) << r.err;
    fs::remove_all(out);
    // A value given twice is run twice and said (it was silent); a read-back point's time is not
    // the sweep's.
    const Cli twice = run_cli(
        "sweep --over pressure.target --values 0.1,0.05,0.1 --no-plot --out " + out.string());
    EXPECT_EQ(twice.rc, 0) << twice.err;
    EXPECT_HAS(twice.err, "sweep --values repeats 0.1 (2 times)");
    const Cli again = run_cli(
        "sweep --over pressure.target --values 0.1,0.05,0.1 --no-plot --resume " + out.string());
    EXPECT_EQ(again.rc, 0) << again.err;
    EXPECT_HAS(again.out, "3 points, all read back from the checkpoint");
    fs::remove_all(out);
}

// A key set twice on the command line runs with the last value, and says so (it was silent);
// a command's own missing argument points at that command's help.
TEST(Input, AKeySetTwiceIsSaidAndACommandsErrorNamesItsHelp) {
    Cli r = run_cli("spectrum --set drive.omega=14 --set drive.omega=15");
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_HAS(r.err, "--set sets drive.omega more than once: the last, --set drive.omega=15, "
                      "is used");
    EXPECT_HAS(r.out, "15");
    r = run_cli("spectrum --set 'drive={omega=14}' --set drive.omega=15");
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_HAS(r.err, "--set sets drive.omega more than once");
    r = run_cli("spectrum --set drive.omega=14 --set pressure.target=0.05");
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(r.err.find("more than once"), std::string::npos) << r.err;
    r = run_cli("nkk");
    EXPECT_EQ(r.rc, kExitUsage) << r.err;
    EXPECT_HAS(r.err, "(grains help nkk lists its options)");
    // The closing "results in DIR" is quoted as the resume line is: pasted into a shell, it is
    // the folder.
    const fs::path out = own_out("it's a dir");
    r = run_cli("spectrum --out \"" + out.string() + "\"");
    EXPECT_EQ(r.rc, 0) << r.err;
    std::string quoted = out.string();
    quoted.replace(quoted.find('\''), 1, "'\\''");
    EXPECT_HAS(r.err, "results in '" + quoted + "'");
    fs::remove_all(out);
}

// In a spectrum sweep's row, a target above every mode says so: w0_in_gap 0 alone would read as
// "in a band".
TEST(Input, ASweepRowAboveTheSpectrumSaysSo) {
    const fs::path out = own_out("above_spectrum");
    const Cli r =
        run_cli("sweep --over pressure.target --values 0.1,0.25 --no-plot --out " + out.string());
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_HAS(r.out, "omega0 14.9 lies above the spectrum (omega_max 13.67");
    EXPECT_EQ(r.out.find("lies above the spectrum"), r.out.rfind("lies above the spectrum"))
        << "only the p = 0.25 row: " << r.out;
    fs::remove_all(out);
}

// A target below the device's lowest nonzero mode lies in the gap above its zero mode, whose
// edge is 0, not the zero mode's rounding (a negative frequency).
TEST(Input, ATargetBelowTheLowestModeLiesInTheGapAboveTheZeroMode) {
    const Cli r = run_cli("spectrum --set drive.omega=1");
    EXPECT_EQ(r.rc, 0) << r.err;
    EXPECT_HAS(r.out, "omega = 1 lies in the gap [0, 1.36478]");
}

// The new refusals must not refuse what the shipped figures measure (every curve and point).
TEST(Input, ShippedFigureScenesPassTheMeasurementChecks) {
    for (const auto& e : fs::directory_iterator(fs::path(GRAINS_SOURCE_DIR) / "scenes" / "paper")) {
        const std::string path = e.path().string();
        const Scene base = load_scene(path);
        const std::string& kind = base.figure.kind;
        Measurement m = Measurement::run;
        if (kind == "gain" || kind == "gain_sweep")
            m = Measurement::gain;
        else if (kind == "switch" || kind == "switch_sweep")
            m = Measurement::switching;
        else if (kind == "vacf")
            m = Measurement::vacf;
        else
            continue;
        auto variants = base.figure.variants;
        if (variants.empty())
            variants.push_back({});
        std::vector<double> values = {0.0};
        if (!base.figure.values.empty())
            values = parse_values(base.figure.values);
        for (const auto& v : variants)
            for (double x : values) {
                std::vector<std::string> sets = v;
                if (!base.figure.over.empty()) {
                    std::ostringstream kv;
                    kv.precision(17);
                    kv << base.figure.over << "=" << x;
                    sets.push_back(kv.str());
                }
                EXPECT_NO_THROW(check_measurement(load_scene(path, sets), m)) << path;
            }
    }
}

TEST(Input, LongDenseSpectrumIsAnnounced) {
    testing::internal::CaptureStderr();
    grains::announce_dense_spectrum(3000, true);
    const std::string big = testing::internal::GetCapturedStderr();
    const long seconds = std::lround(grains::dense_spectrum_seconds(3000, true));
    EXPECT_GT(seconds, 5);
    EXPECT_NE(big.find("6000 modes: about " + std::to_string(seconds) + " s"), std::string::npos)
        << big;
    EXPECT_NE(big.find("partial"), std::string::npos) << big;
    testing::internal::CaptureStderr();
    grains::announce_dense_spectrum(300);
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "") << "short solves stay quiet";
}

TEST(Input, PlainDiskCommandsRefuseASceneThatAsksForKnobbedGrains) {
    // run, gain, switch and vacf build the plain-disk lattice: a scene that names knobs.n or
    // knobs.count (knobbed grains wanted) is refused naming knobs.n, not run without its knobs;
    // the defaults alone, or knobs.n = 0, run.
    const std::string text = grains::read_scene_file(GRAINS_SOURCE_DIR "/scenes/device.toml");
    for (const auto m : {grains::Measurement::run, grains::Measurement::gain,
                         grains::Measurement::switching, grains::Measurement::vacf}) {
        for (const char* set : {"knobs.n=6", "knobs.count=4"}) {
            const grains::Scene sc = grains::parse_scene(text, "device.toml", {set});
            try {
                grains::check_measurement(sc, m);
                ADD_FAILURE() << set << " was accepted";
            } catch (const grains::SceneError& e) {
                EXPECT_NE(std::string(e.what()).find("key 'knobs.n'"), std::string::npos)
                    << e.what();
                EXPECT_NE(std::string(e.what()).find("plain disks only"), std::string::npos);
            }
        }
        for (const std::vector<std::string>& sets :
             {std::vector<std::string>{}, {"knobs.n=0"}, {"knobs.count=0"}, {"knobs.offset=0.6"}})
            EXPECT_NO_THROW(
                grains::check_measurement(grains::parse_scene(text, "device.toml", sets), m))
                << (sets.empty() ? "defaults" : sets[0]);
    }
    // The shipped knobbed scene, as a user would try it.
    const Cli r = run_cli(std::string("run ") + GRAINS_SOURCE_DIR + "/scenes/crystallize.toml");
    EXPECT_EQ(r.rc, 2) << r.err;
    EXPECT_NE(r.err.find("plain disks only"), std::string::npos) << r.err;
}

// A resume's ETA: 8 of 10 restored at once, then one more in 5 s: one left, 5 s, not the
// 0.6 s that 9 done in 5 s would say; unknown until this run finished one.
TEST(Progress, AResumesEtaLeavesTheRestoredUnitsOutOfTheRate) {
    EXPECT_DOUBLE_EQ(eta_seconds(5.0, 9.0, 10.0, 8.0), 5.0);
    EXPECT_LT(eta_seconds(0.1, 8.0, 10.0, 8.0), 0.0);
    EXPECT_DOUBLE_EQ(eta_seconds(5.0, 9.0, 10.0, 0.0), 5.0 / 9.0);
    EXPECT_DOUBLE_EQ(eta_seconds(5.0, 10.0, 10.0, 8.0), 0.0);
}

// A bar made at the work's first report (a run that learns its step count as it starts) takes
// the time the work began: its first line has that elapsed time and a rate from it, not ETA 0.
TEST(Progress, ABarMadeAtTheFirstReportCountsFromWhenTheWorkBegan) {
    const auto began = std::chrono::steady_clock::now() - std::chrono::seconds(2);
    testing::internal::CaptureStderr();
    {
        Progress bar("run", 100.0, true, 0.0, began);
        bar.update(1.0);
    }
    const std::string line = testing::internal::GetCapturedStderr();
    double elapsed = 0.0, eta = 0.0;
    const std::size_t at = line.find("%  ");
    ASSERT_NE(at, std::string::npos) << line;
    ASSERT_EQ(std::sscanf(line.c_str() + at, "%%  %lfs elapsed, ETA %lfs", &elapsed, &eta), 2)
        << line;
    EXPECT_GE(elapsed, 2.0) << line;
    EXPECT_NEAR(eta, 99.0 * elapsed, 0.1 * 99.0 * elapsed) << line; // 99 of 100 left
}

// Off a terminal (a log file) the bar writes a line per tenth, and 100% once: finish() after the
// last update does not repeat it; a bar finished short of its total still ends at 100%.
TEST(Progress, OffATerminalTheFullBarIsWrittenOnce) {
    if (isatty(2))
        GTEST_SKIP() << "stderr is a terminal: the bar redraws one line there";
    auto full_lines = [](double last) {
        testing::internal::CaptureStderr();
        {
            Progress bar("run", 10.0);
            for (double d = 1.0; d <= last; d += 1.0)
                bar.update(d);
            bar.finish();
        }
        const std::string out = testing::internal::GetCapturedStderr();
        std::size_t n = 0;
        for (std::size_t at = out.find("100.0%"); at != std::string::npos;
             at = out.find("100.0%", at + 1))
            ++n;
        return n;
    };
    EXPECT_EQ(full_lines(10.0), 1u);
    EXPECT_EQ(full_lines(7.0), 1u);
}

// A shipped scene named from a folder that has no scenes/ of its own: the message names the
// installed copy (GRAINS_DATA_DIR here: the source tree's), and a name that is not shipped gets
// the plain message.
TEST(Input, AMissingShippedSceneNamesTheInstalledCopy) {
    const char* before = std::getenv("GRAINS_DATA_DIR");
    const std::string kept = before ? before : "";
    ::setenv("GRAINS_DATA_DIR", GRAINS_SOURCE_DIR, 1);
    const std::filesystem::path cwd = std::filesystem::current_path();
    const std::filesystem::path away =
        std::filesystem::temp_directory_path() / ("grains_away_" + std::to_string(::getpid()));
    std::filesystem::create_directories(away);
    std::filesystem::current_path(away);
    std::string said, plain;
    try {
        (void)read_scene_file("scenes/crystallize.toml");
    } catch (const SceneError& e) {
        said = e.what();
    }
    try {
        (void)read_scene_file("scenes/no_such_scene.toml");
    } catch (const SceneError& e) {
        plain = e.what();
    }
    std::filesystem::current_path(cwd);
    std::filesystem::remove_all(away);
    if (before)
        ::setenv("GRAINS_DATA_DIR", kept.c_str(), 1);
    else
        ::unsetenv("GRAINS_DATA_DIR");
    EXPECT_HAS(said,
               "scenes/crystallize.toml: cannot open the scene file (no such file); the "
               "shipped scene of that name is " +
                   (std::filesystem::path(GRAINS_SOURCE_DIR) / "scenes/crystallize.toml").string());
    EXPECT_EQ(plain, "scenes/no_such_scene.toml: cannot open the scene file (no such file)");
}
