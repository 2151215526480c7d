#pragma once
// Stiffest-mode estimate and the velocity-Verlet stability limit.
// omega_max^2 <= Gershgorin bound of M^-1/2 H M^-1/2 over the current contacts (radial k and
// tangential |f|/r terms, wall stiffness 2k); a grain with fewer contacts is bounded as if it
// had six of the stiffest ones, so a liquid that compresses cannot outrun the limit.
#include <algorithm>
#include <cmath>
#include <vector>

#include "contacts.hpp"

namespace grains {

struct StabilityEstimate {
    double omega_max = 0.0; // upper estimate of the highest normal-mode frequency
    double dt_limit = 0.0;  // 2 / omega_max: velocity Verlet is unstable above it
};

template <class Law> StabilityEstimate estimate_stability(const Snapshot& s, const Law& law) {
    const std::size_t n = s.size();
    // |n_x|^2 + |n_x n_y| <= (1 + sqrt 2)/2 bounds a row sum of a 2x2 contact block.
    const double c = 0.5 * (1.0 + std::sqrt(2.0));
    std::vector<double> row(n, 0.0);
    double kmax = 0.0, mmin = s.mass.empty() ? 1.0 : s.mass[0];
    for (std::size_t i = 0; i < n; ++i) {
        kmax = std::max(kmax, law.stiffness(s.diameter[i], s.diameter[i]));
        mmin = std::min(mmin, s.mass[i]);
    }
    for_each_pair_contact(s, [&](const PairContact& p) {
        const double k = c * (law.stiffness(p.r, p.s) + std::abs(law.force_divr(p.r, p.s)));
        const double mi = s.mass[p.i], mj = s.mass[p.j], off = k / std::sqrt(mi * mj);
        row[p.i] += k / mi + off;
        row[p.j] += k / mj + off;
    });
    for_each_wall_contact(s, [&](std::size_t i, const WallContact& w) {
        row[i] += wall_ghost_stiffness(law, w, s.diameter[i]) / s.mass[i];
    });
    double w2 = 6.0 * 2.0 * c * kmax / mmin; // floor: six stiffest contacts on the lightest grain
    for (double r : row)
        w2 = std::max(w2, r);
    StabilityEstimate e;
    e.omega_max = std::sqrt(w2);
    e.dt_limit = 2.0 / e.omega_max;
    return e;
}

} // namespace grains
