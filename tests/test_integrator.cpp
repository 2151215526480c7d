// The integrator's parts: groups of grains, the prescribed drive's free coordinate, and the
// timing breakdown it reports.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "grain_group.hpp"
#include "helpers.hpp"
#include "model/lattice.hpp"
#include "simulation.hpp"

using grains::test::same_bits;

using namespace grains;

TEST(GrainGroup, AllButOneLeavesOutExactlyThatGrain) {
    const GrainGroup g = GrainGroup::all_but(10, 4);
    for (std::size_t i = 0; i < 10; ++i)
        EXPECT_EQ(g.contains(i), i != 4) << i;
    EXPECT_EQ(GrainGroup::all_but(10, 0).ranges.size(), 1u);
    EXPECT_EQ(GrainGroup::all_but(10, 9).ranges.size(), 1u);
    std::size_t seen = 0;
    g.for_ranges_in(2, 7, [&](std::size_t b, std::size_t e) { seen += e - b; });
    EXPECT_EQ(seen, 4u); // 2, 3, 5, 6
    EXPECT_THROW(GrainGroup::all_but(3, 3), std::invalid_argument);
}

TEST(Drive, FreeYOfTheDrivenGrainFollowsTheSameVerletAsUndriven) {
    // One grain pressed into the bottom wall: with a zero-amplitude drive of x and y free, its y
    // must move exactly as without the drive (x does not couple to y for a lone grain).
    for (double b : {0.0, 0.3}) {
        auto run = [&](bool driven) {
            Snapshot s = test::one_grain_between_walls(0.45);
            Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-2);
            sim.set_damping(b);
            if (driven)
                sim.start_drive(Drive{0, 0.0, 3.0, 0.0, false});
            std::vector<double> ys;
            for (int k = 0; k < 50; ++k) {
                sim.advance(7);
                ys.push_back(sim.state().uy[0]);
                ys.push_back(sim.state().vy[0]);
            }
            return ys;
        };
        const auto a = run(false), d = run(true);
        EXPECT_TRUE(same_bits(a, d)) << "b = " << b;
        EXPECT_GT(std::abs(a[0] - a[40]), 1e-3); // it did move
    }
}

TEST(Timings, PartsAddUpToTheMeasuredLoop) {
    const Snapshot s = test::random_packing(400, 25.0, 25.0, false, 3); // a dense gas
    TimingLedger ledger; // a command's: every simulation given it adds its totals
    // A stall between sampled steps (a shared machine) lengthens the loop but no part: the
    // coverage is taken as the best of three runs; the cap holds in every one.
    double best_coverage = 0.0;
    for (int attempt = 0; attempt < 3; ++attempt) {
        long sampled = 0;
        Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-2, 1, 0.3, &ledger);
        for (std::size_t i = 0; i < s.size(); ++i)
            sim.state().vx[i] = 0.5 * std::sin(1.7 * i);
        sim.set_sampler(5, [&](Simulation&) { ++sampled; });
        sim.advance(64 * 60);
        const Timings t = sim.timings();
        EXPECT_EQ(sampled, 64 * 60 / 5);
        EXPECT_EQ(t.steps, 64 * 60);
        EXPECT_GT(t.forces, 0.0);
        EXPECT_GT(t.integration, 0.0);
        EXPECT_GT(t.sampling, 0.0);
        EXPECT_GT(sim.forces().list().builds(), 1u); // the grains moved far enough to rebuild
        EXPECT_DOUBLE_EQ(t.neighbour_lists, sim.forces().list().build_seconds());
        // Estimated parts against the measured loop: never above it, and the loop's own
        // overhead (reductions, branches) is small.
        const double parts = t.forces + t.integration + t.sampling + t.neighbour_lists;
        EXPECT_LE(parts, t.loop * (1.0 + 1e-12));
        best_coverage = std::max(best_coverage, parts / t.loop);
    }
    EXPECT_GT(best_coverage, 0.3);
    // The simulations' totals reached the ledger given them, and one not given it adds nothing.
    EXPECT_EQ(ledger.total().steps, 3 * 64 * 60);
    {
        Simulation other(State::from_snapshot(s), LinearSpring{}, 1e-2);
        other.advance(10);
        Simulation moved = std::move(other); // a move hands the (absent) ledger on
        moved.advance(10);
    }
    {
        Simulation first(State::from_snapshot(s), LinearSpring{}, 1e-2, 1, 0.3, &ledger);
        first.advance(10);
        Simulation second = std::move(first); // reports once, from where the first left off
        second.advance(10);
    }
    EXPECT_EQ(ledger.total().steps, 3 * 64 * 60 + 20);
}

TEST(DisplacementBound, ListRebuiltAtTheStepsThatMeasuringEveryStepGives) {
    // A long run drifts most steps by the bound alone (no read of the build positions); one
    // step at a time measures every step. The list must be rebuilt at the same steps, so the
    // bits agree, on 1 and 2 threads: a warm crystal, and a squeezed one released from rest.
    // (Debug builds also check every proven step against a measurement.)
    LatticeSpec l{80, 64, 1.0, false};
    const Snapshot lattice = hexagonal_lattice(l);
    for (const bool squeezed : {false, true}) {
        Snapshot s = lattice;
        for (std::size_t i = 0; i < s.size(); ++i) {
            s.diameter[i] *= squeezed ? 1.05 : 1.01;
            if (squeezed)
                s.ux.push_back(0.15 * std::sin(3.1 * i)), s.uy.push_back(0.15 * std::cos(1.3 * i));
        }
        for (const int threads : {1, 2}) {
            std::vector<std::size_t> builds;
            auto run = [&](bool one_by_one, Integrator::DriftChecks& checks) {
                Simulation sim(State::from_snapshot(s), LinearSpring{}, 0.01, threads);
                SimulationTestAccess::set_parallel_min(sim, 256);
                sim.use_absolute_positions();
                for (std::size_t i = 0; i < s.size() && !squeezed; ++i) {
                    sim.state().vx[i] = 0.3 * std::sin(1.7 * i);
                    sim.state().vy[i] = 0.3 * std::cos(2.3 * i);
                }
                if (one_by_one)
                    for (int k = 0; k < 400; ++k) {
                        sim.advance(1);
                        builds.push_back(sim.forces().list().builds());
                    }
                else
                    for (int k = 0; k < 4; ++k) {
                        sim.advance(100);
                        EXPECT_EQ(sim.forces().list().builds(), builds.at(100 * k + 99)) << k;
                    }
                checks = sim.report().drift_checks;
                return sim.state();
            };
            Integrator::DriftChecks stepped, long_run;
            const State b = run(true, stepped), a = run(false, long_run);
            const std::string where = std::string(squeezed ? "squeezed" : "warm") + ", threads " +
                                      std::to_string(threads);
            EXPECT_TRUE(same_bits(a.ux, b.ux) && same_bits(a.uy, b.uy)) << where;
            EXPECT_TRUE(same_bits(a.vx, b.vx) && same_bits(a.vy, b.vy)) << where;
            EXPECT_GT(builds.back(), 5u) << where << ": the list must be rebuilt often";
            EXPECT_EQ(stepped.bounded + stepped.measured + stepped.remeasured, 0) << where;
            EXPECT_GT(long_run.bounded, 200) << where << ": most drifts by the bound alone";
            EXPECT_EQ(long_run.remeasured, 0) << where << ": no speed grows by 25% in a step";
        }
    }
}

TEST(DisplacementBound, SpeedThatOutgrowsTheGuessIsMeasured) {
    // Two grains released from a deep overlap: each step's speed is well above the last, so
    // the bound after a drift can reach half the skin where the guess from the last speed said
    // it would not. That step measures, and the run still matches one step at a time.
    Snapshot s;
    s.box = Box{10.0, 10.0, true, true};
    s.x = {4.0, 4.1};
    s.y = {5.0, 5.0};
    s.diameter = {1.0, 1.0};
    s.mass = {1.0, 1.0};
    auto run = [&](bool one_by_one, Integrator::DriftChecks& checks) {
        Simulation sim(State::from_snapshot(s), LinearSpring{}, 0.15);
        sim.use_absolute_positions();
        if (one_by_one)
            for (int k = 0; k < 40; ++k)
                sim.advance(1);
        else
            sim.advance(40);
        checks = sim.report().drift_checks;
        return std::pair{sim.state(), sim.forces().list().builds()};
    };
    Integrator::DriftChecks stepped, long_run;
    const auto b = run(true, stepped), a = run(false, long_run);
    EXPECT_TRUE(same_bits(a.first.ux, b.first.ux) && same_bits(a.first.vx, b.first.vx));
    EXPECT_EQ(a.second, b.second);
    EXPECT_GT(a.second, 2u);
    EXPECT_GT(long_run.remeasured, 0);
    EXPECT_GT(long_run.bounded, 0);
}

TEST(Damping, FollowsMassesChangedBetweenRuns) {
    // Two free grains, masses 1 and 3, damped; then both given mass 2.5 (one mass: the kick in
    // the force pass reads no masses). Each run's decay must be exp(-b t / m) with that run's
    // masses, on both the fused and the step-by-step path.
    Snapshot s;
    s.box = Box{20.0, 20.0, true, true};
    s.x = {5.0, 15.0};
    s.y = {5.0, 15.0};
    s.diameter = {1.0, 1.0};
    s.mass = {1.0, 3.0};
    const double b = 0.3, dt = 1e-2;
    for (const bool one_by_one : {false, true}) {
        Simulation sim(State::from_snapshot(s), LinearSpring{}, dt);
        sim.set_damping(b);
        sim.state().vx = {1.0, 1.0};
        auto advance = [&](int n) {
            for (int k = 0; k < (one_by_one ? n : 1); ++k)
                sim.advance(one_by_one ? 1 : n);
        };
        advance(100);
        sim.state().inv_mass = {0.4, 0.4};
        advance(100);
        for (std::size_t i = 0; i < 2; ++i) {
            const double expect = std::exp(-b * 100 * dt * (i == 0 ? 1.0 : 1.0 / 3.0)) *
                                  std::exp(-b * 100 * dt * 0.4);
            EXPECT_NEAR(sim.state().vx[i], expect, 1e-12) << i << one_by_one;
        }
    }
}
