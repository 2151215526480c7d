#pragma once
// Means over independent initial conditions with their standard errors, and the paired
// difference of two protocols run from the same initial conditions: the per-condition
// differences' mean and standard error, which removes what the pair shares (the knobbed set,
// the melt) from the error. tests/test_ensemble_statistics.cpp checks the error's coverage.
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <vector>

namespace grains {

struct MeanError {
    double mean = 0.0, stderr_ = 0.0; // stderr_: `stderr` is a macro of <cstdio>
    std::size_t n = 0;
};

// The sample mean and s / sqrt(n) (s with n - 1); one value has no error: NaN, never a 0 that
// would read as exact.
inline MeanError mean_and_stderr(const std::vector<double>& v) {
    MeanError r;
    r.n = v.size();
    if (v.empty())
        return r;
    const double n = static_cast<double>(v.size());
    for (double x : v)
        r.mean += x;
    r.mean /= n;
    double s2 = 0.0;
    for (double x : v)
        s2 += (x - r.mean) * (x - r.mean);
    r.stderr_ =
        v.size() > 1 ? std::sqrt(s2 / (n - 1.0) / n) : std::numeric_limits<double>::quiet_NaN();
    return r;
}

// a[i] - b[i] over the pairs, as mean_and_stderr.
inline MeanError paired_difference(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size())
        throw std::invalid_argument("paired_difference: the two samples differ in size");
    std::vector<double> d(a.size());
    for (std::size_t i = 0; i < a.size(); ++i)
        d[i] = a[i] - b[i];
    return mean_and_stderr(d);
}

} // namespace grains
