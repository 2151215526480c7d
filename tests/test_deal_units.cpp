// Dealing units to ranks by their estimated cost: every unit once, the same dealing every time,
// round robin for equal costs, and loads within Graham's bound of the best dealing (brute force).
// And the sweep's estimate: proportional to the run length and the grains, equal otherwise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/scene_file.hpp"
#include "measurements/sweep.hpp"
#include "parallel/deal_units.hpp"
#include "protocols/scene.hpp"

namespace grains {
namespace {

double makespan(const std::vector<double>& costs, const std::vector<int>& owner, int teams) {
    std::vector<double> load(static_cast<std::size_t>(teams), 0.0);
    for (std::size_t u = 0; u < costs.size(); ++u)
        load[static_cast<std::size_t>(owner[u])] += costs[u];
    return *std::max_element(load.begin(), load.end());
}

// The smallest makespan over every assignment of the units to the teams.
double best_makespan(const std::vector<double>& costs, int teams) {
    std::vector<int> owner(costs.size(), 0);
    double best = makespan(costs, owner, teams);
    for (;;) {
        std::size_t i = 0;
        while (i < owner.size() && ++owner[i] == teams)
            owner[i++] = 0;
        if (i == owner.size())
            return best;
        best = std::min(best, makespan(costs, owner, teams));
    }
}

TEST(DealUnits, EqualCostsAreRoundRobin) {
    for (int teams : {1, 2, 3, 5}) {
        const std::vector<int> owner = deal_by_cost(std::vector<double>(11, 2.5), teams);
        ASSERT_EQ(owner.size(), 11u);
        for (std::size_t u = 0; u < owner.size(); ++u)
            EXPECT_EQ(owner[u], static_cast<int>(u % static_cast<std::size_t>(teams)));
    }
}

TEST(DealUnits, KnownListLongestFirstOntoTheLeastLoaded) {
    // By hand, (cost -> team, loads after): 9 -> 0 (9 0 0), 7 -> 1 (9 7 0), 6 -> 2 (9 7 6),
    // 5 -> 2 (9 7 11), 4 -> 1 (9 11 11), 2 -> 0 (11 11 11), 1 -> 0, the lowest of equals.
    const std::vector<double> costs = {2, 9, 4, 7, 1, 6, 5};
    const std::vector<int> owner = deal_by_cost(costs, 3);
    EXPECT_EQ(owner, (std::vector<int>{0, 0, 1, 1, 0, 2, 2}));
    EXPECT_EQ(makespan(costs, owner, 3), 12.0);
    EXPECT_EQ(best_makespan(costs, 3), 12.0);
    // Round robin puts 2 + 7 + 5 = 14 on team 0.
    std::vector<int> rr(costs.size());
    for (std::size_t u = 0; u < rr.size(); ++u)
        rr[u] = static_cast<int>(u % 3);
    EXPECT_EQ(makespan(costs, rr, 3), 14.0);
}

TEST(DealUnits, EveryUnitOnceDeterministicAndWithinGrahamsBound) {
    std::uint64_t x = 88172645463325252ull; // xorshift: fixed lists of uneven costs
    auto next = [&] {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        return static_cast<double>(x % 1000) / 10.0;
    };
    for (int trial = 0; trial < 40; ++trial) {
        const int teams = 2 + trial % 3;
        std::vector<double> costs(static_cast<std::size_t>(5 + trial % 5));
        for (double& c : costs)
            c = next();
        const std::vector<int> owner = deal_by_cost(costs, teams);
        ASSERT_EQ(owner.size(), costs.size());
        std::size_t dealt = 0;
        for (int t = 0; t < teams; ++t)
            dealt += units_of(owner, t).size();
        EXPECT_EQ(dealt, costs.size()); // every unit on exactly one team
        for (int o : owner)
            EXPECT_TRUE(o >= 0 && o < teams);
        EXPECT_EQ(deal_by_cost(costs, teams), owner);
        // Longest processing time first: at most (4/3 - 1/(3 teams)) of the best.
        const double bound = (4.0 / 3.0 - 1.0 / (3.0 * teams)) * best_makespan(costs, teams);
        EXPECT_LE(makespan(costs, owner, teams), bound * (1 + 1e-12)) << "trial " << trial;
    }
}

TEST(DealUnits, UnitsOfAreInIncreasingOrder) {
    EXPECT_EQ(units_of({1, 0, 1, 1, 0}, 1), (std::vector<std::size_t>{0, 2, 3}));
    EXPECT_TRUE(units_of({0, 0}, 1).empty());
}

TEST(DealUnits, RefusesBadInput) {
    EXPECT_THROW(deal_by_cost({1.0}, 0), std::invalid_argument);
    EXPECT_THROW(deal_by_cost({1.0, -1.0}, 2), std::invalid_argument);
    EXPECT_THROW(deal_by_cost({1.0, std::numeric_limits<double>::infinity()}, 2),
                 std::invalid_argument);
    EXPECT_TRUE(deal_by_cost({}, 3).empty());
}

TEST(DealUnits, SweepPointCostFollowsRunLengthAndGrains) {
    const std::string text = builtin_device_scene();
    auto cost = [&](const std::string& key, double v, std::vector<std::string> sets = {}) {
        std::ostringstream o;
        o.precision(17);
        o << key << "=" << v;
        sets.push_back(o.str());
        return estimated_point_cost(parse_scene(text, "device", sets), key, v);
    };
    EXPECT_DOUBLE_EQ(cost("gain.periods", 200), 2 * cost("gain.periods", 100));
    EXPECT_DOUBLE_EQ(cost("dynamics.dt", 0.01), 2 * cost("dynamics.dt", 0.02));
    EXPECT_EQ(cost("pressure.target", 0.05), cost("pressure.target", 0.15));
    const Scene base = parse_scene(text, "device");
    const double sites = static_cast<double>(base.lattice.nx) * base.lattice.ny +
                         static_cast<double>(base.knobs.count) * base.knobs.n;
    EXPECT_DOUBLE_EQ(cost("gain.periods", 100), 100 * sites);
    // A crystallisation: the melt and the cooling of the heaviest grain to stop_temperature
    // (kinetic energy ~ exp(-2 b t / m)), within max_time, per initial condition.
    const Scene::Crystallize& c = base.crystallize;
    const double m = base.masses.m_small * base.masses.ratio;
    const auto closed_form = [&](double b) {
        const double cool = m / (2 * b) * std::log(c.start_temperature / c.stop_temperature);
        return c.melt_time + std::min(c.max_time, cool);
    };
    EXPECT_NEAR(cost("crystallize.damping", 0.01) / cost("crystallize.damping", 0.05),
                closed_form(0.01) / closed_form(0.05), 1e-12);
    EXPECT_NEAR(cost("crystallize.damping", 1e-6) / cost("crystallize.damping", 0.05),
                (c.melt_time + c.max_time) / closed_form(0.05), 1e-12); // the budget caps it
    EXPECT_DOUBLE_EQ(cost("crystallize.initial_conditions", 8),
                     2 * cost("crystallize.initial_conditions", 4));
    // Grains of unit mass (the crystallisation scenes'): the cooling, not the melt, dominates.
    EXPECT_GT(cost("crystallize.damping", 0.002, {"masses.m_small=1"}),
              2 * cost("crystallize.damping", 0.05, {"masses.m_small=1"}));
}

} // namespace
} // namespace grains
