#pragma once
// Placements of n knobbed grains on the sites of a packing with a prescribed N_kk (knobbed pairs
// whose Voronoi cells share an edge), drawn exactly uniformly among all placements with that
// N_kk. Where the n-subsets of the sites can be enumerated (at most 63 sites and
// KnobPlacementOptions::enumerate_limit subsets: the N = 30 device's 14.3 million), one pass
// counts every level set and a second picks uniform ranks in it; elsewhere uniform n-subsets are
// drawn and kept when they have the N_kk (rejection), within a budget of draws. Either way each
// placement is an independent uniform draw (repeats possible where a level set is small), and
// the result is deterministic for a seed.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "model/snapshot.hpp"

namespace grains {

struct KnobPlacementOptions {
    enum class Method { automatic, enumerate, reject };
    std::size_t n_knobbed = 0;
    std::size_t count = 50; // placements returned per target
    std::uint64_t seed = 1; // the seed of target t's draws is seed * 1000003 + t
    Method method = Method::automatic;
    double enumerate_limit = 5e7;          // subsets an enumeration may visit
    std::uint64_t draw_budget = 100000000; // uniform draws rejection may make per target
};

struct KnobPlacements {
    std::size_t target_nkk = 0;
    std::vector<std::vector<bool>> placements; // count of them, each with n_knobbed true
    std::size_t distinct = 0;                  // how many of them differ (small sets repeat)
    std::uint64_t level_size = 0;              // placements with the target (enumeration; else 0)
    std::uint64_t draws = 0;                   // uniform draws made (rejection; else 0)
    std::string method;                        // "enumeration" or "rejection"
    std::string unreachable;                   // non-empty: no placement has the target (why)
};

// One entry per target, in order. Throws std::invalid_argument for n_knobbed > N; a target no
// placement reaches (or that rejection did not reach within its budget) is reported in the
// entry's `unreachable`, naming the N_kk values that are reached.
std::vector<KnobPlacements> sample_knob_placements(const Snapshot& s, const KnobPlacementOptions& o,
                                                   const std::vector<std::size_t>& targets);

// One target; std::runtime_error when it is unreachable.
KnobPlacements sample_knob_placements(const Snapshot& s, const KnobPlacementOptions& o,
                                      std::size_t target_nkk);

// How many placements of n_knobbed grains have each N_kk (index), by enumeration (std::invalid_
// argument beyond 63 sites).
std::vector<std::uint64_t> placement_counts(const Snapshot& s, std::size_t n_knobbed);

// N_kk of a placement on s's Voronoi graph (the same count voronoi_nkk gives).
std::size_t placement_nkk(const Snapshot& s, const std::vector<bool>& knobbed);

} // namespace grains
