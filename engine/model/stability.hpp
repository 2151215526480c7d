#pragma once
// Stiffest-mode estimate and the velocity-Verlet stability limit.
// omega_max^2 <= Gershgorin bound of W^1/2 H W^1/2 over the current contacts (radial k and
// tangential |f|/r terms, wall stiffness 2k), W the rows' inverse masses; a row with fewer
// contacts is bounded as if it had six of the stiffest ones (the law's stability_stiffness), so a
// liquid that compresses cannot outrun the limit.
#include <algorithm>
#include <cmath>
#include <vector>

#include "contacts.hpp"
#include "pair_law.hpp"

namespace grains {

struct StabilityEstimate {
    double omega_max = 0.0; // upper estimate of the highest normal-mode frequency
    double dt_limit = 0.0;  // 2 / omega_max: velocity Verlet is unstable above it
};

// The rows of the estimate: the row each site belongs to (its rigid body's core; itself for a
// plain grain) and the largest inverse mass a site of that row sees (1/m for a plain grain;
// 1/M + r_max^2 / I for a body whose farthest site is r_max from its centre).
struct StabilityRows {
    std::vector<std::size_t> owner;
    std::vector<double> inv_mass;
};

// Every site its own row, w = 1/m.
inline StabilityRows plain_rows(const Snapshot& s) {
    StabilityRows r{std::vector<std::size_t>(s.size()), std::vector<double>(s.size())};
    for (std::size_t i = 0; i < s.size(); ++i) {
        r.owner[i] = i;
        r.inv_mass[i] = 1.0 / s.mass[i];
    }
    return r;
}

// The one estimate, for plain grains and rigid bodies alike: a contact of stiffness k between
// rows A and B enters A's row as k (w_A + sqrt(w_A w_B)); sites of one row do not interact.
// The floor is six contacts of the stiffest site pair on the row with the largest w.
template <class Law>
StabilityEstimate estimate_stability(const Snapshot& s, const Law& law, const StabilityRows& rows) {
    const std::size_t n = s.size();
    const std::vector<std::size_t>& owner = rows.owner;
    const std::vector<double>& w = rows.inv_mass;
    // |n_x|^2 + |n_x n_y| <= (1 + sqrt 2)/2 bounds a row sum of a 2x2 contact block.
    const double c = 0.5 * (1.0 + std::sqrt(2.0));
    std::vector<double> row(n, 0.0);
    double kmax = 0.0, wmax = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        kmax = std::max(kmax, law.stability_stiffness(s.diameter[i]));
        wmax = std::max(wmax, w[i]);
    }
    for_each_pair_contact(s, [&](const PairContact& p) {
        const std::size_t a = owner[p.i], b = owner[p.j];
        if (a == b)
            return; // sites of one body do not interact
        const double k = c * (law.stiffness(p.r, p.s) + std::abs(law.force_divr(p.r, p.s)));
        const double off = k * std::sqrt(w[a] * w[b]);
        row[a] += k * w[a] + off;
        row[b] += k * w[b] + off;
    });
    for_each_wall_contact(s, [&](std::size_t i, const WallContact& wc) {
        row[owner[i]] += wall_ghost_stiffness(law, wc, s.diameter[i]) * w[i];
    });
    double w2 = 6.0 * 2.0 * c * kmax * wmax;
    for (double r : row)
        w2 = std::max(w2, r);
    StabilityEstimate e;
    e.omega_max = std::sqrt(w2);
    e.dt_limit = 2.0 / e.omega_max;
    return e;
}

inline StabilityEstimate estimate_stability(const Snapshot& s, const PairLaw& law,
                                            const StabilityRows& rows) {
    return law.visit([&](const auto& l) { return estimate_stability(s, l, rows); });
}

template <class Law> StabilityEstimate estimate_stability(const Snapshot& s, const Law& law) {
    return estimate_stability(s, law, plain_rows(s));
}

} // namespace grains
