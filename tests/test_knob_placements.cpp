// Knob placements with a prescribed N_kk: each returned placement has it (counted independently
// by voronoi_nkk), the chain is deterministic, and it is uniform over an enumerated small set.
#include <gtest/gtest.h>

#include <map>
#include <stdexcept>
#include <vector>

#include "helpers.hpp"
#include "knob_placements.hpp"
#include "model/lattice.hpp"
#include "voronoi_nkk.hpp"

using namespace grains;

TEST(KnobPlacements, EveryPlacementHasTheTargetNkk) {
    const Snapshot s = test::device_lattice();
    for (std::size_t target : {0u, 3u, 8u}) {
        KnobPlacementOptions o;
        o.n_knobbed = 9;
        o.target_nkk = target;
        o.count = 20;
        const KnobPlacements p = sample_knob_placements(s, o);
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
    KnobPlacementOptions o;
    o.n_knobbed = 9;
    o.target_nkk = 4;
    o.count = 10;
    EXPECT_EQ(sample_knob_placements(s, o).placements, sample_knob_placements(s, o).placements);
    KnobPlacementOptions o2 = o;
    o2.seed = 2;
    EXPECT_NE(sample_knob_placements(s, o).placements, sample_knob_placements(s, o2).placements);
}

TEST(KnobPlacements, UnreachableTargetIsRefusedNamingTheClosest) {
    const Snapshot s = test::device_lattice();
    KnobPlacementOptions o;
    o.n_knobbed = 20; // 20 of 30 sites cannot avoid each other
    o.target_nkk = 0;
    o.search_budget = 20000;
    try {
        sample_knob_placements(s, o);
        FAIL() << "not refused";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("closest N_kk"), std::string::npos) << e.what();
    }
    o.n_knobbed = 31;
    EXPECT_THROW(sample_knob_placements(s, o), std::invalid_argument);
}

TEST(KnobPlacements, UniformOverAnEnumeratedSet) {
    // 3 knobbed of a 4 x 4 periodic lattice: 560 placements, enumerated; the chain's visits to
    // those with N_kk = 1 are uniform within a loose multinomial band.
    const Snapshot s = hexagonal_lattice(LatticeSpec{4, 4, 1.0, false});
    const std::size_t n = s.size();
    std::map<std::vector<bool>, int> target_set;
    for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = a + 1; b < n; ++b)
            for (std::size_t c = b + 1; c < n; ++c) {
                std::vector<bool> k(n, false);
                k[a] = k[b] = k[c] = true;
                if (placement_nkk(s, k) == 1)
                    target_set[k] = 0;
            }
    ASSERT_GT(target_set.size(), 10u);
    KnobPlacementOptions o;
    o.n_knobbed = 3;
    o.target_nkk = 1;
    o.count = 200 * target_set.size();
    o.swaps_between = 4;
    for (const auto& k : sample_knob_placements(s, o).placements) {
        auto it = target_set.find(k);
        ASSERT_NE(it, target_set.end());
        ++it->second;
    }
    for (const auto& [k, visits] : target_set) {
        EXPECT_GT(visits, 200 - 5 * 14); // mean 200, sd ~14
        EXPECT_LT(visits, 200 + 5 * 14);
    }
}
