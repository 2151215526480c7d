#pragma once
// The BM_Step benchmark scene: monodisperse disks (eps = sigma = m = 1) on a fully periodic
// triangular crystal compressed to phi = 0.92, T = 1e-3, dt = 0.01.
#include <cmath>
#include <random>

#include "model/lattice.hpp"
#include "simulation.hpp"

namespace grains::bench {

inline Snapshot compressed_crystal(long n_target, double phi = 0.92) {
    int ny = static_cast<int>(std::lround(std::sqrt(n_target / (std::sqrt(3.0) / 2.0))));
    ny += ny % 2;
    const int nx = static_cast<int>(std::lround(static_cast<double>(n_target) / ny));
    Snapshot s = hexagonal_lattice(LatticeSpec{nx, ny, 1.0, false});
    const double phi0 = M_PI / (2.0 * std::sqrt(3.0));
    for (double& d : s.diameter)
        d *= std::sqrt(phi / phi0);
    return s;
}

inline void thermalize(State& st, double temperature, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    double px = 0, py = 0, m = 0;
    for (std::size_t i = 0; i < st.size(); ++i) {
        const double s = std::sqrt(temperature * st.inv_mass[i]);
        st.vx[i] = s * g(rng);
        st.vy[i] = s * g(rng);
        px += st.vx[i] / st.inv_mass[i];
        py += st.vy[i] / st.inv_mass[i];
        m += 1.0 / st.inv_mass[i];
    }
    for (std::size_t i = 0; i < st.size(); ++i) { // zero total momentum
        st.vx[i] -= px / m;
        st.vy[i] -= py / m;
    }
}

} // namespace grains::bench
