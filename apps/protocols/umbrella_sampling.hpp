#pragma once
// Umbrella sampling of one initial condition, as the paper describes it: N_c trajectories from
// independent hot starts (copy 0's is the cooling's initial condition: the same knobbed set,
// placement and melt) cool side by side; the first (in simulated time; ties: lowest copy) to
// lower N_kk / N by delta_n below the round's start value wins, the others are dropped, and the
// next round runs the winner on and N_c - 1 copies of its configuration with fresh Gaussian
// velocities at its temperature. The copies advance in lockstep segments in parallel, each
// detecting its own crossing as a watched condition of the event queue, so the winner does not
// depend on the thread count.
#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "model/snapshot.hpp"
#include "protocols/crystallize_run.hpp"
#include "protocols/scene.hpp"

namespace grains {

// Where an initial condition's selection stands after a round: what a checkpoint keeps to resume
// it (the winner's path so far, the rounds' winners, the configuration the next round starts
// from).
struct UmbrellaProgress {
    long round = 0, steps = 0, start_nkk = 0;
    double cooling_start = 0.0;
    std::vector<PathSample> path;
    std::vector<RoundWinner> winners;
    RestartPoint config;
};

// What the member that ran a round's continuing copy sends the others: the copy's rows, its
// steps, where it crossed and, when it won, the configuration it reached and whether its
// pressure had settled.
struct RoundShare {
    std::vector<PathSample> rows;
    long steps = 0, cross_step = 0;
    long selected_nkk = 0; // the selection measure's N_kk at the crossing
    bool won = false, settled = false;
    RestartPoint config;
};

// The processes that share the copies of one initial condition (default: this one alone): copy
// k runs on member k % size. The members agree on the round's winner and on the cold test by a
// minimum over (crossing step, copy index), and the member that has the winner sends its round.
// The transport (MPI, the message format) is the caller's: here only what is sent.
struct CopyTeam {
    int rank = 0, size = 1;
    std::function<std::pair<long, long>(std::pair<long, long>)> min; // over the members
    std::function<double(double value, int from)> share_time;
    std::function<RoundShare(const RoundShare& round, int from)> share_round;
};

struct UmbrellaHooks {
    // The state a checkpoint holds for this initial condition (null: start afresh).
    const UmbrellaProgress* resume = nullptr;
    // Called after every round that does not end the run, with the state to resume from.
    std::function<void(const UmbrellaProgress& state)> on_round; // called on member 0 only
    CopyTeam team;
};

// The result has the fields of run_cooling_ic's (path = copy 0's melt, then the winners' rounds:
// the liquid is the initial condition's, as in cooling) plus
// the rounds run and the winner of each. It is whole on the member that ran the last trajectory
// on (`*result_owner`, set when given): the caller sends it to the others.
CrystallizeRun run_umbrella_ic(const Scene& sc, const Snapshot& lattice, std::size_t ic,
                               const UmbrellaHooks& hooks = {}, int* result_owner = nullptr);

} // namespace grains
