#pragma once
// Thermal test fixtures: Maxwell-Boltzmann starts and block averages with their errors.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "random_stream.hpp"
#include "state.hpp"

namespace grains::test {

// Velocities at temperature T (zero total momentum) for a state of plain grains.
inline void thermal_start(State& st, double T, std::uint64_t seed) {
    std::vector<double> mass(st.size());
    for (std::size_t i = 0; i < st.size(); ++i)
        mass[i] = 1.0 / st.inv_mass[i];
    RandomStream rng(StreamKey{seed});
    ThermalVelocities v = thermal_velocities(rng, T, mass);
    st.vx.assign(v.vx.begin(), v.vx.end());
    st.vy.assign(v.vy.begin(), v.vy.end());
}

// Mean and standard error of a series from nb equal blocks (blocks longer than the correlation
// time make the block means independent).
struct BlockMean {
    double mean = 0.0, error = 0.0;
};
inline BlockMean block_mean(const std::vector<double>& x, int nb = 20) {
    const std::size_t len = x.size() / static_cast<std::size_t>(nb);
    std::vector<double> m(nb, 0.0);
    for (int b = 0; b < nb; ++b) {
        for (std::size_t k = 0; k < len; ++k)
            m[b] += x[b * len + k];
        m[b] /= static_cast<double>(len);
    }
    BlockMean r;
    for (double v : m)
        r.mean += v / nb;
    double var = 0.0;
    for (double v : m)
        var += (v - r.mean) * (v - r.mean);
    r.error = std::sqrt(var / (nb * (nb - 1.0)));
    return r;
}

// Mean and standard error of independent values.
inline BlockMean independent_mean(const std::vector<double>& x) {
    const double n = static_cast<double>(x.size());
    BlockMean r;
    for (double v : x)
        r.mean += v / n;
    double var = 0.0;
    for (double v : x)
        var += (v - r.mean) * (v - r.mean);
    r.error = std::sqrt(var / (n - 1.0) / n);
    return r;
}

// Standard error of the mean of a correlated series by blocking (Flyvbjerg and Petersen, J.
// Chem. Phys. 91, 461 (1989)): pairwise averaging halves the series level by level, and the
// naive error grows with the block length until blocks outlast the correlation time, then
// stays flat. Returned: the largest estimate over the levels that keep at least 64 blocks.
inline double blocking_error(std::vector<double> x) {
    double best = 0.0;
    while (x.size() >= 64) {
        best = std::max(best, independent_mean(x).error);
        for (std::size_t i = 0; i + 1 < x.size(); i += 2)
            x[i / 2] = 0.5 * (x[i] + x[i + 1]);
        x.resize(x.size() / 2);
    }
    return best;
}

} // namespace grains::test
