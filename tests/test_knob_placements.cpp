// Knob placements with a prescribed N_kk: each returned placement has it (counted independently
// by voronoi_nkk), the draws are deterministic, and both samplers (enumeration and rejection)
// are uniform over the level sets at N_kk = 0, 1 and 2, which an independent enumeration (a
// pruned recursion over the Voronoi graph) lists.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>
#include <vector>

#include "helpers.hpp"
#include "knob_placements.hpp"
#include "model/lattice.hpp"
#include "voronoi_nkk.hpp"

using namespace grains;

namespace {

using Method = KnobPlacementOptions::Method;

std::vector<std::pair<std::size_t, std::size_t>> graph_of(const Snapshot& s) {
    return voronoi_neighbours(s.x, s.y, s.box).edges;
}

// Every placement of k knobbed sites with N_kk <= max_nkk, by a recursion that adds sites in
// increasing order and stops as soon as N_kk passes max_nkk.
std::map<std::vector<bool>, std::size_t> level_sets(const Snapshot& s, std::size_t k,
                                                    std::size_t max_nkk) {
    const std::size_t n = s.size();
    std::vector<std::vector<std::size_t>> adj(n);
    for (const auto& [i, j] : graph_of(s)) {
        adj[i].push_back(j);
        adj[j].push_back(i);
    }
    std::map<std::vector<bool>, std::size_t> out;
    std::vector<bool> on(n, false);
    std::function<void(std::size_t, std::size_t, std::size_t)> grow =
        [&](std::size_t from, std::size_t placed, std::size_t nkk) {
            if (placed == k) {
                out[on] = nkk;
                return;
            }
            for (std::size_t i = from; i + (k - placed) <= n; ++i) {
                std::size_t more = 0;
                for (std::size_t j : adj[i])
                    more += on[j] ? 1 : 0;
                if (nkk + more > max_nkk)
                    continue;
                on[i] = true;
                grow(i + 1, placed + 1, nkk + more);
                on[i] = false;
            }
        };
    grow(0, 0, 0);
    return out;
}

// The upper 1e-6 tail of chi-square with d degrees of freedom (Wilson-Hilferty; z = 4.75).
double chi2_bound(double d) {
    const double z = 4.75, a = 2.0 / (9.0 * d);
    return d * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

// Draws `per_member` times the level set's size with `method` and tests the visits for
// uniformity: every draw in the set, and Pearson's chi-square below its 1e-6 tail.
void expect_uniform(const Snapshot& s, std::size_t k, std::size_t target, Method method,
                    std::size_t per_member) {
    const auto sets = level_sets(s, k, target);
    std::map<std::vector<bool>, long> visits;
    for (const auto& [p, nkk] : sets)
        if (nkk == target)
            visits[p] = 0;
    ASSERT_GT(visits.size(), 3u) << "N_kk = " << target;
    KnobPlacementOptions o;
    o.n_knobbed = k;
    o.count = per_member * visits.size();
    o.method = method;
    o.seed = 7;
    const KnobPlacements p = sample_knob_placements(s, o, target);
    if (method != Method::reject) {
        EXPECT_EQ(p.level_size, visits.size()) << "the enumeration's count of N_kk = " << target;
    }
    for (const auto& pl : p.placements) {
        auto it = visits.find(pl);
        ASSERT_NE(it, visits.end()) << "a placement outside the level set N_kk = " << target;
        ++it->second;
    }
    const double expected = static_cast<double>(per_member);
    double chi2 = 0.0;
    for (const auto& [pl, v] : visits)
        chi2 += (v - expected) * (v - expected) / expected;
    const double d = static_cast<double>(visits.size() - 1);
    EXPECT_LT(chi2, chi2_bound(d))
        << "N_kk = " << target << ", " << visits.size() << " placements, method " << p.method;
    std::printf("N_kk = %zu: %zu placements (%s), chi2 = %.1f for %g degrees of freedom\n", target,
                visits.size(), p.method.c_str(), chi2, d);
}

} // namespace

TEST(KnobPlacements, EveryPlacementHasTheTargetNkk) {
    const Snapshot s = test::device_lattice();
    for (const Method m : {Method::enumerate, Method::reject})
        for (std::size_t target : {0u, 3u, 8u}) {
            KnobPlacementOptions o;
            o.n_knobbed = 9;
            o.count = 20;
            o.method = m;
            const KnobPlacements p = sample_knob_placements(s, o, target);
            ASSERT_EQ(p.placements.size(), 20u);
            EXPECT_GE(p.distinct, 1u);
            for (const auto& k : p.placements) {
                std::size_t n = 0;
                for (bool b : k)
                    n += b;
                EXPECT_EQ(n, 9u);
                EXPECT_EQ(voronoi_nkk(s, k).n_kk, target);
            }
        }
}

TEST(KnobPlacements, SameSeedSamePlacements) {
    const Snapshot s = test::device_lattice();
    for (const Method m : {Method::enumerate, Method::reject}) {
        KnobPlacementOptions o;
        o.n_knobbed = 9;
        o.count = 10;
        o.method = m;
        EXPECT_EQ(sample_knob_placements(s, o, 4).placements,
                  sample_knob_placements(s, o, 4).placements);
        KnobPlacementOptions o2 = o;
        o2.seed = 2;
        EXPECT_NE(sample_knob_placements(s, o, 4).placements,
                  sample_knob_placements(s, o2, 4).placements);
    }
}

TEST(KnobPlacements, LevelSetCountsAreEveryPlacementOnce) {
    const Snapshot s = test::device_lattice();
    const std::vector<std::uint64_t> c = placement_counts(s, 9);
    std::uint64_t total = 0;
    double mean = 0.0;
    for (std::size_t v = 0; v < c.size(); ++v) {
        total += c[v];
        mean += static_cast<double>(v * c[v]);
    }
    EXPECT_EQ(total, 14307150u); // 30 choose 9
    for (std::size_t v = 0; v < c.size(); ++v)
        if (c[v] > 0)
            std::printf("N_kk = %zu: %llu placements\n", v, static_cast<unsigned long long>(c[v]));
    // The mean over all placements is E k (k - 1) / (N (N - 1)): each edge is knobbed at both
    // ends with that probability.
    const double e = static_cast<double>(graph_of(s).size());
    EXPECT_NEAR(mean / static_cast<double>(total), e * 72.0 / 870.0, 1e-9);
    const auto sets = level_sets(s, 9, 2);
    for (std::size_t t = 0; t <= 2; ++t) {
        std::uint64_t n = 0;
        for (const auto& [p, nkk] : sets)
            n += nkk == t;
        EXPECT_EQ(c[t], n) << "N_kk = " << t;
    }
}

TEST(KnobPlacements, UnreachableTargetIsRefusedNamingTheClosest) {
    const Snapshot s = test::device_lattice();
    for (const Method m : {Method::enumerate, Method::reject}) {
        KnobPlacementOptions o;
        o.n_knobbed = 20; // 20 of 30 sites cannot avoid each other
        o.method = m;
        o.draw_budget = 20000;
        try {
            sample_knob_placements(s, o, 0);
            FAIL() << "not refused";
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find("closest N_kk"), std::string::npos) << e.what();
        }
        o.n_knobbed = 31;
        EXPECT_THROW(sample_knob_placements(s, o, 0), std::invalid_argument);
    }
}

TEST(KnobPlacements, EnumerationIsUniformOnTheDeviceAtNkk0To2) {
    const Snapshot s = test::device_lattice();
    // 74, 3132 and 57762 placements: 200, 40 and 10 draws of each on average.
    expect_uniform(s, 9, 0, Method::enumerate, 200);
    expect_uniform(s, 9, 1, Method::enumerate, 40);
    expect_uniform(s, 9, 2, Method::enumerate, 10);
}

TEST(KnobPlacements, RejectionIsUniformAtNkk0To2) {
    // 4 knobbed of a 4 x 4 periodic lattice (1820 placements): small level sets, often drawn.
    const Snapshot s = hexagonal_lattice(LatticeSpec{4, 4, 1.0, false});
    for (std::size_t target : {0u, 1u, 2u})
        expect_uniform(s, 4, target, Method::reject, 100);
}
