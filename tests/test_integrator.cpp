// The integrator's parts: groups of grains, the prescribed drive's free coordinate, and the
// timing breakdown it reports.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "grain_group.hpp"
#include "helpers.hpp"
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
    const Timings before = timing_ledger().total();
    // A stall between sampled steps (a shared machine) lengthens the loop but no part: the
    // coverage is taken as the best of three runs; the cap holds in every one.
    double best_coverage = 0.0;
    for (int attempt = 0; attempt < 3; ++attempt) {
        long sampled = 0;
        Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-2);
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
        EXPECT_GT(sim.list().builds(), 1u); // the grains moved far enough to rebuild
        EXPECT_DOUBLE_EQ(t.neighbour_lists, sim.list().build_seconds());
        // Estimated parts against the measured loop: never above it, and the loop's own
        // overhead (reductions, branches) is small.
        const double parts = t.forces + t.integration + t.sampling + t.neighbour_lists;
        EXPECT_LE(parts, t.loop * (1.0 + 1e-12));
        best_coverage = std::max(best_coverage, parts / t.loop);
    }
    EXPECT_GT(best_coverage, 0.3);
    // The simulations' totals reached the process ledger.
    const Timings after = timing_ledger().total();
    EXPECT_GE(after.steps - before.steps, 3 * 64 * 60);
}
