#pragma once
// FIRE energy minimisation (Bitzek et al., PRL 97, 170201 (2006)) to a force tolerance, on the
// engine's own force kernel. Unit masses: a minimiser needs no inertia, and unit masses keep it
// fast at any mass ratio.
#include <cstddef>

namespace grains {

class Simulation;

struct FireParams {
    double force_tol = 1e-14; // largest force component at convergence
    long max_steps = 2000000;
    double dt_start = 0.0; // 0: from the stiffness (0.1 of the unit-mass stability limit)
    double dt_max_factor = 10.0;
    int n_min = 5;
    double f_inc = 1.1, f_dec = 0.5, alpha_start = 0.1, f_alpha = 0.99;
};

struct FireResult {
    bool converged = false;
    long steps = 0;
    double max_force = 0.0;
    double energy = 0.0;
};

// Minimises the energy of sim's state in place; velocities are zero on return.
FireResult fire_minimize(Simulation& sim, const FireParams& p = {});

} // namespace grains
