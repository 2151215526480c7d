#pragma once
// One initial condition of conventional cooling: the mixture melted in the scene's ensemble
// (no damping), then damped on translation and rotation until the stop temperature or the
// time budget, N_kk / N, T and the area sampled along the way.
#include <cstddef>

#include <nlohmann/json.hpp>

#include "model/snapshot.hpp"
#include "scene.hpp"

namespace grains {

// The initial condition's result: liquid and final values, why it stopped, the path (samples as
// sample_json) and, when crystallize.snapshot_nkk asks for any, drawable snapshots: per N_kk
// seen while cooling, the coldest configuration with it.
nlohmann::json run_cooling_ic(const Scene& sc, const Snapshot& lattice, std::size_t ic);

// The liquid's and the end's values from a path of samples (phase 0 = melt), into `j`.
void summarise_path(const nlohmann::json& path, nlohmann::json& j);

} // namespace grains
