#pragma once
// FIRE energy minimisation (Bitzek et al., PRL 97, 170201 (2006)) to a force tolerance, on the
// engine's own force kernel. Unit masses: a minimiser needs no inertia, and unit masses keep it
// fast at any mass ratio.
#include <cstddef>
#include <functional>

namespace grains {

class Simulation;

struct FireParams {
    double force_tol = 1e-14; // largest force component at convergence
    long max_steps = 2000000;
    double dt_start = 0.0; // 0: from the stiffness (0.1 of the unit-mass stability limit)
    double dt_max_factor = 10.0;
    int n_min = 5;
    double f_inc = 1.1, f_dec = 0.5, alpha_start = 0.1, f_alpha = 0.99;
    // Rounding floor: forces cannot drop below ~ k ulp(L). Once the largest force is under
    // floor_factor k eps_mach L and has not set a new low for stall_steps steps, the minimum
    // is reached (large lattices never reach force_tol: they stalled for 2e6 steps).
    double floor_factor = 64.0;
    long stall_steps = 50000;
    // Called every progress_every steps with (steps, largest force component).
    std::function<void(long, double)> on_progress = {};
    long progress_every = 10000;
};

struct FireResult {
    bool converged = false;
    bool at_rounding_floor = false; // converged by the stall rule, above force_tol
    long steps = 0;
    double max_force = 0.0;
    double energy = 0.0;
};

// Minimises the energy of sim's state in place; velocities are zero on return.
FireResult fire_minimize(Simulation& sim, const FireParams& p = {});

} // namespace grains
