#include "time_step.hpp"

#include <algorithm>
#include <cmath>

#include "model/stability.hpp"

namespace grains {

TimeStepResult choose_time_step(const TimeStepParams& p, const Snapshot& s,
                                const LinearSpring& law) {
    using Reason = TimeStepRefusal::Reason;
    const StabilityEstimate e = estimate_stability(s, law);
    TimeStepResult r;
    TimeStepChoice& c = r.choice;
    c.dt_limit = e.dt_limit;
    c.omega_max_estimate = e.omega_max;
    // Exact damping is stable for any b, but the splitting misstates overdamped motion once
    // (b / m) dt is large: keep it below 2 (automatic dt: below 0.5).
    double mmin = s.mass.empty() ? 1.0 : s.mass[0];
    for (double m : s.mass)
        mmin = std::min(mmin, m);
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
