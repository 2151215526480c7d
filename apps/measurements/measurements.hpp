#pragma once
// The one registry of measurements (spectrum, gain, switch, vacf, band_knobs,
// crystallize): the single commands,
// `grains sweep --measure NAME` and `grains figure` all find what they run here by name. A new
// measurement is one more entry: how to run it on a validated scene, what the single command
// prints and writes, and the sweep's table.
#include <functional>
#include <future>
#include <map>
#include <mutex>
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

// Results that a run's points share, each computed once (a gain sweep's off state, the same
// scene at every point over pressure.target): one per sweep, so that nothing outlives the
// command that made it. Points that ask for a key at the same time wait for the first; the
// measurement is deterministic, so the result is the same as measuring it each time.
class SharedResults {
  public:
    nlohmann::json get(const std::string& key, const std::function<nlohmann::json()>& compute);

  private:
    std::mutex mu_;
    std::map<std::string, std::shared_future<nlohmann::json>> done_;
};

struct MeasureInput {
    MeasureInput(const Scene& sc, const SceneText& t, const std::vector<std::string>& s,
                 int n_threads = 1, bool show_progress = false)
        : scene(sc), text(t), sets(s), threads(n_threads), progress(show_progress) {}
    const Scene& scene;                   // validated; the entry's check passed
    const SceneText& text;                // what it was parsed from (other states derive from it)
    const std::vector<std::string>& sets; // the overrides it was parsed with
    int threads = 1;
    bool progress = false;           // progress on stderr (off inside a sweep's points)
    int ranks_per_ic = 1;            // MPI ranks that share an umbrella initial condition's copies
    std::string checkpoint_dir;      // a measurement that checkpoints keeps it here ("": none)
    bool resume = false;             // continue from the checkpoint in checkpoint_dir
    std::string part_of;             // a figure's curve: what the figure's folder keeps
    SharedResults* shared = nullptr; // a sweep's shared results (nullptr: compute each time)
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

// One column of a sweep: its sweep.csv heading, how a point's JSON gives its number, and how the
// printed table shows it. The header and every row come from the one list.
struct SweepColumn {
    std::string name;
    // Empty: the table's finish sets it (0 until then).
    std::function<double(const nlohmann::json& point)> value;
    std::string label;      // heading in the printed table ("": not printed)
    std::string format;     // printed cell, printf ("%-10.4g"); its width sets the heading's
    std::string error = {}; // the column holding this one's error estimate ("": none)
    // Whether the sweep has the column, from its points' scenes (empty: always); e.g. the off
    // state's columns only where some point sets gain.p_off.
    std::function<bool(const Scene& point)> present = {};
};

// A sweep column's unit in the schema's unit words ("eps / sigma^2", "1 / time"; "" a pure
// number), by the column's sweep.csv name; nullopt for a name the table does not hold (a test
// holds every registry column to it, so a new column names its unit).
std::optional<std::string> sweep_column_unit(const std::string& name);

// A column's value: the point's number at `key`.
inline std::function<double(const nlohmann::json&)> json_number(const char* key) {
    return [key](const nlohmann::json& r) { return r[key].get<double>(); };
}

struct SweepTable {
    std::vector<SweepColumn> columns; // after the swept value (sweep.csv's first column)
    // The points relax the device: each row carries contacts_changed, whether its relaxed contact
    // network differs from the base point's (a point's JSON may bring its own
    // "contact_network", contact_network() of its relaxed packing; otherwise the sweep relaxes
    // the point's scene once more to get it).
    bool network = false;
    std::string plot;           // plot kind of the sweep's folder ("" draws nothing)
    std::vector<CsvTable> more; // further CSVs (empty rows) that `extra` fills
    // One point as one job on one thread, no progress: the JSON its row is made from.
    std::function<nlohmann::json(const MeasureInput&)> point;
    // The fields of summary.json that record the base scene.
    std::function<nlohmann::json(const Scene& base)> summary_fields;
    // After a point's row and line (may be empty): its rows of `more`, and what summary.points
    // keeps of its JSON.
    std::function<void(double value, nlohmann::json& point, SweepOutput& out)> extra;
    // Appended to a point's printed line (may be empty).
    std::function<std::string(const nlohmann::json& point)> note;
    // After the last point (may be empty): e.g. ratios against one of the points, printed from
    // the finished points' JSON (each with "value").
    std::function<void(const std::string& over, const std::vector<nlohmann::json>& ok_points)>
        finish;

    // The columns a sweep of these point scenes has (present() of any point), in order.
    std::vector<SweepColumn> columns_for(const std::vector<Scene>& points) const;
    std::size_t index_of(const std::string& column) const; // in `columns` (0-based)
};

// An option of a measurement's own command: `--flag VALUE` is `--set key=VALUE`.
struct CommandOption {
    std::string flag, help, key;
    std::vector<std::string> choices; // empty: any value the key takes
};

struct MeasurementEntry {
    std::string name;
    // `grains NAME`'s one-line help (empty: no command of its own; sweeps and figures only),
    // its options, and whether it takes --resume DIR (its checkpoint, in its --out folder) and
    // --ranks-per-ic (MPI ranks sharing one unit's work).
    std::string help;
    std::vector<CommandOption> options;
    bool resumable = false, team_ranks = false;
    // Keeps its finished parts in its folder (--out, else out/NAME) and takes --resume DIR.
    bool keeps_parts = false;
    // The command needs a SCENE (its scene files, e.g. "scenes/crystallize.toml"; empty: the
    // built-in device serves); a resumable one writes to out/NAME without --out.
    std::string scene_required;
    std::optional<Measurement> check; // check_measurement before anything is relaxed or run
    std::function<MeasureResult(const MeasureInput&)> run; // the single command's work
    // The single command's lines on stdout, once summary.json is known to be finite.
    std::function<void(const MeasureInput&, const MeasureResult&)> report;
    std::string plot; // plot kind of the single command's folder ("" draws nothing)
    SweepTable sweep;
    // The scene keys the measurement reads: dotted keys, or prefixes ending in '.' for a whole
    // table ("gain."). A sweep over any other key would repeat one result, so it is refused
    // (check_sweep_key). A key counts as read when it can change the result or the refusal.
    std::vector<std::string> reads;
};

// The keys every measurement that relaxes the device reads: the lattice, its masses, the law,
// the ports, the pressure and the dynamics (time step, skin, damping).
std::vector<std::string> device_keys();
// Whether the entry reads `key` (one of its reads, or under one of its prefixes).
bool reads_key(const MeasurementEntry& m, const std::string& key);
// Refuses (SceneError) a sweep over a scene key the measurement does not read, naming the keys
// it does read. A key that is not in the schema is left to the scene's own check.
void check_sweep_key(const MeasurementEntry& m, const std::string& key);

// The contact network of a relaxed packing as sorted numbers: pair i < j as i N + j, grain i
// against the bottom wall as -(2 i + 1), the top wall -(2 i + 2); contacts are counted as the
// pairs within 1e-9 sigma of touching, as prepare_scene counts the lattice's own network.
nlohmann::json contact_network(const Snapshot& relaxed);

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
