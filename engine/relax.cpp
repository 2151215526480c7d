#include "relax.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "simulation.hpp"

namespace grains {

RelaxResult relax_at_delta(Simulation& sim, const std::vector<double>& sigma0, int grain,
                           double delta, bool include_walls, const FireParams& fire) {
    State& st = sim.state();
    if (grain < 0) {
        for (std::size_t i = 0; i < st.size(); ++i)
            st.diameter[i] = sigma0[i] * (1.0 + delta);
    } else {
        st.diameter = sigma0;
        st.diameter[static_cast<std::size_t>(grain)] *= 1.0 + delta;
    }
    sim.invalidate_structure(); // diameters changed
    const FireResult fr = fire_minimize(sim, fire);
    RelaxResult r;
    r.delta = delta;
    r.fire_steps = fr.steps;
    r.max_force = fr.max_force;
    r.converged = fr.converged;
    r.pressure = sim.pressure(sim.measure(), include_walls);
    return r;
}

RelaxResult relax_to_pressure(Simulation& sim, const PressureTarget& t, FireParams fire) {
    if (!(t.pressure > 0.0))
        throw std::invalid_argument("target pressure must be > 0");
    const std::vector<double> sigma0 = sim.state().diameter;
    // Units: force eps/sigma, pressure eps/sigma^2 (sigma: the largest diameter). For
    // eps = sigma = 1 these factors are exactly 1.
    double sigma = 0.0;
    for (double d : sigma0)
        sigma = std::max(sigma, d);
    const double f_unit = sim.law().eps / sigma, p_unit = f_unit / sigma;
    // Forces scale with the pressure: ask FIRE for a residual far below the contact forces.
    const double floor = 1e-15 * f_unit;
    fire.force_tol = std::max(floor, std::min(fire.force_tol * f_unit, 1e-9 * t.pressure * sigma));
    const double rel_tol = std::max(t.rel_tol, floor / (t.pressure * sigma));
    // Linear springs near contact: p ~ sqrt(3) Delta for the triangular lattice (all grains).
    const double n = static_cast<double>(sim.state().size());
    const double p_red = t.pressure / p_unit;
    double delta = t.grain < 0 ? p_red / std::sqrt(3.0) : n * p_red / std::sqrt(3.0);
    RelaxResult r;
    long fire_steps = 0;
    double lo = 0.0, hi = -1.0; // bracket in delta once found
    for (int it = 1; it <= t.max_iterations; ++it) {
        fire.max_steps = std::min(fire.max_steps, t.max_fire_steps - fire_steps);
        if (fire.max_steps <= 0) {
            std::ostringstream msg;
            msg << "pressure " << t.pressure << " not reached within the budget of "
                << t.max_fire_steps << " FIRE steps (" << it - 1 << " trial sizes, last Delta "
                << r.delta << ", p " << r.pressure << ")";
            throw std::runtime_error(msg.str());
        }
        r = relax_at_delta(sim, sigma0, t.grain, delta, t.include_walls, fire);
        fire_steps += r.fire_steps;
        r.iterations = it;
        r.fire_steps = fire_steps;
        r.rel_tol = rel_tol;
        if (t.on_iteration)
            t.on_iteration(it, delta, r.pressure, fire_steps);
        const double ratio = r.pressure / t.pressure;
        if (std::abs(ratio - 1.0) < rel_tol && r.converged) {
            r.converged = true;
            return r;
        }
        if (ratio < 1.0)
            lo = std::max(lo, delta);
        else
            hi = hi < 0.0 ? delta : std::min(hi, delta);
        // Secant through the origin (p is nearly linear in Delta), kept inside the bracket.
        double next = ratio > 0.0 ? delta / ratio : 2.0 * delta;
        if (hi > 0.0 && (next <= lo || next >= hi))
            next = 0.5 * (lo + hi);
        if (!(ratio > 0.0) && hi < 0.0)
            next = 2.0 * delta;
        if (delta > 0.5 || (hi > 0.0 && hi - lo < 1e-15 * hi))
            break;
        delta = next;
    }
    std::ostringstream msg;
    msg << "pressure " << t.pressure << " not reached by inflating "
        << (t.grain < 0 ? "all grains" : "grain " + std::to_string(t.grain)) << ": got "
        << r.pressure << " at Delta sigma/sigma = " << r.delta << " (relative tolerance " << rel_tol
        << (r.converged ? "" : ", FIRE did not converge") << ")";
    r.converged = false;
    throw std::runtime_error(msg.str());
}

} // namespace grains
