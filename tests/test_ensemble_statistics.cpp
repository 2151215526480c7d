// Means over initial conditions and paired differences: closed forms, and the standard error's
// coverage on synthetic pairs whose true difference is known.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "ensemble_statistics.hpp"

namespace grains {
namespace {

TEST(EnsembleStatistics, MeanAndStandardErrorClosedForm) {
    const MeanError m = mean_and_stderr({1.0, 2.0, 3.0, 4.0});
    EXPECT_DOUBLE_EQ(m.mean, 2.5);
    EXPECT_DOUBLE_EQ(m.stderr_, std::sqrt((2.25 + 0.25 + 0.25 + 2.25) / 3.0 / 4.0));
    EXPECT_EQ(m.n, 4u);
    EXPECT_TRUE(std::isnan(mean_and_stderr({7.0}).stderr_)); // one value: no error, not 0
    EXPECT_THROW(paired_difference({1.0}, {1.0, 2.0}), std::invalid_argument);
}

// Pairs x = z + e1 + delta, y = z + e2 share z (the initial condition) with variance 1 and
// differ by noise of variance 0.01 each: the paired error is sqrt(0.02 / n), ten times smaller
// than the unpaired one, and |mean - delta| <= stderr holds in 68% of experiments (Student's t
// with 49 degrees of freedom: 0.678).
TEST(EnsembleStatistics, PairedErrorCoversTheTrueDifference) {
    std::mt19937_64 rng(12345);
    std::normal_distribution<double> z(0.0, 1.0), e(0.0, 0.1);
    const double delta = -0.03;
    const int n = 50, experiments = 4000;
    int covered = 0;
    double se_sum = 0.0;
    for (int k = 0; k < experiments; ++k) {
        std::vector<double> x, y;
        for (int i = 0; i < n; ++i) {
            const double shared = z(rng);
            x.push_back(shared + e(rng) + delta);
            y.push_back(shared + e(rng));
        }
        const MeanError d = paired_difference(x, y);
        covered += std::abs(d.mean - delta) <= d.stderr_;
        se_sum += d.stderr_;
    }
    const double fraction = static_cast<double>(covered) / experiments;
    const double binomial = std::sqrt(0.678 * 0.322 / experiments);
    EXPECT_NEAR(fraction, 0.678, 4.0 * binomial);
    EXPECT_NEAR(se_sum / experiments, std::sqrt(0.02 / n), 0.03 * std::sqrt(0.02 / n));
}

} // namespace
} // namespace grains
