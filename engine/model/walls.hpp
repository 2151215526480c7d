#pragma once
// Flat walls at y = 0 and y = Ly through mirror ghosts: a grain of diameter
// sigma at distance d from a wall has energy U(2d)/2 with contact distance sigma, and feels the
// ghost pair's force -U'(2d) along the wall normal. Its Hessian is yy only: 2 U''(2d).
// Its virial is F d, not F 2d: under affine scaling d -> lambda d and dE/dlambda = -F d, because
// the grain owns only half of the ghost pair's energy.
#include "box.hpp"

namespace grains {

struct WallContact {
    double gap = 0.0;    // ghost separation r = 2d
    double normal = 0.0; // +1 bottom wall (force pushes up), -1 top wall
};

// Whether a grain of diameter sigma at height y touches the bottom or the top wall (the tests
// of for_each_wall_contact, branch-free so that a loop over grains vectorises).
inline bool touches_a_wall(double Ly, double y, double sigma) {
    return (2.0 * y < sigma) | (2.0 * (Ly - y) < sigma);
}

// Calls f(WallContact) for each wall the grain touches (at most two in a very thin cell).
template <class F>
inline void for_each_wall_contact(const Box& box, double y, double sigma, F&& f) {
    if (!box.has_walls())
        return;
    const double r_bottom = 2.0 * y;
    if (r_bottom < sigma)
        f(WallContact{r_bottom, +1.0});
    const double r_top = 2.0 * (box.Ly - y);
    if (r_top < sigma)
        f(WallContact{r_top, -1.0});
}

// Wall energy U(2d)/2, force along y on the grain, and virial term d * (-U'(2d)) = -dE/dlambda.
template <class Law>
inline double wall_ghost_energy(const Law& law, const WallContact& c, double sigma) {
    return 0.5 * law.energy(c.gap, sigma);
}
template <class Law>
inline double wall_ghost_force(const Law& law, const WallContact& c, double sigma) {
    return c.normal * law.force(c.gap, sigma);
}
template <class Law>
inline double wall_ghost_virial(const Law& law, const WallContact& c, double sigma) {
    return 0.5 * c.gap * law.force(c.gap, sigma);
}
template <class Law>
inline double wall_ghost_stiffness(const Law& law, const WallContact& c, double sigma) {
    return 2.0 * law.stiffness(c.gap, sigma);
}

} // namespace grains
