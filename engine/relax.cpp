#include "relax.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "body_state.hpp"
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
    r.pressure = virial_pressure(sim.state(), sim.compute_forces_and_totals(), include_walls);
    return r;
}

namespace {

// Pressure reached after resizing to `delta` and relaxing, with the running FIRE step count.
struct Probe {
    double delta = 0.0;
    double pressure = 0.0;
};

[[noreturn]] void not_reached(const PressureTarget& t, const RelaxResult& r, const char* why) {
    std::ostringstream msg;
    msg << "pressure " << t.pressure << " eps/sigma^2 not reached by inflating "
        << (t.grain < 0 ? "all grains" : "grain " + std::to_string(t.grain)) << ": " << why
        << " (last: p = " << r.pressure << " eps/sigma^2 at Delta sigma/sigma = " << r.delta
        << "; relative tolerance " << r.rel_tol << ")";
    throw std::runtime_error(msg.str());
}

} // namespace

RelaxResult relax_to_pressure(Simulation& sim, const PressureTarget& t, FireParams fire) {
    if (!(t.pressure > 0.0) || !std::isfinite(t.pressure))
        throw std::invalid_argument("target pressure must be finite and > 0");
    const std::vector<double> sigma0 = sim.state().diameter;
    // Units: force eps/sigma, pressure eps/sigma^2 (sigma: the largest diameter). For
    // eps = sigma = 1 these factors are exactly 1.
    double sigma = 0.0;
    for (double d : sigma0)
        sigma = std::max(sigma, d);
    const double f_unit = sim.forces().law().eps / sigma, p_unit = f_unit / sigma;
    // Forces scale with the pressure: ask FIRE for a residual far below the contact forces.
    const double floor = 1e-15 * f_unit;
    fire.force_tol = std::max(floor, std::min(fire.force_tol * f_unit, 1e-9 * t.pressure * sigma));
    // Below p ~ 1e-9 eps/sigma^2 that floor limits how well the pressure is resolved.
    const double rel_tol = std::max(t.rel_tol, floor / (t.pressure * sigma));
    // Linear springs near contact: p ~ sqrt(3) Delta for the triangular lattice (all grains),
    // N times less per unit Delta for one grain. Only a first guess: the bracket does the rest.
    const double n = static_cast<double>(sim.state().size());
    const double p_red = t.pressure / p_unit;
    const double guess = t.grain < 0 ? p_red / std::sqrt(3.0) : n * p_red / std::sqrt(3.0);
    // Inflation beyond doubling the diameter is not a pressure protocol any more.
    const double delta_max = 1.0;
    long fire_steps = 0;
    int it = 0;
    RelaxResult r;
    r.rel_tol = rel_tol;
    auto probe = [&](double delta) {
        // A bounded budget over all trial sizes, then a clear error.
        fire.max_steps = std::min(fire.max_steps, t.max_fire_steps - fire_steps);
        if (fire.max_steps <= 0) {
            std::ostringstream why;
            why << "the budget of " << t.max_fire_steps << " FIRE steps is spent after " << it
                << " trial sizes";
            not_reached(t, r, why.str().c_str());
        }
        r = relax_at_delta(sim, sigma0, t.grain, delta, t.include_walls, fire);
        fire_steps += r.fire_steps;
        r.iterations = ++it;
        r.fire_steps = fire_steps;
        r.rel_tol = rel_tol;
        if (t.on_iteration)
            t.on_iteration(it, delta, r.pressure, fire_steps);
        if (!r.converged) { // an unrelaxed pressure would steer the bracket wrong: say so
            std::ostringstream why;
            if (fire_steps >= t.max_fire_steps)
                why << "the budget of " << t.max_fire_steps << " FIRE steps is spent after " << it
                    << " trial sizes";
            else
                why << "FIRE did not relax the packing at Delta sigma/sigma = " << delta
                    << " (largest force " << r.max_force << " after " << fire_steps
                    << " FIRE steps in all)";
            not_reached(t, r, why.str().c_str());
        }
        return Probe{delta, r.pressure};
    };
    auto done = [&](const Probe& p) {
        return r.converged && std::abs(p.pressure / t.pressure - 1.0) < rel_tol;
    };

    // Inflation only raises the pressure: a packing already above the target cannot reach it.
    const double p_entry =
        virial_pressure(sim.state(), sim.compute_forces_and_totals(), t.include_walls);
    if (p_entry > t.pressure * (1.0 + rel_tol)) {
        r.pressure = p_entry;
        not_reached(t, r, "the packing is already above it on entry; inflation cannot lower it");
    }
    // 1. Bracket: lo below the target, hi above it. Delta = 0 is below (checked above); secant
    //    steps through the origin, widened so they overshoot.
    Probe lo{0.0, 0.0}, hi{-1.0, 0.0};
    double delta = std::min(guess, delta_max);
    while (hi.delta < 0.0) {
        if (it >= t.max_iterations)
            not_reached(t, r, "iteration budget spent while bracketing");
        const Probe p = probe(delta);
        if (done(p))
            return r;
        if (p.pressure < t.pressure) {
            lo = p;
            if (delta >= delta_max)
                not_reached(t, r, "above what inflation to Delta sigma/sigma = 1 reaches");
            const double secant =
                p.pressure > 0.0 ? 1.25 * delta * t.pressure / p.pressure : 4.0 * delta;
            delta = std::min(delta_max, std::clamp(secant, 1.05 * delta, 4.0 * delta));
        } else {
            hi = p;
        }
    }
    // 2. Illinois regula falsi inside the bracket, bisection when a step leaves its middle.
    int side = 0;
    double f_lo = lo.pressure - t.pressure, f_hi = hi.pressure - t.pressure;
    while (true) {
        if (it >= t.max_iterations)
            not_reached(t, r, "iteration budget spent in the bracket");
        if (hi.delta - lo.delta <= 1e-12 * hi.delta) {
            std::ostringstream why;
            why << "the relaxed pressure jumps at Delta sigma/sigma = " << lo.delta
                << ": just below it the packing relaxes to p = " << lo.pressure
                << ", just above to " << hi.pressure
                << ", and none between (beyond a stability limit the rows slide, and the "
                   "pressure can fall as the grains inflate, below one reached at a smaller "
                   "Delta)";
            not_reached(t, r, why.str().c_str());
        }
        double next = (lo.delta * f_hi - hi.delta * f_lo) / (f_hi - f_lo);
        const double w = hi.delta - lo.delta;
        if (!(next > lo.delta + 0.01 * w && next < hi.delta - 0.01 * w))
            next = 0.5 * (lo.delta + hi.delta);
        const Probe p = probe(next);
        if (done(p))
            return r;
        const double f = p.pressure - t.pressure;
        if (f < 0.0) {
            lo = p;
            f_lo = f;
            if (side == -1)
                f_hi *= 0.5;
            side = -1;
        } else {
            hi = p;
            f_hi = f;
            if (side == +1)
                f_lo *= 0.5;
            side = +1;
        }
    }
}

} // namespace grains
