// Counter-based random streams: reproducibility, independence of keys, moments, and thermal
// velocities with zero momentum at the requested temperature.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "random_stream.hpp"

using namespace grains;

TEST(RandomStream, PhiloxMatchesRandom123KnownAnswers) {
    // From Random123's kat_vectors (philox4x64, 10 rounds): the stream's generator is the
    // published one, so the numbers are the same with any compiler.
    r123::Philox4x64 g;
    const auto zero = g({{0, 0, 0, 0}}, {{0, 0}});
    EXPECT_EQ(zero[0], 0x16554d9eca36314cull);
    EXPECT_EQ(zero[3], 0x7e68b68aec7ba23bull);
    const auto pi = g({{0x243f6a8885a308d3ull, 0x13198a2e03707344ull, 0xa4093822299f31d0ull,
                        0x082efa98ec4e6c89ull}},
                      {{0x452821e638d01377ull, 0xbe5466cf34e90c6cull}});
    EXPECT_EQ(pi[0], 0xa528f45403e61d95ull);
    EXPECT_EQ(pi[3], 0x57bd43b5e52b7fe6ull);
}

TEST(RandomStream, SameKeySameNumbersDifferentKeyDifferent) {
    const StreamKey k{7, 3, 2, 5, 0};
    RandomStream a(k), b(k);
    for (int i = 0; i < 1000; ++i) {
        ASSERT_EQ(a.uniform(), b.uniform());
        ASSERT_EQ(a.normal(), b.normal());
    }
    std::vector<StreamKey> others{{8, 3, 2, 5, 0}, {7, 4, 2, 5, 0}, {7, 3, 3, 5, 0},
                                  {7, 3, 2, 6, 0}, {7, 3, 2, 5, 1}, {3, 7, 5, 2, 0}};
    RandomStream ref(k);
    std::vector<std::uint64_t> first(16);
    for (auto& v : first)
        v = ref.bits();
    for (const StreamKey& o : others) {
        RandomStream s(o);
        int same = 0;
        for (std::uint64_t v : first)
            same += s.bits() == v;
        EXPECT_EQ(same, 0) << "key (" << o.seed << ", " << o.initial_condition << ", " << o.round
                           << ", " << o.copy << ", " << o.purpose << ")";
    }
}

TEST(RandomStream, UniformAndNormalMoments) {
    RandomStream s({1, 2, 3, 4, 0});
    const int n = 100000;
    double su = 0, sz = 0, szz = 0, umin = 1, umax = 0;
    for (int i = 0; i < n; ++i) {
        const double u = s.uniform();
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        su += u;
    }
    EXPECT_GT(umin, 0.0);
    EXPECT_LT(umax, 1.0);
    EXPECT_NEAR(su / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
    for (int i = 0; i < n; ++i) {
        const double z = s.normal();
        sz += z;
        szz += z * z;
    }
    const double mean = sz / n, var = szz / n - mean * mean;
    // Standard errors: of the mean 1/sqrt(n); of the variance sqrt(2/n) (normal fourth moment 3).
    EXPECT_NEAR(mean, 0.0, 5 / std::sqrt(n));
    EXPECT_NEAR(var, 1.0, 5 * std::sqrt(2.0 / n));
}

namespace {

struct Bodies {
    std::vector<double> mass, inertia;
};

Bodies bodies(std::size_t n) {
    Bodies b;
    for (std::size_t i = 0; i < n; ++i) {
        b.mass.push_back(i % 3 == 0 ? 0.01 : 1.0);                 // two very different masses
        b.inertia.push_back(i % 2 == 0 ? b.mass.back() / 8 : 0.0); // odd bodies: no rotation
    }
    return b;
}

double momentum_scale(const std::vector<double>& m, const std::vector<double>& v) {
    double s = 0;
    for (std::size_t i = 0; i < m.size(); ++i)
        s += m[i] * std::abs(v[i]);
    return s;
}

} // namespace

TEST(RandomStream, ThermalVelocitiesHaveZeroMomentum) {
    const Bodies b = bodies(10000);
    RandomStream s({5, 1, 0, 0, 0});
    const ThermalVelocities v = thermal_velocities(s, 0.7, b.mass, b.inertia);
    double px = 0, py = 0;
    for (std::size_t i = 0; i < b.mass.size(); ++i) {
        px += b.mass[i] * v.vx[i];
        py += b.mass[i] * v.vy[i];
    }
    EXPECT_LT(std::abs(px), 1e-12);
    EXPECT_LT(std::abs(py), 1e-12);
    EXPECT_GT(momentum_scale(b.mass, v.vx), 1e3) << "the bound is far below the momenta's scale";
    for (std::size_t i = 1; i < b.mass.size(); i += 2)
        EXPECT_EQ(v.omega[i], 0.0);
    RandomStream again({5, 1, 0, 0, 0});
    EXPECT_EQ(thermal_velocities(again, 0.7, b.mass, b.inertia).vx, v.vx) << "reproducible";
}

TEST(RandomStream, KineticTemperatureWithinItsStatisticalError) {
    // After removing the momentum, sum m v^2 / T is chi-squared with k = 2 (N - 1) degrees of
    // freedom (plus one per rotating body): the kinetic temperature T chi2_k / k has mean T and
    // standard deviation T sqrt(2 / k). Checked within 5 of those for several streams.
    const Bodies b = bodies(10000);
    const double T = 0.37;
    for (std::uint64_t copy = 0; copy < 4; ++copy) {
        RandomStream s({9, 2, 1, copy, 0});
        const ThermalVelocities v = thermal_velocities(s, T, b.mass, b.inertia);
        const std::size_t k = thermal_dof(b.mass.size(), b.inertia);
        EXPECT_EQ(k, 2 * (10000 - 1) + 5000u);
        const double t = kinetic_temperature(b.mass, v.vx, v.vy, b.inertia, v.omega);
        EXPECT_NEAR(t, T, 5 * T * std::sqrt(2.0 / k)) << "copy " << copy;
        // Translation alone.
        const double tt = kinetic_temperature(b.mass, v.vx, v.vy);
        EXPECT_NEAR(tt, T, 5 * T * std::sqrt(2.0 / (2 * (10000 - 1)))) << "copy " << copy;
    }
}

TEST(RandomStream, RescaledVelocitiesHitTheTemperatureExactly) {
    const Bodies b = bodies(300);
    RandomStream s({1, 1, 1, 1, 0});
    const ThermalVelocities v = thermal_velocities(s, 2.5, b.mass, b.inertia, true);
    EXPECT_NEAR(kinetic_temperature(b.mass, v.vx, v.vy, b.inertia, v.omega), 2.5, 1e-12);
    EXPECT_NEAR(kinetic_temperature(b.mass, v.vx, v.vy), 2.5, 1e-12);
    double px = 0;
    for (std::size_t i = 0; i < b.mass.size(); ++i)
        px += b.mass[i] * v.vx[i];
    EXPECT_LT(std::abs(px), 1e-12);
    RandomStream t({1, 1, 1, 1, 0});
    EXPECT_TRUE(thermal_velocities(t, 1.0, b.mass).omega.empty()) << "no inertia: no omega";
    EXPECT_THROW(thermal_velocities(t, -1.0, b.mass), std::invalid_argument);
}

// Between walls the momentum is not removed: the translational part then carries 2 N degrees of
// freedom, and the rescale must give T with that count (sum m v^2 = 2 N T), not 2 (N - 1).
TEST(RandomStream, RescaledVelocitiesWithMomentumKeptUseTwoNDegrees) {
    const Bodies b = bodies(30);
    RandomStream s({1, 1, 1, 1, 0});
    const ThermalVelocities v = thermal_velocities(s, 1e-3, b.mass, b.inertia, true, false);
    double twice_kt = 0.0, px = 0.0;
    for (std::size_t i = 0; i < b.mass.size(); ++i) {
        twice_kt += b.mass[i] * (v.vx[i] * v.vx[i] + v.vy[i] * v.vy[i]);
        px += b.mass[i] * v.vx[i];
    }
    EXPECT_NEAR(twice_kt / (2.0 * 30.0), 1e-3, 1e-15);
    EXPECT_GT(std::abs(px), 1e-6) << "the drawn momentum is kept";
}
