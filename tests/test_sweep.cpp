// Sweeps in process: the keys each measurement declares it reads (a key it does not read must
// not change its point, so refusing a sweep over it loses nothing), the golden-section refinement
// against a closed form, the contact network and the docs of every column.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/scene_file.hpp"
#include "io/scene_schema.hpp"
#include "measurements/measurements.hpp"
#include "measurements/sweep.hpp"
#include "run_binary.hpp"

namespace grains {
namespace {

// A point's JSON without what differs between two runs of one scene: wall times.
nlohmann::json without_timing(const nlohmann::json& j) {
    if (j.is_object()) {
        nlohmann::json o = nlohmann::json::object();
        for (const auto& [k, v] : j.items())
            if (k.find("seconds") == std::string::npos && k.find("ns_per") == std::string::npos)
                o[k] = without_timing(v);
        return o;
    }
    if (j.is_array()) {
        nlohmann::json a = nlohmann::json::array();
        for (const auto& v : j)
            a.push_back(without_timing(v));
        return a;
    }
    return j;
}

// A scene's text: a file of the source tree, or the built-in device ("").
SceneText scene_text(const std::string& file) {
    if (file.empty())
        return {builtin_device_scene(), "<built-in device>"};
    const std::string path = std::string(GRAINS_SOURCE_DIR) + "/" + file;
    return {read_scene_file(path), path};
}

// What a sweep point of `m` gives for the scene with these overrides, as the sweep runs it (the
// measurement's check, then its point): its JSON without the resolved scene it records, or its
// refusal.
nlohmann::json outcome(const MeasurementEntry& m, const SceneText& t,
                       const std::vector<std::string>& sets) {
    try {
        const Scene sc = parse_scene(t.text, t.source, sets);
        if (m.check)
            check_measurement(sc, *m.check);
        nlohmann::json j = without_timing(m.sweep.point(MeasureInput{sc, t, sets, 1, false}));
        j.erase("scene");
        j.erase("scene_overrides"); // the record of the change itself, not a result
        return j;
    } catch (const std::exception& e) {
        return nlohmann::json{{"error", e.what()}};
    }
}

// Values a sweep could give a numeric key, other than its value in the device: --values are
// numbers, so only number, integer and number-list keys can be swept at all.
std::vector<std::string> sweep_values(const SchemaKey& k) {
    switch (k.type) {
    case KeyType::number: {
        const double d = k.num_default;
        std::vector<std::string> v;
        for (double x : {d * 1.37 + 0.011, d * 0.73, d + 1.0, 0.5, 2.0, 1e-3}) {
            std::ostringstream o;
            o.precision(17);
            o << x;
            v.push_back(o.str());
        }
        return v;
    }
    case KeyType::integer: {
        const auto d = k.int_default;
        return {std::to_string(d + 1), std::to_string(d + 2), std::to_string(d - 1), "1", "3"};
    }
    case KeyType::numbers:
        return {"[1e-7]", "[2.5]"};
    default:
        return {};
    }
}

struct UnreadCase {
    const char* measurement;
    std::string scene;             // a scene file of the source tree ("": the built-in device)
    std::vector<std::string> sets; // the device with these, quick enough to run ~100 times
    std::string read_key_value;    // a key it reads, changed: the outcome must change
};

// For every numeric schema key the measurement does not read: a scene that differs in that key
// alone (at a value the scene accepts) gives the same point, so a sweep over it would repeat one
// result and refusing it is right. The check itself can fail: a read key changes the point.
void expect_unread_keys_change_nothing(const UnreadCase& c) {
    const MeasurementEntry& m = find_measurement(c.measurement);
    const SceneText t = scene_text(c.scene);
    const nlohmann::json base = outcome(m, t, c.sets);
    ASSERT_FALSE(base.contains("error")) << base.dump();
    std::vector<std::string> read = c.sets;
    read.push_back(c.read_key_value);
    EXPECT_NE(outcome(m, t, read), base) << c.read_key_value << " is read, yet changed nothing";
    int tried = 0;
    for (const SchemaKey& k : scene_schema()) {
        const std::string key(k.key);
        if (reads_key(m, key))
            continue;
        for (const std::string& v : sweep_values(k)) {
            std::vector<std::string> sets = c.sets;
            sets.push_back(key + "=" + v);
            try {
                (void)parse_scene(t.text, t.source, sets);
            } catch (const SceneError&) {
                continue; // not a value this key takes here: try the next
            }
            ++tried;
            EXPECT_EQ(outcome(m, t, sets), base)
                << c.measurement << " does not declare " << key << ", but " << key << " = " << v
                << " changes its point";
            break;
        }
    }
    EXPECT_GT(tried, 20) << "too few unread keys could be changed to test anything";
}

TEST(SweepKeys, GainLinearIgnoresEveryKeyItDoesNotRead) {
    expect_unread_keys_change_nothing(
        {"gain", "", {"gain.method=linear"}, "drive.omega=14.2"}); // with the device's off state
}

TEST(SweepKeys, GainMdIgnoresEveryKeyItDoesNotRead) {
    expect_unread_keys_change_nothing({"gain", "", {"gain.periods=20"}, "gain.periods=30"});
}

TEST(SweepKeys, SpectrumIgnoresEveryKeyItDoesNotRead) {
    expect_unread_keys_change_nothing({"spectrum", "", {}, "masses.ratio=3"});
}

TEST(SweepKeys, VacfIgnoresEveryKeyItDoesNotRead) {
    expect_unread_keys_change_nothing(
        {"vacf", "", {"vacf.k0_per_n=[1e-8]", "vacf.duration=2"}, "vacf.seed=2"});
}

TEST(SweepKeys, SwitchIgnoresEveryKeyItDoesNotRead) {
    expect_unread_keys_change_nothing(
        {"switch",
         "",
         {"switch.before_periods=30", "switch.after_periods=30", "switch.window_periods=5"},
         "switch.hop_periods=3"});
}

TEST(SweepKeys, BandKnobsIgnoresEveryKeyItDoesNotRead) {
    expect_unread_keys_change_nothing(
        {"band_knobs",
         "scenes/paper/band_Knobs.toml",
         {"band_knobs.configurations=2", "band_knobs.nkk_max=1", "band_knobs.ratios=[10]"},
         "band_knobs.seed=2"});
}

TEST(SweepKeys, CrystallizeIgnoresEveryKeyItDoesNotRead) {
    expect_unread_keys_change_nothing(
        {"crystallize",
         "scenes/crystallize_pressure.toml",
         {"crystallize.initial_conditions=1", "crystallize.melt_time=50",
          "crystallize.stop_temperature=1e-4"},
         "crystallize.seed=2"});
}

TEST(SweepKeys, EveryDeclaredKeyIsASchemaKeyOrTable) {
    for (const MeasurementEntry& m : measurements()) {
        EXPECT_FALSE(m.reads.empty()) << m.name;
        for (const std::string& r : m.reads) {
            if (r.back() == '.') {
                const bool any = std::any_of(
                    scene_schema().begin(), scene_schema().end(),
                    [&](const SchemaKey& k) { return std::string(k.key).rfind(r, 0) == 0; });
                EXPECT_TRUE(any) << m.name << " reads " << r << "*, which holds no key";
            } else {
                EXPECT_NE(find_schema_key(r), nullptr) << m.name << " reads unknown " << r;
            }
        }
    }
}

// The one "did you mean": the nearest name nearer than the bound, the first of equals, or none.
TEST(SweepKeys, NearestNameIsTheFirstNearestWithinTheBound) {
    const std::vector<std::string> names = {"gain", "ratio", "radio"};
    EXPECT_EQ(nearest_name("ratoi", names, 3), "ratio");
    EXPECT_EQ(nearest_name("rabio", names, 3), "ratio"); // ratio and radio at 1: the first
    EXPECT_EQ(nearest_name("zzzzz", names, 3), "");
    EXPECT_EQ(nearest_name("gzzn", names, 2), ""); // 2 edits: not nearer than 2
    // Two neighbours swapped are one edit (optimal string alignment), not two.
    EXPECT_EQ(edit_distance("gian", "gain"), 1u);
    EXPECT_EQ(nearest_name("gian", names, 2), "gain");
    EXPECT_EQ(edit_distance("ratoi", "ratio"), 1u);
    EXPECT_EQ(edit_distance("abc", "cba"), 2u);
    EXPECT_EQ(edit_distance("", "abc"), 3u);
    EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

// A new column names its unit: the printed table's units line and summary.json's column_units
// come from one table.
TEST(SweepKeys, EveryColumnHasAUnit) {
    for (const MeasurementEntry& m : measurements())
        for (const SweepColumn& c : m.sweep.columns)
            EXPECT_TRUE(sweep_column_unit(c.name).has_value())
                << m.name << " column " << c.name << " has no unit in sweep_column_unit";
    EXPECT_FALSE(sweep_column_unit("no_such_column").has_value());
    EXPECT_EQ(sweep_column_unit("gap_low"), "1 / time");
}

TEST(SweepKeys, RefusalNamesTheKeysTheMeasurementReads) {
    const MeasurementEntry& gain = find_measurement("gain");
    try {
        check_sweep_key(gain, "vacf.k0_per_n");
        FAIL() << "vacf.k0_per_n accepted for a gain sweep";
    } catch (const SceneError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("'vacf.k0_per_n'"), std::string::npos) << msg;
        for (const char* k : {"gain.*", "drive.*", "pressure.*", "lattice.*"})
            EXPECT_NE(msg.find(k), std::string::npos) << msg;
    }
    EXPECT_NO_THROW(check_sweep_key(gain, "gain.p_off"));
    EXPECT_NO_THROW(check_sweep_key(gain, "drive.omega"));
    // An unknown key is --over's own error, with the nearest keys (it was left to the scene's
    // check, which named a --set the user never typed).
    try {
        check_sweep_key(gain, "drive.omga");
        FAIL() << "drive.omga accepted";
    } catch (const UsageError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("sweep --over 'drive.omga': unknown key"), std::string::npos) << msg;
        EXPECT_NE(msg.find("drive.omega"), std::string::npos) << msg;
    }
    EXPECT_THROW(check_sweep_key(find_measurement("spectrum"), "gain.p_off"), SceneError);
    EXPECT_THROW(check_sweep_key(find_measurement("spectrum"), "drive.amplitude"), SceneError);
    EXPECT_NO_THROW(check_sweep_key(find_measurement("spectrum"), "drive.omega"));
}

// A Lorentzian peak narrower than the grid: the maximum is x0, in closed form.
TEST(SweepRefine, GoldenSectionBracketsAClosedFormMaximumToTheTolerance) {
    const double x0 = 14.4471234, g = 0.004;
    int calls = 0;
    auto f = [&](double x) -> std::optional<double> {
        ++calls;
        return 1.0 / ((x - x0) * (x - x0) + g * g);
    };
    // The grid 12:17:51 (spacing 0.1): its largest point and neighbours.
    std::vector<double> grid;
    for (int i = 0; i < 51; ++i)
        grid.push_back(12.0 + 0.1 * i);
    std::size_t best = 0;
    for (std::size_t i = 0; i < grid.size(); ++i)
        if (*f(grid[i]) > *f(grid[best]))
            best = i;
    calls = 0;
    for (const double tol : {1e-3, 1e-4, 1e-6}) {
        calls = 0;
        const RefinedMaximum r =
            refine_maximum(f,
                           {grid[best - 1], grid[best], grid[best + 1], *f(grid[best - 1]),
                            *f(grid[best]), *f(grid[best + 1])},
                           tol, 60);
        calls -= 3;
        EXPECT_TRUE(r.converged) << tol;
        EXPECT_LE(r.b - r.a, tol);
        EXPECT_LE(r.a, x0);
        EXPECT_GE(r.b, x0);
        EXPECT_LE(std::abs(r.m - x0), tol);
        // The location's stated uncertainty covers the true maximum and is within the bracket.
        EXPECT_LE(std::abs(r.m - x0), r.location_error) << tol;
        EXPECT_LE(r.location_error, r.b - r.a);
        EXPECT_DOUBLE_EQ(r.location_error, std::max(r.m - r.a, r.b - r.m));
        EXPECT_EQ(r.points, calls);
        // Golden section: 0.618 per point once settled; from 0.2 to tol in about
        // log(0.2 / tol) / log(1.618) points, with a few to spare.
        EXPECT_LE(r.points, static_cast<int>(std::log(0.2 / tol) / std::log(1.618)) + 4) << tol;
        EXPECT_DOUBLE_EQ(r.fm, *f(r.m));
    }
    // Bounded: stops at max_points, says so, and keeps a bracket around the best point.
    const RefinedMaximum cut =
        refine_maximum(f,
                       {grid[best - 1], grid[best], grid[best + 1], *f(grid[best - 1]),
                        *f(grid[best]), *f(grid[best + 1])},
                       1e-9, 5);
    EXPECT_FALSE(cut.converged);
    EXPECT_EQ(cut.points, 5);
    EXPECT_NE(cut.stopped.find("--refine-max"), std::string::npos) << cut.stopped;
    EXPECT_LE(cut.a, x0);
    EXPECT_GE(cut.b, x0);
    EXPECT_LE(std::abs(cut.m - x0), cut.location_error); // stopped short: still covers x0
    // A failing point stops it too.
    int n = 0;
    auto failing = [&](double x) -> std::optional<double> {
        if (++n == 3)
            return std::nullopt;
        return f(x);
    };
    const RefinedMaximum broke =
        refine_maximum(failing,
                       {grid[best - 1], grid[best], grid[best + 1], *f(grid[best - 1]),
                        *f(grid[best]), *f(grid[best + 1])},
                       1e-6, 40);
    EXPECT_FALSE(broke.converged);
    EXPECT_EQ(broke.points, 3);
    EXPECT_NE(broke.stopped.find("failed"), std::string::npos);
    // Asked before each point whether the bracket is good enough: stops there, says why, and
    // still brackets the maximum.
    int asked = 0;
    const RefinedMaximum enough =
        refine_maximum(f,
                       {grid[best - 1], grid[best], grid[best + 1], *f(grid[best - 1]),
                        *f(grid[best]), *f(grid[best + 1])},
                       1e-9, 60, {}, [&](const Bracket& br) -> std::string {
                           ++asked;
                           return br.b - br.a < 0.01 ? "narrow enough" : "";
                       });
    EXPECT_FALSE(enough.converged);
    EXPECT_EQ(enough.stopped, "narrow enough");
    EXPECT_LT(enough.b - enough.a, 0.01);
    EXPECT_EQ(asked, enough.points + 1);
    EXPECT_LE(enough.a, x0);
    EXPECT_GE(enough.b, x0);
}

// The location's uncertainty from the values' error, on a parabola in closed form:
// f = f0 - k (x - x0)^2 / 2 has f'' = -k, so f falls by sigma at dx = sqrt(2 sigma / k) whichever
// three points it is sampled at; then the same through refine_maximum's own points.
TEST(SweepRefine, LocationFromErrorIsTheParabolasClosedForm) {
    const double x0 = 14.4478, f0 = 489.42, k = 3.0e6, sigma = 2.56;
    auto f = [&](double x) { return f0 - 0.5 * k * (x - x0) * (x - x0); };
    const double dx = std::sqrt(2.0 * sigma / k); // 1.306e-3
    // Unevenly spaced points, in any order, with points farther out that must not be used.
    std::vector<std::pair<double, double>> pts;
    for (const double x : {14.40, 14.4478 + 3e-4, 14.4478 - 1e-4, 14.50, 14.4478 - 7e-4})
        pts.emplace_back(x, f(x));
    const double best = 14.4478 - 1e-4;
    const LocationFromError r = location_from_error(pts, best, sigma);
    ASSERT_TRUE(r.ok) << r.why;
    EXPECT_NEAR(r.curvature, -k, 1e-6 * k);
    EXPECT_NEAR(r.vertex, x0, 1e-9);
    EXPECT_NEAR(r.dx, dx, 1e-6 * dx);
    EXPECT_DOUBLE_EQ(r.sigma, sigma);
    EXPECT_DOUBLE_EQ(r.x[0], 14.4478 - 7e-4); // the nearest on each side
    EXPECT_DOUBLE_EQ(r.x[1], best);
    EXPECT_DOUBLE_EQ(r.x[2], 14.4478 + 3e-4);
    // The values within one error of the maximum are those within dx of the vertex.
    EXPECT_NEAR(f(x0 + r.dx), f0 - sigma, 1e-9 * f0);
    // No error: no spread. No neighbour on one side, or not concave: said, not guessed.
    EXPECT_DOUBLE_EQ(location_from_error(pts, best, 0.0).dx, 0.0);
    EXPECT_FALSE(location_from_error({{1.0, 2.0}, {2.0, 3.0}}, 2.0, 1.0).ok);
    const LocationFromError flat = location_from_error({{1, 5}, {2, 5}, {3, 5}}, 2.0, 1.0);
    EXPECT_FALSE(flat.ok);
    EXPECT_FALSE(flat.why.empty());
    EXPECT_FALSE(location_from_error({{1, 5}, {2, 4}, {3, 5}}, 2.0, 1.0).ok); // a minimum
    EXPECT_FALSE(location_from_error(pts, best, NAN).ok);
    // The refinement's own measured points, from a grid bracket of two spacings 0.1: every
    // parabola through three of them is the curve, so dx is the closed form's.
    std::vector<std::pair<double, double>> measured;
    auto g = [&](double x) -> std::optional<double> {
        measured.emplace_back(x, f(x));
        return f(x);
    };
    const double a = 14.4, m = 14.5, b = 14.6;
    for (const double x : {a, m, b})
        (void)g(x);
    int seen = 0;
    double last_width = INFINITY;
    const RefinedMaximum rm = refine_maximum(
        g, {a, m, b, f(a), f(m), f(b)}, 1e-6, 60, [&](int n, double x, const Bracket& br) {
            EXPECT_EQ(n, ++seen); // told of every point, in order
            EXPECT_GT(x, br.a);
            EXPECT_LT(x, br.b);
            EXPECT_LE(br.b - br.a, last_width);
            last_width = br.b - br.a;
        });
    EXPECT_EQ(seen, rm.points);
    EXPECT_TRUE(rm.converged);
    const LocationFromError from_run = location_from_error(measured, rm.m, sigma);
    ASSERT_TRUE(from_run.ok) << from_run.why;
    EXPECT_NEAR(from_run.dx, dx, 1e-3 * dx);
    // The bracket is far narrower than what the error allows: the two are different numbers.
    EXPECT_LT(rm.b - rm.a, 1e-3 * from_run.dx);
    // The estimate of the points left, from the bracket's width: 0.618 per point.
    EXPECT_EQ(golden_points_left(1e-6, 1e-6), 0);
    EXPECT_EQ(golden_points_left(0.2, 1e-4), 16);
    EXPECT_EQ(golden_points_left(0.2, 0.0), 0);
    EXPECT_EQ(golden_points_left(NAN, 1e-4), 0);
}

// A gain figure's curves together, on curves in closed form: G = c (1 + p) at p = 0.1 .. 0.4.
TEST(GainFigureFields, RatiosDifferencesAndErrorsOfTheCurves) {
    auto curve = [](double c, const std::string& method, double err) {
        nlohmann::json s = {{"method", method}, {"points", nlohmann::json::array()}};
        for (const double p : {0.1, 0.2, 0.3, 0.4})
            s["points"].push_back({{"value", p},
                                   {"pressure", p},
                                   {"gain", c * (1.0 + p)},
                                   {"gain_linear", 1.0 + p},
                                   {"error_estimate", err}});
        s["points"].push_back({{"value", 0.5}, {"error", "unstable"}}); // a failed point
        return s;
    };
    const nlohmann::json f =
        gain_figure_fields({curve(1.0, "md", 1e-3), curve(1.01, "md", 1e-3), nlohmann::json()},
                           {"a", "b", "c"}, "pressure.target", {0.31, 0.1});
    const nlohmann::json& a = f["curve_results"][0];
    EXPECT_EQ(a["points"], 4);
    EXPECT_EQ(a["value_min"], 0.1);
    EXPECT_EQ(a["value_max"], 0.4);
    EXPECT_EQ(a["points_within_error_of_linear"], 4);
    EXPECT_EQ(f["curve_results"][1]["points_within_error_of_linear"], 0); // 1% off, error 0.1%
    // The largest ratio of a rising G: the highest pressure over the lowest.
    EXPECT_DOUBLE_EQ(a["largest_ratio"]["ratio"].get<double>(), 1.4 / 1.1);
    EXPECT_EQ(a["largest_ratio"]["p_on"], 0.4);
    EXPECT_EQ(a["largest_ratio"]["p_off"], 0.1);
    EXPECT_EQ(f["curve_results"][2]["points"], 0); // the failed curve: no numbers
    // The curves differ by 1% everywhere (the failed curve has no points to compare).
    EXPECT_FALSE(f.contains("largest_relative_difference"));
    const nlohmann::json g = gain_figure_fields({curve(1.0, "md", 1e-3), curve(1.01, "md", 1e-3)},
                                                {"a", "b"}, "pressure.target", {0.31, 0.1});
    EXPECT_NEAR(g["largest_relative_difference"]["relative"].get<double>(), 0.01, 1e-12);
    // p_on = 0.31 is nearest the point at 0.3; against 0.1 and 0.2 its largest ratio is 1.3/1.1.
    const nlohmann::json& r = g["p_on_ratios"][0];
    EXPECT_EQ(r["p_on"], 0.3);
    EXPECT_DOUBLE_EQ(r["largest_ratio"].get<double>(), 1.3 / 1.1);
    EXPECT_DOUBLE_EQ(r["pressure_change"].get<double>(), (0.3 - 0.1) / 0.3);
    EXPECT_FALSE(g["p_on_ratios"][1].contains("largest_ratio")); // nothing below 0.1
    // Linear response has no error to be within; a sweep over another key has no ratios.
    const nlohmann::json l =
        gain_figure_fields({curve(1.0, "linear", 0.0)}, {"a"}, "drive.omega", {});
    EXPECT_FALSE(l["curve_results"][0].contains("points_within_error_of_linear"));
    EXPECT_FALSE(l["curve_results"][0].contains("largest_ratio"));
    EXPECT_FALSE(l.contains("p_on_ratios"));
}

// Linear response is exact for the linearised model: its rows and ratios print no error (no
// "+- 0"), while sweep.csv keeps the columns (0); MD rows keep their errors.
TEST(SweepOutput, LinearResponsePrintsNoErrorAndMdKeepsIt) {
    namespace fs = std::filesystem;
    const fs::path d = fs::temp_directory_path() / ("grains_sweep_out_" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    auto run = [&](const std::string& method, const std::string& sets, const std::string& out) {
        const int rc = test_support::run_binary(
            GRAINS_BINARY,
            {"sweep", "--measure", "gain", "--over", "pressure.target", "--values", "0.05,0.1",
             "--set", "gain.method=" + method, "--set", "gain.periods=50", "--set", sets,
             "--threads", "1", "--out", (d / out).string()},
            d / "log");
        EXPECT_EQ(rc, 0) << test_support::slurp(d / "log");
        return test_support::slurp(d / "log");
    };
    for (const char* p_off : {"gain.p_off=0", "gain.p_off=0.032"}) {
        const std::string lin = run("linear", p_off, "lin");
        EXPECT_EQ(lin.find("+-"), std::string::npos) << lin;
        EXPECT_EQ(lin.find(" error "), std::string::npos) << lin;
        const std::string csv = test_support::slurp(d / "lin" / "sweep.csv");
        EXPECT_NE(csv.find(",error_estimate,"), std::string::npos) << csv;
        const std::string md = run("md", p_off, "md");
        EXPECT_NE(md.find("gain +- "), std::string::npos) << md; // the error's heading
    }
    EXPECT_NE(run("linear", "gain.p_off=0", "lin").find("linear response: exact"),
              std::string::npos);
    EXPECT_NE(run("md", "gain.p_off=0", "md").find("+-"), std::string::npos);
    fs::remove_all(d);
}

TEST(SweepNetwork, ContactNetworkSeesAContactMadeOrBroken) {
    const Scene sc = parse_scene(builtin_device_scene(), "<built-in device>");
    Snapshot s = build_snapshot(sc);
    const nlohmann::json a = contact_network(s);
    EXPECT_EQ(a["grains"], 30);
    // The unstressed device: 90 contacts, 78 between grains and 12 of grains with the walls.
    EXPECT_EQ(a["contacts"].size(), 90u);
    std::size_t walls = 0;
    for (const auto& c : a["contacts"])
        walls += c.get<long>() < 0;
    EXPECT_EQ(walls, 12u);
    EXPECT_EQ(contact_network(s), a);
    s.diameter[7] *= 0.9; // grain 7 loses its contacts
    EXPECT_NE(contact_network(s), a);
    EXPECT_LT(contact_network(s)["contacts"].size(), 90u);
}

// docs/sweeps.md names every column a sweep can write, for every measurement.
TEST(SweepDocs, EveryColumnIsDocumented) {
    std::ifstream in(std::string(GRAINS_SOURCE_DIR) + "/docs/sweeps.md");
    ASSERT_TRUE(in) << "docs/sweeps.md";
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string doc = ss.str();
    for (const char* c : {"value", "contacts_changed", "network", "status", "refined"})
        EXPECT_NE(doc.find(std::string("`") + c + "`"), std::string::npos) << c;
    for (const MeasurementEntry& m : measurements()) {
        ASSERT_NE(doc.find("\n## " + m.name + "\n"), std::string::npos) << m.name;
        const std::size_t at = doc.find("\n## " + m.name + "\n");
        const std::size_t end = doc.find("\n## ", at + 1);
        const std::string section = doc.substr(at, end == std::string::npos ? end : end - at);
        for (const SweepColumn& c : m.sweep.columns)
            EXPECT_NE(section.find("| `" + c.name + "` |"), std::string::npos)
                << m.name << " column " << c.name << " is not in its section of docs/sweeps.md";
    }
}

// A gain point read back from a checkpoint written before the `determined` flags were is judged
// by their rule (error below value), not taken as determined; a flag written is read as such.
TEST(SweepKeys, PointsWithoutTheDeterminedFlagsAreJudgedByTheirErrors) {
    const MeasurementEntry& gain = find_measurement("gain");
    auto column = [&](const char* name, const nlohmann::json& r) {
        for (const SweepColumn& c : gain.sweep.columns)
            if (c.name == name)
                return c.value(r);
        ADD_FAILURE() << "no column " << name;
        return -1.0;
    };
    nlohmann::json r = {
        {"gain", 1e-3}, {"error_estimate", 2e-3}, {"gain_ratio", 50.0}, {"gain_ratio_error", 10.0}};
    r["off"] = {{"gain", 2e-5}, {"error_estimate", 1e-6}};
    EXPECT_EQ(column("determined", r), 0.0);
    EXPECT_EQ(column("off_determined", r), 1.0);
    EXPECT_EQ(column("ratio_determined", r), 1.0);
    r["gain_ratio_error"] = 50.0; // equal: not below
    EXPECT_EQ(column("ratio_determined", r), 0.0);
    r["determined"] = true; // a written flag wins
    EXPECT_EQ(column("determined", r), 1.0);
    // Linear response: an exact 0 error is determined.
    EXPECT_EQ(column("determined", nlohmann::json{{"gain", 0.04}, {"error_estimate", 0.0}}), 1.0);
    // The note on the row names what is not determined.
    r.erase("determined");
    EXPECT_NE(gain.sweep.note(r).find("on G and ratio not determined"), std::string::npos)
        << gain.sweep.note(r);
}

} // namespace
} // namespace grains
