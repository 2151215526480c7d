#pragma once
// Contacts of a snapshot (pairs with overlap > 0 and grain-wall ghost contacts), and the
// quantities defined on them: energy, virial pressure, packing fraction.
// Serial; used by the analysis layer and for reports. The engine's hot loop has its own kernel
// built on the same evaluator.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "cell_grid.hpp"
#include "pair_law.hpp"
#include "snapshot.hpp"
#include "walls.hpp"

namespace grains {

struct PairContact {
    std::size_t i, j;
    double dx, dy, r, s; // r_i - r_j (minimum image), distance, contact distance
};

inline double max_diameter(const Snapshot& s) {
    double m = 0.0;
    for (double d : s.diameter)
        m = std::max(m, d);
    return m;
}

// Calls f(PairContact) once per touching pair i < j.
template <class F> void for_each_pair_contact(const Snapshot& s, F&& f) {
    const std::size_t n = s.size();
    if (n == 0)
        return;
    CellGrid grid;
    grid.build(
        s.box, max_diameter(s), n, [&](std::size_t i) { return s.px(i); },
        [&](std::size_t i) { return s.py(i); });
    for (std::size_t i = 0; i < n; ++i) {
        grid.for_each_candidate(i, [&](std::size_t j) {
            if (j <= i)
                return;
            const double dx = s.dx(i, j), dy = s.dy(i, j);
            const double sij = 0.5 * (s.diameter[i] + s.diameter[j]);
            const double r2 = dx * dx + dy * dy;
            if (r2 < sij * sij)
                f(PairContact{i, j, dx, dy, std::sqrt(r2), sij});
        });
    }
}

// The first touching pair {i, j} (i < j) for which listed(i, j) is false, or {-1, -1}: the
// brute-force check of a neighbour list or contact network against a fresh cell grid.
template <class Listed>
std::pair<long, long> first_unlisted_pair_contact(const Snapshot& s, Listed&& listed) {
    std::pair<long, long> missed{-1, -1};
    for_each_pair_contact(s, [&](const PairContact& c) {
        if (missed.first < 0 && !listed(c.i, c.j))
            missed = {static_cast<long>(c.i), static_cast<long>(c.j)};
    });
    return missed;
}

// Calls f(i, WallContact) for each grain-wall contact.
template <class F> void for_each_wall_contact(const Snapshot& s, F&& f) {
    for (std::size_t i = 0; i < s.size(); ++i)
        for_each_wall_contact(s.box, s.py(i), s.diameter[i],
                              [&](const WallContact& c) { f(i, c); });
}

struct ContactSummary {
    std::size_t n_pair_contacts = 0;
    std::size_t n_wall_contacts = 0;
    double energy = 0.0;
    double pressure = 0.0;          // -dE/dA: virial over the cell area, wall contacts included
    double pressure_no_walls = 0.0; // pair contacts only
    // Virial stress (compression positive), wall contacts included: p = (xx + yy) / 2.
    double stress_xx = 0.0, stress_yy = 0.0, stress_xy = 0.0;
    // Total force the grains push on each wall with (>= 0).
    double wall_force_bottom = 0.0, wall_force_top = 0.0;
    std::size_t n_contacts() const { return n_pair_contacts + n_wall_contacts; }
};

template <class Law> ContactSummary summarize_contacts(const Snapshot& s, const Law& law) {
    ContactSummary out;
    double vir_pairs = 0.0, vir_walls = 0.0, sxx = 0.0, syy = 0.0, sxy = 0.0;
    for_each_pair_contact(s, [&](const PairContact& c) {
        ++out.n_pair_contacts;
        out.energy += law.energy(c.r, c.s);
        const double f = law.force(c.r, c.s);
        vir_pairs += c.r * f;
        const double fr = f / c.r;
        sxx += fr * c.dx * c.dx;
        syy += fr * c.dy * c.dy;
        sxy += fr * c.dx * c.dy;
    });
    for_each_wall_contact(s, [&](std::size_t i, const WallContact& c) {
        ++out.n_wall_contacts;
        out.energy += wall_ghost_energy(law, c, s.diameter[i]);
        const double w = wall_ghost_virial(law, c, s.diameter[i]);
        vir_walls += w;
        syy += w; // the ghost force and the distance both lie along y
        (c.normal > 0 ? out.wall_force_bottom : out.wall_force_top) +=
            law.force(c.gap, s.diameter[i]);
    });
    const double a = s.box.area();
    out.pressure = (vir_pairs + vir_walls) / (2.0 * a);
    out.pressure_no_walls = vir_pairs / (2.0 * a);
    out.stress_xx = sxx / a;
    out.stress_yy = syy / a;
    out.stress_xy = sxy / a;
    return out;
}

inline ContactSummary summarize_contacts(const Snapshot& s, const PairLaw& law) {
    return law.visit([&](const auto& l) { return summarize_contacts(s, l); });
}

inline double packing_fraction(const Snapshot& s) {
    double a = 0.0;
    for (double d : s.diameter)
        a += M_PI * d * d / 4.0;
    return a / s.box.area();
}

// The fraction of the box the grains cover, each overlap counted once: the disks' areas less
// the part of each beyond a wall (a circular segment) and each touching pair's lens. Exact while
// no three grains, nor two grains and a wall, share a point, which holds while every overlap is
// below 13% of the contact distance (three hexagonal neighbours first share one at 2/sqrt(3) - 1
// of the radius); NaN beyond that, rather than a number that is not the area.
inline double covered_fraction(const Snapshot& s) {
    double a = 0.0;
    for (double d : s.diameter)
        a += M_PI * d * d / 4.0;
    bool exact = true;
    for_each_wall_contact(s, [&](std::size_t i, const WallContact& c) {
        const double r = 0.5 * s.diameter[i], h = 0.5 * c.gap; // centre to wall
        exact = exact && h > (1.0 - 0.13) * r;
        a -= r * r * std::acos(h / r) - h * std::sqrt(r * r - h * h);
    });
    for_each_pair_contact(s, [&](const PairContact& c) {
        const double r1 = 0.5 * s.diameter[c.i], r2 = 0.5 * s.diameter[c.j], d = c.r;
        exact = exact && d > (1.0 - 0.13) * c.s;
        const double k = std::sqrt(
            std::max(0.0, (-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2)));
        a -=
            r1 * r1 * std::acos(std::clamp((d * d + r1 * r1 - r2 * r2) / (2 * d * r1), -1.0, 1.0)) +
            r2 * r2 * std::acos(std::clamp((d * d + r2 * r2 - r1 * r1) / (2 * d * r2), -1.0, 1.0)) -
            0.5 * k;
    });
    return exact ? a / s.box.area() : std::nan("");
}

} // namespace grains
