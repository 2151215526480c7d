#pragma once
// One initial condition of conventional cooling: the mixture melted in the scene's ensemble
// (no damping), then damped on translation and rotation until the stop temperature or the
// time budget, N_kk / N, T and the area sampled along the way (the melt: protocols/melt.hpp).
#include <cstddef>

#include "model/snapshot.hpp"
#include "protocols/crystallize_run.hpp"
#include "protocols/scene.hpp"

namespace grains {

// The initial condition's result: the path, why it stopped and, when crystallize.snapshot_nkk
// asks for any, drawable snapshots: per N_kk seen while cooling, the coldest configuration with
// it. `observe` sees every sample, melt and cooling, with the simulation as sampled.
CrystallizeRun run_cooling_ic(const Scene& sc, const Snapshot& lattice, std::size_t ic,
                              const SampleObserver& observe = {});

} // namespace grains
