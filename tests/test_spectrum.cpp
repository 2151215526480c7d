// The Hessian and spectra against finite differences and closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "band_gap.hpp"
#include "helpers.hpp"
#include "hessian.hpp"
#include "partial_spectrum.hpp"
#include "spectrum.hpp"

using namespace grains;

namespace {

void expect_hessian_matches_force_differences(const Snapshot& s0) {
    const Eigen::MatrixXd h = dense_hessian(s0, LinearSpring{s0.eps});
    const Eigen::MatrixXd hs = Eigen::MatrixXd(sparse_hessian(s0, LinearSpring{s0.eps}));
    EXPECT_LT((h - hs).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((h - h.transpose()).cwiseAbs().maxCoeff(), 1e-14);
    const double eps = 1e-7;
    for (std::size_t b = 0; b < 2 * s0.size(); ++b) {
        Snapshot p = s0, m = s0;
        (b % 2 ? p.y : p.x)[b / 2] += eps;
        (b % 2 ? m.y : m.x)[b / 2] -= eps;
        std::vector<double> fxp, fyp, fxm, fym;
        test::reference_forces(p, fxp, fyp);
        test::reference_forces(m, fxm, fym);
        for (std::size_t a = 0; a < 2 * s0.size(); ++a) {
            const double fa_p = a % 2 ? fyp[a / 2] : fxp[a / 2];
            const double fa_m = a % 2 ? fym[a / 2] : fxm[a / 2];
            EXPECT_NEAR(h(a, b), -(fa_p - fa_m) / (2 * eps), 1e-6) << a << "," << b;
        }
    }
}

} // namespace

TEST(Hessian, MatchesFiniteDifferencesWithWalls) {
    expect_hessian_matches_force_differences(test::random_packing(16, 4.2, 4.0, true, 21));
}

TEST(Hessian, MatchesFiniteDifferencesAcrossPeriodicImages) {
    expect_hessian_matches_force_differences(test::random_packing(16, 4.2, 4.2, false, 23));
}

TEST(Spectrum, TwoGrainsBetweenWallsClosedForm) {
    // Grain 0 pressed into the bottom wall, grain 1 into the top one, pressed together:
    // 2y0 = r makes wall and pair forces equal. yy block [[3k, -k], [-k, 3k]] (wall 2k, pair k);
    // xx block t [[1, -1], [-1, 1]] with t = U'(r)/r = -f/r (the column would buckle).
    const double y0 = 0.45, m0 = 1.0, m1 = 3.0;
    Snapshot s;
    s.box = Box{3.0, 4 * y0, true, false};
    s.x = {1.5, 1.5};
    s.y = {y0, 3 * y0};
    s.diameter = {1.0, 1.0};
    s.mass = {m0, m1};
    const double k = 1.0, r = 2 * y0, t = -(1 - r) / r;
    const Spectrum sp = dense_spectrum(s, LinearSpring{});
    // y: det([[3k/m0 - l, -k/sqrt(m0 m1)], [., 3k/m1 - l]]) = 0
    const double a = 3 * k / m0, c = 3 * k / m1, bb = k * k / (m0 * m1);
    const double ly1 = 0.5 * (a + c) - std::sqrt(0.25 * (a - c) * (a - c) + bb);
    const double ly2 = 0.5 * (a + c) + std::sqrt(0.25 * (a - c) * (a - c) + bb);
    const double lx = t * (1 / m0 + 1 / m1);
    std::vector<double> expect = {lx, 0.0, ly1, ly2};
    std::sort(expect.begin(), expect.end());
    for (int q = 0; q < 4; ++q)
        EXPECT_NEAR(sp.lambda[q], expect[q], 1e-12);
    EXPECT_EQ(sp.n_negative, 1);
    EXPECT_FALSE(sp.stable());
}

TEST(Spectrum, CompressedChainDispersion) {
    // N grains on a line in a periodic cell, spacing a < sigma: lambda_x(q) = (2k/m)(1 - cos qa),
    // lambda_y(q) = (2t/m)(1 - cos qa) with t = -f/a (transverse buckling branch).
    const int n = 12;
    const double a = 0.98, m = 2.0;
    Snapshot s;
    s.box = Box{n * a, 5.0, true, true};
    for (int i = 0; i < n; ++i) {
        s.x.push_back((i + 0.5) * a);
        s.y.push_back(2.5);
        s.diameter.push_back(1.0);
        s.mass.push_back(m);
    }
    const double k = 1.0, t = -(1 - a) / a;
    std::vector<double> expect;
    for (int q = 0; q < n; ++q) {
        const double c = 1 - std::cos(2 * M_PI * q / n);
        expect.push_back(2 * k / m * c);
        expect.push_back(2 * t / m * c);
    }
    std::sort(expect.begin(), expect.end());
    const Spectrum sp = dense_spectrum(s, LinearSpring{});
    for (int q = 0; q < 2 * n; ++q)
        EXPECT_NEAR(sp.lambda[q], expect[q], 1e-12) << q;
}

TEST(Spectrum, TriangularLatticeOmegaMaxAndTwoZeroModes) {
    // Fully periodic triangular lattice just compressed: omega_max = sqrt(6 k / m).
    Snapshot s = hexagonal_lattice(LatticeSpec{8, 8, 1.0, false});
    for (double& d : s.diameter)
        d *= 1 + 1e-9;
    for (double& m : s.mass)
        m = 0.01;
    const Spectrum sp = dense_spectrum(s, LinearSpring{}, true);
    const double k = 1.0 / ((1 + 1e-9) * (1 + 1e-9));
    EXPECT_NEAR(sp.omega.back(), std::sqrt(6 * k / 0.01), 1e-6);
    EXPECT_EQ(sp.n_zero, 2);
    EXPECT_TRUE(sp.stable());
    EXPECT_LT(sp.max_residual, 1e-10);
    // Eigenvectors have unit norm (paper's normalisation).
    for (int c = 0; c < sp.vectors.cols(); c += 17)
        EXPECT_NEAR(sp.vectors.col(c).norm(), 1.0, 1e-12);
}

TEST(Spectrum, DeviceHasOneZeroModeBetweenWalls) {
    Snapshot s = test::device_lattice();
    for (double& d : s.diameter)
        d *= 1 + 1e-6;
    const Spectrum sp = dense_spectrum(s, LinearSpring{});
    EXPECT_EQ(sp.n_zero, 1);
    EXPECT_EQ(sp.lambda.size(), 60u);
}

TEST(Spectrum, PartialAgreesWithDense) {
    const Snapshot s = test::pattern_d_lattice(16, 14);
    const Spectrum dense = dense_spectrum(s, LinearSpring{});
    for (double target : {6.0, 14.9}) {
        const PartialSpectrum ps = partial_spectrum(s, LinearSpring{}, target, 12);
        EXPECT_TRUE(ps.converged);
        EXPECT_LT(ps.max_residual, 1e-8);
        // Every mode found is a dense mode, and the 12 nearest the target are all found.
        for (double w : ps.omega) {
            double best = 1e9;
            for (double v : dense.omega)
                best = std::min(best, std::abs(v - w));
            EXPECT_LT(best, 1e-8) << w;
        }
        // The dense modes at the two edges are found, and the count below the target is right.
        const auto it = std::upper_bound(dense.omega.begin(), dense.omega.end(), target);
        EXPECT_EQ(ps.modes_below_target, it - dense.omega.begin());
        for (auto q = it - 1; q != it + 1; ++q) {
            double best = 1e9;
            for (double w : ps.omega)
                best = std::min(best, std::abs(*q - w));
            EXPECT_LT(best, 1e-8) << *q;
        }
        const Gap g = gap_containing(dense.omega, target);
        EXPECT_NEAR(ps.gap_at_target.low, g.low, 1e-8);
        EXPECT_NEAR(ps.gap_at_target.high, g.high, 1e-8);
    }
}

TEST(BandGap, WidestAndThresholdAndZeroModes) {
    const std::vector<double> w = {0.0, 1.0, 1.5, 4.0, 4.2, 9.0, 9.1};
    const BandGaps g = band_gaps(w, 1.0);
    EXPECT_EQ(g.n_skipped, 1u);
    EXPECT_DOUBLE_EQ(g.widest.low, 4.2);
    EXPECT_DOUBLE_EQ(g.widest.high, 9.0);
    ASSERT_EQ(g.above_threshold.size(), 2u);
    EXPECT_DOUBLE_EQ(g.above_threshold[0].low, 1.5);
    const Gap c = gap_containing(w, 6.0);
    EXPECT_DOUBLE_EQ(c.low, 4.2);
    EXPECT_DOUBLE_EQ(c.high, 9.0);
    EXPECT_DOUBLE_EQ(gap_containing(w, 20.0).width(), 0.0);
}

TEST(Spectrum, UnstableModeCountAgreesWithDense) {
    // Stable: the device at p = 0.1-like inflation; unstable: the buckling chain and the column.
    Snapshot dev = test::device_lattice();
    for (double& d : dev.diameter)
        d *= 1.01;
    EXPECT_EQ(count_unstable_modes(dev, LinearSpring{}),
              dense_spectrum(dev, LinearSpring{}).n_negative);
    Snapshot chain;
    chain.box = Box{12 * 0.98, 5.0, true, true};
    for (int i = 0; i < 12; ++i) {
        chain.x.push_back((i + 0.5) * 0.98);
        chain.y.push_back(2.5);
        chain.diameter.push_back(1.0);
        chain.mass.push_back(1.0);
    }
    const int dense_neg = dense_spectrum(chain, LinearSpring{}).n_negative;
    EXPECT_GT(dense_neg, 0);
    EXPECT_EQ(count_unstable_modes(chain, LinearSpring{}), dense_neg);
}
