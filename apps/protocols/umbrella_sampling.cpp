#include "protocols/umbrella_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <tbb/parallel_for.h>

#include "events.hpp"
#include "protocols/cooling_run.hpp"
#include "protocols/inherent_structure.hpp"
#include "protocols/knobbed_mixture.hpp"
#include "protocols/melt.hpp"
#include "random_stream.hpp"

namespace grains {

namespace {

constexpr std::uint64_t kPurposeRespawn = 4;
using Selection = Scene::Crystallize::Selection;

struct Copy {
    std::optional<Simulation> sim; // optional: a Simulation has no empty state
    double time0 = 0.0;            // simulated time of the IC at this simulation's time 0
    long step0 = 0;                // step index at the round's start
    std::vector<PathSample> rows;
    bool crossed = false;
    long cross_step = 0;   // steps into the round
    long selected_nkk = 0; // the selection measure's N_kk at the crossing
    long below_since = -1; // persistent: the step the drop began (-1: not below)
    long next_quench = 0;  // inherent: the first step at which another quench may run
};

// Fresh Gaussian velocities at temperature T for copy `copy` of round `round`.
// Walls take momentum (fixed = false): the drawn total momentum is then kept.
RestartPoint respawned(const Scene& sc, const RestartPoint& c, std::size_t ic, long round,
                       std::size_t copy, double T, bool fixed) {
    StreamKey key;
    key.seed = static_cast<std::uint64_t>(sc.crystallize.seed);
    key.initial_condition = ic;
    key.round = static_cast<std::uint64_t>(round);
    key.copy = copy;
    key.purpose = kPurposeRespawn;
    RandomStream rng(key);
    std::vector<double> mass, inertia;
    for (const BodySpec& b : c.bodies) {
        mass.push_back(b.mass);
        inertia.push_back(b.geometry.n_knobs > 0 ? b.inertia : 0.0);
    }
    const ThermalVelocities v = thermal_velocities(rng, T, mass, inertia, true, fixed);
    RestartPoint out = c;
    for (std::size_t i = 0; i < out.bodies.size(); ++i) {
        out.bodies[i].vx = v.vx[i];
        out.bodies[i].vy = v.vy[i];
        out.bodies[i].omega = v.omega[i];
    }
    return out;
}

} // namespace

CrystallizeRun run_umbrella_ic(const Scene& sc, const Snapshot& lattice, std::size_t ic,
                               const UmbrellaHooks& hooks, int* result_owner) {
    const Scene::Crystallize& c = sc.crystallize;
    const double sigma = sc.lattice.sigma;
    const std::size_t n_copies = static_cast<std::size_t>(c.copies);
    const Mixture m = make_mixture(sc, lattice, ic, 0); // the knobbed set and site layout
    const double n = static_cast<double>(m.core.size());
    const long max_rounds = static_cast<long>(std::ceil(1.0 / c.delta_n - 1e-9));
    // A crossing: N_kk at most the start's less delta_n N (pair counts are integers).
    // Pair counts are integers: a crossing needs at least one pair fewer, however small delta_n.
    const double drop = std::max(c.delta_n * n - 1e-9, 0.5);
    // Copy k runs on team member k % size; what one member has, it sends to the others.
    const CopyTeam& team = hooks.team;
    auto owner = [&](std::size_t k) {
        return static_cast<int>(k % static_cast<std::size_t>(team.size));
    };
    auto mine = [&](std::size_t k) { return owner(k) == team.rank; };
    auto agree_min = [&](std::pair<long, long> v) { return team.size == 1 ? v : team.min(v); };
    // A configuration's N_kk in the selection's measure, outside a watched check (a round's
    // start, a held round's end): persistent drops are judged by the instantaneous count.
    auto measured_nkk = [&](const Simulation& s) {
        return c.selection == Selection::inherent
                   ? inherent_nkk(s, sc, lattice.box, m).nkk
                   : static_cast<long>(mixture_nkk(s.state(), m, sigma).n_kk);
    };
    std::size_t first_mine = 0; // a copy of this member's (for the time step all copies share)
    while (!mine(first_mine))
        ++first_mine;

    std::vector<PathSample> path;
    std::vector<RoundWinner> winners;
    RestartPoint config;
    long round = 0, steps = 0, start_nkk = 0;
    double t_cool = 0.0;
    std::vector<Copy> copies;
    if (hooks.resume) {
        const UmbrellaProgress& r = *hooks.resume;
        round = r.round;
        steps = r.steps;
        start_nkk = r.start_nkk;
        t_cool = r.cooling_start;
        path = r.path;
        winners = r.winners;
        config = r.config;
    } else {
        // Round 0: independent hot starts, melted in the ensemble, then damped.
        std::vector<Mixture> mix;
        for (std::size_t k = 0; k < n_copies; ++k)
            mix.push_back(make_mixture(sc, lattice, ic, k));
        const double dt =
            crystallize_dt(sc, make_body_state(lattice.box, sc.law.eps, mix[0].bodies));
        copies.resize(n_copies);
        tbb::parallel_for(std::size_t{0}, n_copies, [&](std::size_t k) {
            if (!mine(k))
                return;
            const RestartPoint s = start_point(sc, lattice.box, mix[k], dt);
            Copy& cp = copies[k];
            cp.sim = start_trajectory(sc, lattice.box, s, false);
            (void)melt(*cp.sim, sc, m, ic, k, cp.rows, false);
        });
        // Copy 0 melts as the cooling's initial condition does (the same placement, noise and
        // extensions), and the others for as long: the rounds' clocks assume one melt length.
        for (int extra = 0; c.constant_pressure && extra < kMeltExtraQuarters; ++extra) {
            const bool more =
                mine(0) && !melt_outcome_of(copies[0].rows, 0, c.melt_tolerance).stationary;
            if (agree_min({more ? 0 : 1, 0}).first == 1)
                break;
            tbb::parallel_for(std::size_t{0}, n_copies, [&](std::size_t k) {
                if (mine(k))
                    melt_more(*copies[k].sim, sc, m, copies[k].rows);
            });
        }
        tbb::parallel_for(std::size_t{0}, n_copies, [&](std::size_t k) {
            if (!mine(k))
                return;
            start_cooling(*copies[k].sim, sc);
            copies[k].step0 = copies[k].sim->step_index();
        });
        // The path's liquid is copy 0's melt, the initial condition's (a paired comparison
        // with cooling sees one liquid); the winner's own melt is dropped from it below.
        RoundShare liquid;
        if (mine(0))
            liquid.rows = copies[0].rows;
        if (team.size > 1)
            liquid = team.share_round(liquid, owner(0));
        path = liquid.rows;
        t_cool = mine(0) ? copies[0].sim->time() : 0.0;
        if (team.size > 1)
            t_cool = team.share_time(t_cool, owner(0));
    }

    std::string stopped_by;
    Copy* last = nullptr; // the trajectory the path follows (on the member that runs it)
    int last_owner = -1;
    while (stopped_by.empty()) {
        if (round > 0 && config.time - t_cool >= c.max_time * (1.0 - 1e-12)) {
            stopped_by = "budget (crystallize.max_time)"; // every round counts against it
            break;
        }
        if (round > 0) { // the winner and N_c - 1 respawned copies
            copies.clear();
            copies.resize(n_copies);
            const double T = path.back().temperature;
            tbb::parallel_for(std::size_t{0}, n_copies, [&](std::size_t k) {
                if (!mine(k))
                    return;
                const RestartPoint s =
                    k == 0 ? config
                           : respawned(sc, config, ic, round, k, T, momentum_fixed(lattice.box));
                copies[k].sim = start_trajectory(sc, lattice.box, s, true);
                copies[k].time0 = config.time;
            });
        }
        // Each copy's round start value (round 0: its own liquid, in the selection's measure;
        // later: the winner's).
        std::vector<long> start(n_copies);
        tbb::parallel_for(std::size_t{0}, n_copies, [&](std::size_t k) {
            if (mine(k))
                start[k] = round > 0 ? start_nkk : measured_nkk(*copies[k].sim);
        });
        const double dt = copies[first_mine].sim->dt();
        const long persist_steps = static_cast<long>(std::ceil(c.persist_time / dt));
        const long every = c.watch_every;
        const long segment = (c.sample_every + every - 1) / every * every;
        const long budget = static_cast<long>(std::ceil(c.round_time / dt));
        long done = 0;
        std::size_t winner = n_copies;
        while (done < budget) {
            const long piece = std::min(segment, budget - done);
            tbb::parallel_for(std::size_t{0}, n_copies, [&](std::size_t k) {
                if (!mine(k))
                    return;
                Copy& cp = copies[k];
                EventQueue q;
                q.schedule({cp.sim->step_index() + piece, EventKind::stop, 0, nullptr});
                Watchers w;
                w.condition_every = every;
                w.condition = [&](Simulation& s) {
                    const long nkk = static_cast<long>(mixture_nkk(s.state(), m, sigma).n_kk);
                    const auto low = [&](long v) {
                        return static_cast<double>(v) <= static_cast<double>(start[k]) - drop;
                    };
                    const long now = s.step_index();
                    switch (c.selection) {
                    case Selection::instantaneous:
                        break;
                    case Selection::persistent: // held at every check since it began
                        if (!low(nkk)) {
                            cp.below_since = -1;
                            return false;
                        }
                        if (cp.below_since < 0)
                            cp.below_since = now;
                        if (now - cp.below_since < persist_steps)
                            return false;
                        break;
                    case Selection::inherent: { // a quench on a copy, where N_kk dropped
                        if (!low(nkk) || now < cp.next_quench)
                            return false;
                        cp.next_quench = now + c.sample_every;
                        const long q = inherent_nkk(s, sc, lattice.box, m).nkk;
                        if (low(q))
                            cp.selected_nkk = q;
                        return low(q);
                    }
                    }
                    cp.selected_nkk = nkk;
                    return low(nkk);
                };
                const RunReport r = run_events(*cp.sim, q, w);
                cp.crossed = r.condition_met;
                cp.cross_step = cp.sim->step_index() - cp.step0;
                cp.rows.push_back(
                    sample_of(*cp.sim, m, sigma, cp.time0 + cp.sim->time(), 1, round));
            });
            done += piece;
            // The first crossing in steps, ties to the lowest copy, over the whole team.
            std::pair<long, long> best = {std::numeric_limits<long>::max(),
                                          static_cast<long>(n_copies)};
            for (std::size_t k = 0; k < n_copies; ++k)
                if (mine(k) && copies[k].crossed && copies[k].cross_step < best.first)
                    best = {copies[k].cross_step, static_cast<long>(k)};
            winner = static_cast<std::size_t>(agree_min(best).second);
            if (winner < n_copies)
                break;
            bool all_cold = true;
            for (std::size_t k = 0; k < n_copies; ++k)
                if (mine(k))
                    all_cold = all_cold && copies[k].rows.back().temperature < c.stop_temperature &&
                               pressure_settled(sc, *copies[k].sim);
            all_cold = agree_min({all_cold ? 1 : 0, 0}).first == 1;
            if (all_cold) {
                stopped_by = c.constant_pressure ? "temperature and pressure" : "temperature";
                break;
            }
        }
        bool held = false;
        if (winner == n_copies && stopped_by.empty() && !c.select_until_cold)
            stopped_by = "no crossing within crystallize.round_time";
        if (winner == n_copies && c.select_until_cold) {
            // Selection goes on through compaction: the copy lowest in the selection's measure
            // at the round's end (ties: the lowest copy) carries on, and the next round starts
            // from the lower of its value and this round's start; when every copy is cold, the
            // lowest is the path's end.
            std::vector<long> end_nkk(n_copies, 0);
            tbb::parallel_for(std::size_t{0}, n_copies, [&](std::size_t k) {
                if (mine(k))
                    end_nkk[k] = measured_nkk(*copies[k].sim);
            });
            std::pair<long, long> low = {std::numeric_limits<long>::max(),
                                         static_cast<long>(n_copies)};
            for (std::size_t k = 0; k < n_copies; ++k)
                if (mine(k) && end_nkk[k] < low.first)
                    low = {end_nkk[k], static_cast<long>(k)};
            winner = static_cast<std::size_t>(agree_min(low).second);
            if (mine(winner))
                copies[winner].selected_nkk = std::min(end_nkk[winner], start[winner]);
            held = true;
        }
        // The path goes on with the winner (no winner: the continuing trajectory, copy 0); its
        // member sends the round's rows, steps and restart point to the others.
        const std::size_t go_on = winner < n_copies ? winner : 0;
        last_owner = owner(go_on);
        RoundShare sent;
        if (mine(go_on)) {
            Copy& w = copies[go_on];
            last = &w;
            sent.rows = w.rows;
            sent.steps = w.sim->step_index() - w.step0;
            sent.cross_step = w.cross_step;
            sent.selected_nkk = w.selected_nkk;
            if (winner < n_copies) {
                double bm = 0.0, bd = -1.0;
                resolved_barostat(*w.sim, bm, bd);
                sent.won = true;
                sent.config = restart_point_of(*w.sim, m, w.rows.back().time, bm, bd);
                sent.settled = pressure_settled(sc, *w.sim);
            }
        }
        if (team.size > 1)
            sent = team.share_round(sent, last_owner);
        // Round 0's rows begin with the copy's melt: the path has copy 0's already.
        auto from = sent.rows.begin();
        while (round == 0 && from != sent.rows.end() && from->phase == 0)
            ++from;
        path.insert(path.end(), from, sent.rows.end());
        steps += sent.steps;
        if (winner == n_copies)
            break;
        const PathSample at = sent.rows.back();
        winners.push_back({round, winner, sent.cross_step, at.time, at.temperature, at.nkk,
                           sent.selected_nkk, held});
        config = sent.config;
        start_nkk = sent.selected_nkk;
        ++round;
        if (start_nkk == 0)
            stopped_by = "N_kk = 0";
        else if (round >= max_rounds)
            stopped_by = "rounds (ceil(1 / delta_n))";
        else if (at.temperature < c.stop_temperature && sent.settled)
            stopped_by = c.constant_pressure ? "temperature and pressure" : "temperature";
        else if (hooks.on_round && team.rank == 0)
            hooks.on_round({round, steps, start_nkk, t_cool, path, winners, config});
    }
    // Selection is over but the trajectory is not cold (no crossing within a round, N_kk = 0, or
    // every round done): it cools on as conventional cooling does, so every IC ends cold.
    std::string finished_by = stopped_by;
    if (stopped_by.rfind("temperature", 0) != 0 && last) {
        finished_by = "budget";
        Simulation& s = *last->sim;
        const double dt = s.dt();
        while (last->time0 + s.time() - t_cool < c.max_time * (1.0 - 1e-12)) {
            const double left_time = c.max_time - (last->time0 + s.time() - t_cool);
            const long left = static_cast<long>(std::ceil(left_time / dt));
            const long before = s.step_index();
            s.advance(std::max(1L, std::min(c.sample_every, left)));
            steps += s.step_index() - before;
            const PathSample p = sample_of(s, m, sigma, last->time0 + s.time(), 1, round);
            path.push_back(p);
            if (p.temperature < c.stop_temperature && pressure_settled(sc, s)) {
                finished_by = c.constant_pressure ? "temperature and pressure" : "temperature";
                break;
            }
        }
    }
    CrystallizeRun r;
    r.ic = ic;
    // A resumed entry already past its budget ran no copy: its step is the restart point's.
    r.dt = copies.empty() ? config.dt : copies[first_mine].sim->dt();
    r.steps = steps;
    r.cooling_time = path.back().time - t_cool;
    r.stopped_by = stopped_by;   // why selection ended
    r.finished_by = finished_by; // why the cooling that followed ended
    r.umbrella = true;
    // The path's melt (copy 0's), judged from the path itself: the same on every member and
    // after a resume.
    r.melt = melt_outcome_of(path, 0, c.melt_tolerance);
    r.rounds = round;
    r.winners = std::move(winners);
    r.path = std::move(path);
    // The member that ran the last trajectory on has the whole result.
    if (result_owner)
        *result_owner = last_owner < 0 ? 0 : last_owner;
    return r;
}

} // namespace grains
