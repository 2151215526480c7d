#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/scene_file.hpp"
#include "measurements/measurements.hpp"
#include "protocols/scene.hpp"

namespace grains {

struct CommonOptions {
    std::string scene;             // empty and not given: the built-in device
    bool scene_given = false;      // a SCENE argument was on the command line (even "")
    std::vector<std::string> sets; // --set key=value
    std::string out;               // --out DIR (empty: write nothing)
    bool out_given = false;        // --out was on the command line (so "" is refused)
    int threads = 1;
    int ranks_per_ic = 1;       // --ranks-per-ic: MPI ranks sharing one umbrella initial condition
    std::string checkpoint_dir; // a resumable measurement's checkpoint folder (its --out)
    bool resume = false;        // --resume: continue from it
    bool no_plot = false;       // --no-plot: the data only
    bool quiet = false;         // --quiet: no progress on stderr, only warnings and errors
    // Where this run is a part of a larger command's folder (a figure's curve): what its
    // interrupt says is kept there, as "the finished curves of figure NAME ... in 'DIR'".
    std::string part_of;
};

// Every command's first step: refuses an unusable --out (empty, a file, not writable) before
// any work, naming the path (OutputError, exit status 4).
void check_output(const CommonOptions& o);

// A figure's variants (figure.variants) as scenes, all parsed, so validated, before any runs:
// scene i is the scene text with the command's --set overrides and then variant i's.
struct FigureVariants {
    std::vector<std::vector<std::string>> sets;
    std::vector<Scene> scenes;
};
FigureVariants figure_variant_scenes(const CommonOptions& o, const SceneText& t,
                                     const std::vector<std::vector<std::string>>& variants);

struct SweepOptions {
    std::string over;                 // dotted scene key
    std::string values;               // "1,2,3" or "a:b:n[:log]"
    std::string measure = "spectrum"; // a registered measurement
    std::string refine = {};          // a column whose maximum to bracket ("": none)
    double refine_tol = 0.0;          // bracket width to reach (0: the grid spacing / 1000)
    int refine_max = 40;              // at most this many extra points
    std::string values_key = {};      // the scene key the values came from ("": --values)
    bool measure_given = true;        // false: `grains sweep` without --measure (said once)
};

int cmd_info(const CommonOptions& o);
int cmd_run(const CommonOptions& o);
int cmd_sweep(const CommonOptions& o, const SweepOptions& w);
int cmd_convergence(const CommonOptions& o);
int cmd_figure(const CommonOptions& o, const std::string& name);
// What a long paper figure costs ("about 11 minutes on 2 threads ..."), said as it starts and
// in the figure list; "" for the ones that take seconds.
std::string figure_cost_note(const std::string& name);
// grains nkk FILE: N_kk of a configuration file (configuration_file.hpp); --out writes
// summary.json.
int cmd_nkk(const std::string& file, const CommonOptions& o);

// The drawing figures (cmd_figure's kinds "knobs", "packings", "three_port"): the binary
// writes the geometry, configurations and contacts, scripts/plot.py draws them.
int figure_knobs(const CommonOptions& o, const Scene& sc, const std::string& name);
int figure_packings(const CommonOptions& o, const SceneText& t, const Scene& base,
                    const std::string& name);
int figure_three_port(const CommonOptions& o, const SceneText& t, const Scene& base,
                      const std::string& name);

// A registered measurement (measurements.hpp) as a single command, and as a sweep; `extra` is
// merged into summary.json (a figure's title and PNG name).
int run_measurement(const CommonOptions& o, const std::string& name,
                    const nlohmann::json& extra = nlohmann::json::object());
int run_measurement_sweep(const CommonOptions& o, const SweepOptions& w,
                          const nlohmann::json& extra);
// The first --set of a key that is not in the schema, as one line with the nearest keys, or ""
// when every key is one: a command-line mistake (exit 64), as a known key the command does not
// read is. A scene file's unknown key stays the scene's error (exit 2).
std::string unknown_set_error(const CommonOptions& o);

// The dotted scene keys one --set KEY=VALUE sets: KEY, or the leaves of an inline table
// ("gain={method=\"md\"}": gain.method); none when it is not KEY=VALUE.
std::vector<std::string> keys_set_by(const std::string& kv);
// The command line's error (one line, "" when none) for a --set of o.sets of a schema key that
// measurement `m` does not read: it would change nothing, so it is refused naming the keys `m`
// reads. A scene that does not parse with o.sets is refused first (SceneError, from the scene).
std::string unread_set_error(const MeasurementEntry& m, const CommonOptions& o,
                             const std::string& command);
// The error ("" when none) for an option (`flag value`, short for --set key=value) whose key a
// --set of `sets` sets too: which of the two should win is not the command line's to guess.
std::string option_set_conflict(const std::vector<std::string>& sets, const std::string& flag,
                                const std::string& value, const std::string& key);

SceneText read_scene_text(const CommonOptions& o);
Scene load_scene_or_builtin(const CommonOptions& o);

} // namespace grains
