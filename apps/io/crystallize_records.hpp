#pragma once
// A crystallisation's results as JSON, as the checkpoint and summary.json keep them: restart
// points and path samples with doubles as C99 hex floats (bit-exact through the text file), and
// one initial condition's whole result with its summary fields.
#include <string>

#include <nlohmann/json.hpp>

#include "ensemble_statistics.hpp"
#include "protocols/crystallize_run.hpp"
#include "protocols/umbrella_sampling.hpp"

namespace grains {

nlohmann::json restart_point_json(const RestartPoint& c);
RestartPoint restart_point_from_json(const nlohmann::json& j);

nlohmann::json sample_json(const PathSample& s);
PathSample sample_from_json(const nlohmann::json& j);
std::vector<PathSample> path_from_json(const nlohmann::json& path);

// A drawable snapshot: body x, y, theta, knobbed, sigma, knob geometry, box, kk pairs.
nlohmann::json snapshot_json(const MixtureSnapshot& s);

// The summary fields of a path (start_temperature, liquid_*, final_*), into `j`.
void summarise_path(const nlohmann::json& path, nlohmann::json& j);

// ic, dt, the summary fields, steps, cooling_time, stopped_by, path and (cooling) snapshots and
// the barostat, or (umbrella sampling) finished_by, rounds and winners.
nlohmann::json crystallize_run_json(const CrystallizeRun& r);

// An umbrella initial condition in progress (the checkpoint's entry) and back.
nlohmann::json umbrella_progress_json(const UmbrellaProgress& p);
UmbrellaProgress umbrella_progress_from_json(const nlohmann::json& j);

// What a team member sends the others after a round, and back (bit-exact).
nlohmann::json round_share_json(const RoundShare& s);
RoundShare round_share_from_json(const nlohmann::json& j);

// {"mean", "stderr"} over the initial conditions; "stderr" null where there is one.
nlohmann::json mean_error_json(const MeanError& m);
// "0.1945 +- 0.0012" with `digits` decimals, or the mean alone where the error is null (the
// caller says why, once).
std::string mean_error_text(const nlohmann::json& me, int digits);

} // namespace grains
