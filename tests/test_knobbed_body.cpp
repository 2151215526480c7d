// Knobbed-grain geometry: knob size from the lattice's interstice, site layout, inertia.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "model/knobbed_body.hpp"

using namespace grains;

namespace {

// Overlap of two sites under the pair law's contact rule (positive: they touch).
double overlap(const Site& a, const Site& b) {
    return 0.5 * (a.diameter + b.diameter) - std::hypot(a.x - b.x, a.y - b.y);
}

} // namespace

TEST(KnobbedBody, KnobFitsTheInterstitialHoleExactly) {
    const double sigma = 1.3;
    const double sk = knob_diameter(sigma);
    EXPECT_NEAR(sk, 0.1547005383792515 * sigma, 1e-15);
    EXPECT_NEAR(sk / 2 + sigma / 2, sigma / std::sqrt(3.0), 1e-15);
    // Three touching cores of a zero-pressure hexagonal lattice; the knob at their interstice.
    const Site c[3] = {{0.0, 0.0, sigma},
                       {sigma, 0.0, sigma},
                       {sigma / 2, sigma * std::numbers::sqrt3 / 2, sigma}};
    const Site knob{sigma / 2, sigma * std::numbers::sqrt3 / 6, sk};
    for (const Site& s : c)
        EXPECT_NEAR(overlap(knob, s), 0.0, 1e-15);
}

TEST(KnobbedBody, KnobsIntoIntersticesOfPlainNeighboursDoNotOverlap) {
    // A 6-knob grain at the origin of a zero-pressure hexagonal lattice, knobs turned by 30
    // degrees into the six interstices; its six plain neighbours touch its core only.
    const KnobGeometry g{6, 1.0, 0.5};
    const double sigma = g.sigma;
    auto neighbours = [&](int k) {
        const double a = k * std::numbers::pi / 3;
        return Site{sigma * std::cos(a), sigma * std::sin(a), sigma};
    };
    const BodySites b = body_sites(g, 0.0, 0.0, std::numbers::pi / 6);
    double worst = -1.0;
    for (int k = 0; k < 6; ++k)
        for (std::size_t s = 1; s < b.count; ++s)
            worst = std::max(worst, overlap(b.site[s], neighbours(k)));
    EXPECT_LT(worst, 0.0) << "a knob in an interstice overlaps a plain neighbour";
    EXPECT_NEAR(overlap(b.site[0], neighbours(0)), 0.0, 1e-15);
    // Turned onto the neighbours instead, the knobs overlap them.
    const BodySites onto = body_sites(g, 0.0, 0.0, 0.0);
    EXPECT_GT(overlap(onto.site[1], neighbours(0)), 0.05);
    // Two knobbed neighbours pointing into the interstice they share: their knobs overlap,
    // which is what makes knobbed grains avoid each other.
    const BodySites a = body_sites(g, 0.0, 0.0, std::numbers::pi / 6);
    const BodySites c = body_sites(g, sigma, 0.0, 5 * std::numbers::pi / 6);
    EXPECT_GT(overlap(a.site[1], c.site[1]), 0.0);
}

TEST(KnobbedBody, SiteCountsAndLayout) {
    for (int n : {0, 3, 6}) {
        const KnobGeometry g{n, 2.0, 0.5};
        validate(g);
        const BodySites b = body_sites(g, 1.0, -2.0, 0.4);
        ASSERT_EQ(b.count, static_cast<std::size_t>(n + 1));
        EXPECT_EQ(b.site[0].x, 1.0);
        EXPECT_EQ(b.site[0].y, -2.0);
        EXPECT_EQ(b.site[0].diameter, 2.0);
        for (std::size_t s = 1; s < b.count; ++s) {
            EXPECT_NEAR(std::hypot(b.site[s].x - 1.0, b.site[s].y + 2.0), 1.0, 1e-14);
            EXPECT_DOUBLE_EQ(b.site[s].diameter, knob_diameter(2.0));
            const std::size_t t = s + 1 < b.count ? s + 1 : 1;
            const double gap = std::hypot(b.site[t].x - b.site[s].x, b.site[t].y - b.site[s].y);
            EXPECT_NEAR(gap, 2.0 * std::sin(std::numbers::pi / n), 1e-14) << "angular spacing";
        }
    }
    EXPECT_THROW(validate(KnobGeometry{4, 1.0, 0.5}), std::invalid_argument);
    EXPECT_THROW(validate(KnobGeometry{3, 0.0, 0.5}), std::invalid_argument);
    EXPECT_THROW(validate(KnobGeometry{3, 1.0, -0.1}), std::invalid_argument);
}

TEST(KnobbedBody, RotationByTwoPiOverNMapsSitesOntoSites) {
    for (int n : {3, 6}) {
        const KnobGeometry g{n, 1.0, 0.5};
        const double theta = 0.77;
        const BodySites a = body_sites(g, 3.0, 4.0, theta);
        const BodySites b = body_sites(g, 3.0, 4.0, theta + 2 * std::numbers::pi / n);
        for (std::size_t s = 0; s < a.count; ++s) {
            double best = 1e9;
            for (std::size_t t = 0; t < b.count; ++t)
                if (a.site[s].diameter == b.site[t].diameter)
                    best = std::min(
                        best, std::hypot(a.site[s].x - b.site[t].x, a.site[s].y - b.site[t].y));
            EXPECT_LT(best, 1e-14) << "n = " << n << ", site " << s;
        }
        // A rotation by half the spacing does not.
        const BodySites c = body_sites(g, 3.0, 4.0, theta + std::numbers::pi / n);
        EXPECT_GT(std::hypot(a.site[1].x - c.site[1].x, a.site[1].y - c.site[1].y), 0.1);
    }
}

TEST(KnobbedBody, DefaultInertiaIsTheCoreDisk) {
    EXPECT_DOUBLE_EQ(default_moment_of_inertia(2.0, 1.0), 0.25);
    // Uniform disk of radius R: m R^2 / 2 with R = sigma / 2.
    EXPECT_DOUBLE_EQ(default_moment_of_inertia(3.0, 2.0), 3.0 * 1.0 * 1.0 / 2.0);
}
