#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene.hpp"

namespace grains {

struct CommonOptions {
    std::string scene;             // empty and not given: the built-in device
    bool scene_given = false;      // a SCENE argument was on the command line (even "")
    std::vector<std::string> sets; // --set key=value
    std::string out;               // --out DIR (empty: write nothing)
    bool out_given = false;        // --out was on the command line (so "" is refused)
    int threads = 1;
};

// Every command's first step: refuses an unusable --out (empty, a file, not writable) before
// any work, naming the path (OutputError, exit status 4).
void check_output(const CommonOptions& o);

// The scene's TOML text and the name errors use for it (the built-in device when none given).
struct SceneText {
    std::string text, source;
};
struct SweepOptions {
    std::string over;   // dotted scene key
    std::string values; // "1,2,3" or "a:b:n[:log]"
    std::string measure = "spectrum";
};

int cmd_info(const CommonOptions& o);
int cmd_run(const CommonOptions& o);
int cmd_spectrum(const CommonOptions& o);
int cmd_sweep(const CommonOptions& o, const SweepOptions& w);
int cmd_vacf(const CommonOptions& o);
int cmd_gain(const CommonOptions& o, const std::string& method);
int cmd_switch(const CommonOptions& o);
int cmd_convergence(const CommonOptions& o);
int cmd_figure(const CommonOptions& o, const std::string& name);

// Shared cores of the commands above; `extra` is merged into summary.json (title, png name).
int sweep_spectra(const CommonOptions& o, const SweepOptions& w, const nlohmann::json& extra);
// One switching experiment (both directions for a step); fills the windowed F1 rows.
nlohmann::json switch_experiment(const SceneText& t, const std::vector<std::string>& sets,
                                 int threads, std::vector<std::vector<double>>& rows,
                                 bool progress);
int sweep_switch(const CommonOptions& o, const SweepOptions& w, const nlohmann::json& extra);
int sweep_gains(const CommonOptions& o, const SweepOptions& w, const nlohmann::json& extra);
int vacf_sweep(const CommonOptions& o, const nlohmann::json& extra);

SceneText read_scene_text(const CommonOptions& o);
Scene load_scene_or_builtin(const CommonOptions& o);
// The packing block every command prints first (from describe()'s JSON).
void print_packing(const nlohmann::json& j);

} // namespace grains
