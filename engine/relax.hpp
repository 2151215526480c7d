#pragma once
// Set the pressure by inflating grains at a fixed box, then relax: all grains
// (f = 1) or one control grain (f = 1/N). Uniform inflation between walls is not exactly
// force-balanced (rows shift in y), so every trial size is relaxed with FIRE.
#include <cstddef>
#include <functional>
#include <vector>

#include "fire.hpp"

namespace grains {

class Simulation;

struct RelaxResult {
    bool converged = false;
    double delta = 0.0;    // Delta sigma / sigma applied to the resized grains
    double pressure = 0.0; // reached
    int iterations = 0;
    long fire_steps = 0;
    double max_force = 0.0;
    double rel_tol = 0.0; // the relative pressure tolerance that was applied
};

struct PressureTarget {
    double pressure = 0.0;
    bool include_walls = true;
    int grain = -1; // -1: all grains; else only this one
    // Relative tolerance on the pressure; raised where forces are too small to resolve it
    // (below p ~ 1e-9 eps/sigma^2: FIRE's force floor 1e-15 eps/sigma over p sigma).
    double rel_tol = 1e-6;
    int max_iterations = 60;
    long max_fire_steps = 20000000; // budget over all iterations; then a clear error
    // Called after each trial size: (iteration, Delta, pressure reached, FIRE steps so far).
    std::function<void(int, double, double, long)> on_iteration = {};
};

// Finds Delta such that relaxing with sigma_i = sigma_i^0 (1 + Delta) gives the target pressure.
// sigma^0 are the diameters on entry. Throws std::runtime_error if the target is not reachable.
RelaxResult relax_to_pressure(Simulation& sim, const PressureTarget& t, FireParams fire = {});

// Resize (all or one grain) to sigma^0 (1 + delta) and relax; returns the relaxed pressure.
RelaxResult relax_at_delta(Simulation& sim, const std::vector<double>& sigma0, int grain,
                           double delta, bool include_walls, const FireParams& fire);

} // namespace grains
