#include "time_step.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "model/stability.hpp"

namespace grains {

StabilityEstimate estimate_body_stability(const State& st, const LinearSpring& law) {
    const Snapshot s = st.snapshot();
    const std::size_t n = s.size();
    const RigidBodies& rb = st.bodies;
    // owner[i]: the row of site i (its core); w[i]: that body's largest site inverse mass.
    std::vector<std::size_t> owner(n);
    std::vector<double> w(n);
    for (std::size_t i = 0; i < n; ++i) {
        owner[i] = i;
        w[i] = st.inv_mass[i];
    }
    for (std::size_t b = 0; b < rb.size(); ++b) {
        const std::size_t i0 = rb.first[b], end = i0 + rb.count[b];
        double r2 = 0.0;
        for (std::size_t k = i0 + 1; k < end; ++k)
            r2 = std::max(r2, rb.ox[k] * rb.ox[k] + rb.oy[k] * rb.oy[k]);
        const double wb = st.inv_mass[i0] + r2 / rb.inertia[b];
        for (std::size_t k = i0; k < end; ++k) {
            owner[k] = i0;
            w[k] = wb;
        }
    }
    const double c = 0.5 * (1.0 + std::sqrt(2.0));
    std::vector<double> row(n, 0.0);
    double kmax = 0.0, wmax = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        kmax = std::max(kmax, law.stiffness(s.diameter[i], s.diameter[i]));
        wmax = std::max(wmax, w[i]);
    }
    for_each_pair_contact(s, [&](const PairContact& p) {
        const std::size_t a = owner[p.i], b = owner[p.j];
        if (a == b)
            return; // sites of one body do not interact
        const double k = c * (law.stiffness(p.r, p.s) + std::abs(law.force_divr(p.r, p.s)));
        const double off = k * std::sqrt(w[a] * w[b]);
        row[a] += k * w[a] + off;
        row[b] += k * w[b] + off;
    });
    for_each_wall_contact(s, [&](std::size_t i, const WallContact& wc) {
        row[owner[i]] += wall_ghost_stiffness(law, wc, s.diameter[i]) * w[i];
    });
    double w2 = 6.0 * 2.0 * c * kmax * wmax;
    for (double r : row)
        w2 = std::max(w2, r);
    StabilityEstimate e;
    e.omega_max = std::sqrt(w2);
    e.dt_limit = 2.0 / e.omega_max;
    return e;
}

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
