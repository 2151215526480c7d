#pragma once
// The one registry of measurements (spectrum, gain, switch, vacf, band_knobs,
// crystallize): the single commands,
// `grains sweep --measure NAME` and `grains figure` all find what they run here by name. A new
// measurement is one more entry: how to run it on a validated scene, what the single command
// prints and writes, and the sweep's table.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/checks.hpp"
#include "protocols/scene.hpp"

namespace grains {

// A scene's TOML text and the name errors use for it (the built-in device when none given).
struct SceneText {
    std::string text, source;
};

struct CsvTable {
    std::string name, header; // file name in the output folder, its header line
    std::vector<std::vector<double>> rows;
};

struct MeasureInput {
    const Scene& scene;                   // validated; the entry's check passed
    const SceneText& text;                // what it was parsed from (other states derive from it)
    const std::vector<std::string>& sets; // the overrides it was parsed with
    int threads = 1;
    bool progress = false; // progress on stderr (off inside a sweep's points)
    int ranks_per_ic = 1;  // MPI ranks that share an umbrella initial condition's copies
};

struct MeasureResult {
    nlohmann::json summary;       // summary.json: values with error estimates and wall time
    std::vector<CsvTable> tables; // the data files written beside it
};

// What a sweep's point rows go into: sweep.csv and the entry's further tables.
struct SweepOutput {
    std::vector<std::vector<double>> rows;
    std::vector<CsvTable> more;
};

struct SweepTable {
    std::string csv_header;     // sweep.csv's header, the swept value first
    std::string plot;           // plot kind of the sweep's folder ("" draws nothing)
    std::vector<CsvTable> more; // further CSVs (empty rows) that add_point fills
    // One point as one job on one thread, no progress: the JSON its row is made from.
    std::function<nlohmann::json(const MeasureInput&)> point;
    // The fields of summary.json that record the base scene.
    std::function<nlohmann::json(const Scene& base)> summary_fields;
    std::function<void(const std::string& over)> print_header;
    // A finished point: prints its line, adds its rows; returns what summary.points keeps.
    std::function<nlohmann::json(double value, nlohmann::json point, SweepOutput& out)> add_point;
    // After the last point (may be empty): e.g. ratios against one of the points.
    std::function<void(const std::string& over, SweepOutput& out)> finish;
};

struct MeasurementEntry {
    std::string name;
    std::optional<Measurement> check; // check_measurement before anything is relaxed or run
    std::function<MeasureResult(const MeasureInput&)> run; // the single command's work
    // The single command's lines on stdout, once summary.json is known to be finite.
    std::function<void(const MeasureInput&, const MeasureResult&)> report;
    std::string plot; // plot kind of the single command's folder ("" draws nothing)
    SweepTable sweep;
};

const std::vector<MeasurementEntry>& measurements();
std::vector<std::string> measurement_names();
// Throws std::invalid_argument naming the registered measurements when `name` is not one.
const MeasurementEntry& find_measurement(const std::string& name);

// The off state of a switch or an on/off gain: the on scene's text and overrides with
// pressure.target = gain.p_off (full precision), validated like any scene.
// Its errors name gain.p_off, the key the user set, not the pressure.target it was copied into.
Scene off_state_scene(const SceneText& t, const std::vector<std::string>& on_sets, const Scene& on);
// A scene error of the off state, said of gain.p_off: every pressure.target in it becomes
// gain.p_off (both are pressures in eps / sigma^2, so the limits stand as they are).
std::string off_state_error(const std::string& what);
// Runs f, a step of the off state (its check or relaxation), with its scene errors said of
// gain.p_off.
template <class F> decltype(auto) as_off_state(F&& f) {
    try {
        return f();
    } catch (const SceneError& e) {
        throw SceneError(off_state_error(e.what()));
    }
}

// The entries, defined beside their measurements (measure_*.cpp).
MeasurementEntry spectrum_measurement();
MeasurementEntry gain_measurement();
MeasurementEntry switch_measurement();
MeasurementEntry vacf_measurement();
MeasurementEntry band_knobs_measurement();
MeasurementEntry crystallize_measurement();

// The eigenfrequencies in a spectrum result (its spectrum.csv), ascending.
std::vector<double> spectrum_omega(const MeasureResult& r);

} // namespace grains
