#pragma once
// Placements of n knobbed grains on the sites of a packing with a prescribed N_kk (knobbed pairs
// whose Voronoi cells share an edge). A Markov chain of swaps (a knobbed grain with a plain one)
// first walks to the target, accepting swaps that do not move N_kk away from it, then samples:
// a swap is accepted only if N_kk stays at the target, so the chain is uniform over the
// placements with that N_kk that swaps connect. Deterministic for a seed.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "model/snapshot.hpp"

namespace grains {

struct KnobPlacementOptions {
    std::size_t n_knobbed = 0;
    std::size_t target_nkk = 0;
    std::size_t count = 50; // placements returned
    std::uint64_t seed = 1;
    std::size_t swaps_between = 60;     // proposals between two returned placements
    std::size_t search_budget = 200000; // proposals allowed to reach the target
};

struct KnobPlacements {
    std::vector<std::vector<bool>> placements; // count of them, each with n_knobbed true
    std::size_t distinct = 0;                  // how many of them differ (small sets repeat)
};

// Throws std::invalid_argument for n_knobbed > N and std::runtime_error, naming the closest N_kk
// reached, when the target is not reached within the budget.
KnobPlacements sample_knob_placements(const Snapshot& s, const KnobPlacementOptions& o);

// N_kk of a placement on s's Voronoi graph (the same count voronoi_nkk gives).
std::size_t placement_nkk(const Snapshot& s, const std::vector<bool>& knobbed);

} // namespace grains
