#pragma once
// The breakdown every command ends with, as LAMMPS prints it: forces, neighbour lists,
// integration, sampling and analysis, output, other; seconds and percent of the wall time.
// The engine's parts come from the command clock's ledger, the apps' from its phases
// (phase_timer.hpp).
#include <cstddef>
#include <cstdio>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocols/command_local.hpp"
#include "protocols/phase_timer.hpp"
#include "timings.hpp"

namespace grains {

// What one rank of an MPI run spent on its share of the dealt units: the wall time from its first
// unit to its last, the engine's and the analysis' parts of it, and each unit's own seconds.
struct RankShare {
    double wall = 0.0, analysis = 0.0;
    Timings engine;
    long units = 0; // units it ran (each member of a team runs its team's)
    std::vector<std::pair<std::size_t, double>> unit_seconds; // (unit, seconds), once per unit
};

// Rank 0's record of every rank's shares (main thread only), one per command
// (CommandLocal<RankRecord>).
struct RankRecord {
    std::vector<RankShare> by_rank;   // summed over the dealt sets
    std::vector<long> units;          // units run, per rank
    std::vector<double> unit_seconds; // every unit's seconds, set after set, in unit order
};

// Rank 0 adds every rank's share of one dealt set (index = rank) to the command's record;
// shares of later sets add up.
void add_rank_shares(const std::vector<RankShare>& by_rank);

// {"wall_seconds", "work_seconds", "parallel_jobs", "sections": {name: {"seconds", "percent"}}}.
// Where parallel jobs ran, the sections add up to more than the wall time: percentages are then
// of their sum (work_seconds) and parallel_jobs is true. After dealt units on K > 1 ranks the
// sections count every rank's share, and "ranks" holds the count, each rank's share seconds,
// their sum and maximum (the critical path), the idle fraction 1 - sum / (K max), each rank's
// units and sections, and every unit's seconds in unit order. The wall time stays rank 0's.
nlohmann::json timing_json();
void print_timing(std::FILE* f);

} // namespace grains
