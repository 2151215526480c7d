#pragma once
// Umbrella sampling of one initial condition, as the paper describes it: N_c trajectories from
// independent hot starts cool side by side; the first (in simulated time; ties: lowest copy) to
// lower N_kk / N by delta_n below the round's start value wins, the others are dropped, and the
// next round runs the winner on and N_c - 1 copies of its configuration with fresh Gaussian
// velocities at its temperature. The copies advance in lockstep segments in parallel, each
// detecting its own crossing as a watched condition of the event queue, so the winner does not
// depend on the thread count.
#include <cstddef>
#include <functional>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "model/snapshot.hpp"
#include "scene.hpp"

namespace grains {

// The processes that share the copies of one initial condition (default: this one alone): copy
// k runs on member k % size. The members agree on the round's winner and on the cold test by a
// minimum over (crossing step, copy index), and the member that has the winner sends its round.
struct CopyTeam {
    int rank = 0, size = 1;
    std::function<std::pair<long, long>(std::pair<long, long>)> min; // over the members
    std::function<std::string(const std::string& bytes, int from)> broadcast;
};

// Set once by the command line (grains crystallize --ranks-per-ic): how many MPI ranks share the
// copies of one initial condition (1: whole initial conditions are dealt to ranks).
void set_ranks_per_initial_condition(int n);
int ranks_per_initial_condition();

struct UmbrellaHooks {
    // The state a checkpoint holds for this initial condition (null: start afresh).
    const nlohmann::json* resume = nullptr;
    // Called after every round that does not end the run, with the state to resume from.
    std::function<void(const nlohmann::json& state)> on_round; // called on member 0 only
    CopyTeam team;
};

// The result has the fields of run_cooling_ic's (path = the winner's path, round by round) plus
// the rounds run and the winner of each; every member of the team returns it.
nlohmann::json run_umbrella_ic(const Scene& sc, const Snapshot& lattice, std::size_t ic,
                               const UmbrellaHooks& hooks = {});

} // namespace grains
