// The pair laws against what defines them: the force is -dU/dr and the stiffness d2U/dr2 (finite
// differences), force_divr is the force over r, the Hertzian energy is its closed form, and a
// head-on collision of two grains lasts the closed-form contact time of each law (linear: pi over
// the vibration frequency; Hertzian: the Beta-function integral), with an energy error that falls
// as dt^2.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "model/hertzian_spring.hpp"
#include "model/linear_spring.hpp"

using namespace grains;

namespace {

template <class Law> void check_derivatives(const Law& law) {
    for (const double s : {0.8, 1.0, 1.3})
        for (const double overlap : {1e-3, 0.01, 0.05, 0.2}) {
            // A step well inside the overlap, so the Hertzian (1 - r/s)^(5/2) stays smooth.
            const double r = s * (1.0 - overlap), h = 1e-4 * overlap * s;
            const double du = (law.energy(r + h, s) - law.energy(r - h, s)) / (2.0 * h);
            EXPECT_NEAR(law.force(r, s), -du, 1e-7 * std::abs(du)) << Law::name << " " << overlap;
            const double df = (law.force(r + h, s) - law.force(r - h, s)) / (2.0 * h);
            EXPECT_NEAR(law.stiffness(r, s), -df, 1e-6 * std::abs(df) + 1e-12)
                << Law::name << " " << overlap;
            // (s - r) / s and 1 - r / s round apart by about one rounding of 1 over the overlap.
            EXPECT_NEAR(law.force_divr(r, s) * r, law.force(r, s),
                        1e-15 / overlap * law.force(r, s));
        }
    // At and beyond first touch nothing is left: no energy, no force, and no NaN.
    EXPECT_EQ(law.force_divr(1.0, 1.0), 0.0);
    EXPECT_EQ(law.energy(1.0, 1.0), 0.0);
}

// Two grains of mass m meeting head on at relative speed v0, integrated by velocity Verlet in
// their separation r: the contact time (crossings of r = s interpolated linearly) and the
// largest energy error while in contact.
struct Collision {
    double contact_time = 0.0, energy_error = 0.0;
};

template <class Law> Collision collide(const Law& law, double m, double v0, double dt) {
    const double s = 1.0, mu = 0.5 * m; // the separation moves with the reduced mass
    double r = s + 2.0 * v0 * dt, v = -v0, t = 0.0, t_in = -1.0, t_out = -1.0;
    auto accel = [&](double x) { return x < s ? law.force(x, s) / mu : 0.0; };
    const double e0 = 0.5 * mu * v0 * v0;
    double a = accel(r), worst = 0.0;
    for (long step = 0; step < 100000000 && t_out < 0.0; ++step) {
        const double r_old = r;
        v += 0.5 * dt * a;
        r += dt * v;
        a = accel(r);
        v += 0.5 * dt * a;
        t += dt;
        if (r_old >= s && r < s)
            t_in = t - dt * (r - s) / (r - r_old);
        if (r_old < s && r >= s)
            t_out = t - dt * (r - s) / (r - r_old);
        if (r < s)
            worst = std::max(worst, std::abs(0.5 * mu * v * v + law.energy(r, s) - e0) / e0);
    }
    return {t_out - t_in, worst};
}

} // namespace

TEST(PairLaws, ForceAndStiffnessAreTheDerivativesOfTheEnergy) {
    check_derivatives(LinearSpring{1.7});
    check_derivatives(HertzianSpring{1.7});
}

TEST(PairLaws, HertzianEnergyIsItsClosedForm) {
    const HertzianSpring law{2.0};
    // 2 eps / 5 (delta / s)^(5/2) at delta / s = 0.04: 0.8 * 0.04^2.5 = 2.56e-4.
    EXPECT_NEAR(law.energy(0.96 * 1.5, 1.5), 0.8 * std::pow(0.04, 2.5), 1e-18);
    EXPECT_NEAR(law.force(0.96 * 1.5, 1.5), 2.0 / 1.5 * std::pow(0.04, 1.5), 1e-16);
    EXPECT_NEAR(law.stiffness(0.96 * 1.5, 1.5), 1.5 * 2.0 / 2.25 * 0.2, 1e-15);
    EXPECT_TRUE(HertzianSpring::has_simd_pass);
    EXPECT_TRUE(LinearSpring::has_simd_pass);
}

TEST(PairLaws, LinearCollisionLastsHalfAVibrationPeriod) {
    const LinearSpring law{1.0};
    const double m = 1.0, mu = 0.5 * m, k = law.stiffness(0.99, 1.0);
    const double t_c = std::numbers::pi / std::sqrt(k / mu);
    const Collision c = collide(law, m, 1e-3, t_c / 2000.0);
    EXPECT_NEAR(c.contact_time, t_c, 1e-6 * t_c);
}

TEST(PairLaws, HertzianCollisionLastsTheClosedFormContactTime) {
    // F = K delta^(3/2) with K = eps / s^(5/2); energy gives delta_max = (5 mu v0^2 / 4K)^(2/5)
    // and t_c = 2 (delta_max / v0) int_0^1 (1 - x^(5/2))^(-1/2) dx = (4/5) B(2/5, 1/2)
    // delta_max/v0.
    const HertzianSpring law{1.0};
    const double m = 1.0, mu = 0.5 * m, K = 1.0;
    for (const double v0 : {1e-3, 1e-2}) {
        const double dmax = std::pow(5.0 * mu * v0 * v0 / (4.0 * K), 0.4);
        const double t_c = 0.8 * std::beta(0.4, 0.5) * dmax / v0;
        const Collision fine = collide(law, m, v0, t_c / 4000.0);
        EXPECT_NEAR(fine.contact_time, t_c, 2e-5 * t_c) << "v0 = " << v0;
        // Velocity Verlet: the energy error falls as dt^2 (ratio 4 when dt halves).
        const Collision coarse = collide(law, m, v0, t_c / 200.0);
        const Collision half = collide(law, m, v0, t_c / 400.0);
        EXPECT_NEAR(coarse.energy_error / half.energy_error, 4.0, 0.4) << "v0 = " << v0;
    }
}

TEST(PairLaws, OverlapAtForceInvertsTheForce) {
    // The scene's inflation estimate: the overlap at which the force is f eps / s.
    auto check = [](const auto& law) {
        for (const double f : {1e-6, 0.01, 0.2, 1.0}) {
            const double s = 1.3, d = law.overlap_at_force(f);
            // r = s (1 - d) rounds by about one ulp of s: a relative 1e-16 / d of the overlap.
            EXPECT_NEAR(law.force(s * (1.0 - d), s) * s / law.eps, f, 1e-15 / d * f) << f;
        }
    };
    check(LinearSpring{2.0});
    check(HertzianSpring{2.0});
}
