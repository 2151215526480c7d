#include "time_step.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace grains {

StabilityRows stability_rows(const State& st) {
    const std::size_t n = st.size();
    const RigidBodies& rb = st.bodies;
    StabilityRows r{std::vector<std::size_t>(n), std::vector<double>(n)};
    for (std::size_t i = 0; i < n; ++i) {
        r.owner[i] = i;
        r.inv_mass[i] = st.inv_mass[i];
    }
    for (std::size_t b = 0; b < rb.size(); ++b) {
        const std::size_t i0 = rb.first[b], end = i0 + rb.count[b];
        double r2 = 0.0;
        for (std::size_t k = i0 + 1; k < end; ++k)
            r2 = std::max(r2, rb.ox[k] * rb.ox[k] + rb.oy[k] * rb.oy[k]);
        const double wb = st.inv_mass[i0] + r2 / rb.inertia[b];
        for (std::size_t k = i0; k < end; ++k) {
            r.owner[k] = i0;
            r.inv_mass[k] = wb;
        }
    }
    return r;
}

TimeStepResult choose_time_step(const TimeStepParams& p, const StabilityEstimate& e, double mmin) {
    using Reason = TimeStepRefusal::Reason;
    TimeStepResult r;
    TimeStepChoice& c = r.choice;
    c.dt_limit = e.dt_limit;
    c.omega_max_estimate = e.omega_max;
    // Exact damping is stable for any b, but the splitting misstates overdamped motion once
    // (b / m) dt is large: keep it below 2 (automatic dt: below 0.5).
    const double b = p.damping;
    if (p.dt > 0.0) {
        c.dt = p.dt;
        if (b > 0.0 && p.dt * b / mmin > 2.0) {
            r.refusal = {Reason::overdamped, p.dt, 2.0 * mmin / b, p.dt * b / mmin, 0.0};
            return r;
        }
        if (c.dt >= e.dt_limit)
            r.refusal = {Reason::above_limit, c.dt, e.dt_limit, 0.0, 0.0};
        return r;
    }
    c.dt = p.dt_safety * e.dt_limit;
    if (b > 0.0)
        c.dt = std::min(c.dt, 0.5 * mmin / b);
    if (p.drive) {
        // A whole number of steps per drive period, so omega0 falls on a DFT bin.
        const double period = 2.0 * M_PI / p.omega;
        const double k =
            std::max(static_cast<double>(p.steps_per_period), std::ceil(period / c.dt));
        c.dt = period / k;
    }
    // A damping so strong that its step is far below the limit, or a step that underflows,
    // leaves no run that could finish.
    const double scale = p.drive ? std::min(e.dt_limit, 2.0 * M_PI / p.omega)
                                 : e.dt_limit; // the shortest time of the scene
    if (b > 0.0 && !(0.5 * mmin / b >= 1e-9 * scale)) {
        r.refusal = {Reason::damping_too_strong, c.dt, 0.5 * mmin / b, 0.0, scale};
        return r;
    }
    if (!std::isnormal(c.dt))
        r.refusal = {Reason::unusable, c.dt, 0.0, 0.0, 0.0};
    return r;
}

} // namespace grains
