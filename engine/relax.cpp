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

namespace {

// Pressure reached after resizing to `delta` and relaxing, with the running FIRE step count.
struct Probe {
    double delta = 0.0;
    double pressure = 0.0;
};

[[noreturn]] void not_reached(const PressureTarget& t, const RelaxResult& r, const char* why) {
    std::ostringstream msg;
    msg << "pressure " << t.pressure << " not reached by inflating "
        << (t.grain < 0 ? "all grains" : "grain " + std::to_string(t.grain)) << ": " << why
        << " (last: p = " << r.pressure << " at Delta sigma/sigma = " << r.delta << ")";
    throw std::runtime_error(msg.str());
}

} // namespace

RelaxResult relax_to_pressure(Simulation& sim, const PressureTarget& t, FireParams fire) {
    if (!(t.pressure > 0.0) || !std::isfinite(t.pressure))
        throw std::invalid_argument("target pressure must be finite and > 0");
    const std::vector<double> sigma0 = sim.state().diameter;
    // Forces scale with the pressure: ask FIRE for a residual far below the contact forces.
    fire.force_tol = std::max(1e-15, std::min(fire.force_tol, 1e-9 * t.pressure));
    // Linear springs near contact: p ~ sqrt(3) Delta for the triangular lattice (all grains),
    // N times less per unit Delta for one grain. Only a first guess: the bracket does the rest.
    const double n = static_cast<double>(sim.state().size());
    const double guess =
        t.grain < 0 ? t.pressure / std::sqrt(3.0) : n * t.pressure / std::sqrt(3.0);
    // Inflation beyond doubling the diameter is not a pressure protocol any more.
    const double delta_max = 1.0;
    long fire_steps = 0;
    int it = 0;
    RelaxResult r;
    auto probe = [&](double delta) {
        r = relax_at_delta(sim, sigma0, t.grain, delta, t.include_walls, fire);
        fire_steps += r.fire_steps;
        r.iterations = ++it;
        r.fire_steps = fire_steps;
        return Probe{delta, r.pressure};
    };
    auto done = [&](const Probe& p) {
        return r.converged && std::abs(p.pressure / t.pressure - 1.0) < t.rel_tol;
    };

    // 1. Bracket: lo below the target, hi above it. Delta = 0 is taken as below (grains at or
    //    short of contact on entry); secant steps through the origin, widened so they overshoot.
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
            why << "the pressure jumps from " << lo.pressure << " to " << hi.pressure
                << " at Delta sigma/sigma = " << lo.delta
                << ": the packing changes there (beyond a stability limit, rows slide)";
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
