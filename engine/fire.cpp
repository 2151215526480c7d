#include "fire.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "simulation.hpp"

namespace grains {

namespace {
double max_force_component(const State& st) {
    double m = 0.0;
    for (std::size_t i = 0; i < st.size(); ++i)
        m = std::max({m, std::abs(st.fx[i]), std::abs(st.fy[i])});
    return m;
}
} // namespace

FireResult fire_minimize(Simulation& sim, const FireParams& p) {
    const auto t_start = std::chrono::steady_clock::now();
    const Timings before = sim.timings();
    State& st = sim.state();
    if (!st.bodies.empty()) // it would move knob sites apart from their cores
        throw std::logic_error("FIRE does not minimise rigid bodies yet");
    const std::size_t n = st.size();
    double kmax = 0.0;
    for (double d : st.diameter)
        kmax = std::max(kmax, sim.forces().law().visit([d](const auto& l) {
            return l.stability_stiffness(d);
        }) * 2.0);
    // Unit-mass stability limit ~ 2 / sqrt(8 kmax) (six contacts plus a wall).
    const double dt0 = p.dt_start > 0.0 ? p.dt_start : 0.2 / std::sqrt(8.0 * kmax);
    const double dt_max = p.dt_max_factor * dt0;
    double dt = dt0, alpha = p.alpha_start;
    int since_negative = 0;
    std::fill(st.vx.begin(), st.vx.end(), 0.0);
    std::fill(st.vy.begin(), st.vy.end(), 0.0);
    double extent = 0.0; // largest coordinate: sets the rounding floor of the forces
    for (std::size_t i = 0; i < n; ++i)
        extent = std::max({extent, std::abs(st.xr[i] + st.ux[i]), std::abs(st.yr[i] + st.uy[i])});
    const double floor = p.floor_factor * 0.5 * kmax * extent * 2.220446049250313e-16;
    double best = std::numeric_limits<double>::infinity();
    long best_step = 0;
    sim.compute_forces();
    FireResult res;
    for (res.steps = 0; res.steps < p.max_steps; ++res.steps) {
        res.max_force = max_force_component(st);
        if (!std::isfinite(res.max_force))
            break;
        if (res.max_force < p.force_tol) {
            res.converged = true;
            break;
        }
        if (res.max_force < best) {
            best = res.max_force;
            best_step = res.steps;
        } else if (best < floor && res.steps - best_step > p.stall_steps) {
            res.converged = true;
            res.at_rounding_floor = true;
            break;
        }
        if (p.on_progress && res.steps > 0 && res.steps % p.progress_every == 0)
            p.on_progress(res.steps, res.max_force);
        double P = 0.0, vv = 0.0, ff = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            P += st.fx[i] * st.vx[i] + st.fy[i] * st.vy[i];
            vv += st.vx[i] * st.vx[i] + st.vy[i] * st.vy[i];
            ff += st.fx[i] * st.fx[i] + st.fy[i] * st.fy[i];
        }
        if (P > 0.0) {
            const double scale = ff > 0.0 ? alpha * std::sqrt(vv / ff) : 0.0;
            for (std::size_t i = 0; i < n; ++i) {
                st.vx[i] = (1.0 - alpha) * st.vx[i] + scale * st.fx[i];
                st.vy[i] = (1.0 - alpha) * st.vy[i] + scale * st.fy[i];
            }
            if (++since_negative > p.n_min) {
                dt = std::min(dt * p.f_inc, dt_max);
                alpha *= p.f_alpha;
            }
        } else {
            since_negative = 0;
            dt *= p.f_dec;
            alpha = p.alpha_start;
            std::fill(st.vx.begin(), st.vx.end(), 0.0);
            std::fill(st.vy.begin(), st.vy.end(), 0.0);
        }
        // Semi-implicit Euler with unit masses (FIRE 2.0 integrator).
        for (std::size_t i = 0; i < n; ++i) {
            st.vx[i] += dt * st.fx[i];
            st.vy[i] += dt * st.fy[i];
            st.ux[i] += dt * st.vx[i];
            st.uy[i] += dt * st.vy[i];
        }
        sim.compute_forces();
    }
    std::fill(st.vx.begin(), st.vx.end(), 0.0);
    std::fill(st.vy.begin(), st.vy.end(), 0.0);
    res.energy = sim.compute_forces_and_totals().energy;
    sim.add_minimiser_time(seconds_since(t_start), sim.timings() - before);
    return res;
}

} // namespace grains
