#pragma once
// The MD time step: a requested one checked against the stability limit, or an automatic one
// (a fraction of the limit, the damping resolved, a whole number of steps per drive period).
// Plain numbers in, a choice or a refusal with its numbers out: callers word the error.
#include "model/snapshot.hpp"
#include "model/stability.hpp"
#include "state.hpp"

namespace grains {

struct TimeStepParams {
    double dt = 0.0;            // requested step; 0: automatic
    double dt_safety = 0.1;     // automatic step as a fraction of the stability limit
    double damping = 0.0;       // b in F = -b v
    bool drive = false;         // a drive at omega: whole number of steps per period
    double omega = 0.0;         // drive angular frequency (> 0 when drive)
    int steps_per_period = 256; // at least this many steps per drive period
};

struct TimeStepChoice {
    double dt = 0.0;
    double dt_limit = 0.0; // 2 / omega_max
    double omega_max_estimate = 0.0;
};

struct TimeStepRefusal {
    enum class Reason {
        none,
        overdamped,         // requested dt with (b/m_min) dt above 2: bound = 2 m_min / b
        above_limit,        // requested dt at or above dt_limit: bound = dt_limit
        damping_too_strong, // m_min / (2 b) below 1e-9 of scale: bound = m_min / (2 b)
        unusable,           // the automatic step is zero, subnormal or not finite
    };
    Reason reason = Reason::none;
    double dt = 0.0;    // the step refused
    double bound = 0.0; // the limit it broke (see Reason)
    double ratio = 0.0; // overdamped: (b/m_min) dt
    double scale = 0.0; // damping_too_strong: the shortest time, dt_limit or the drive period
};

struct TimeStepResult {
    TimeStepChoice choice; // filled even when refused (dt: the step refused)
    TimeStepRefusal refusal;
    bool ok() const { return refusal.reason == TimeStepRefusal::Reason::none; }
};

// The rows of a State whose composite bodies are rigid (estimate_stability's StabilityRows): a
// body's sites share the row of its core with w = 1/M + r_max^2 / I, so the knob-knob
// stiffness (~42 eps/sigma^2) and the lightest inertia set the limit.
StabilityRows stability_rows(const State& st);
template <class Law> StabilityEstimate estimate_stability(const State& st, const Law& law) {
    return estimate_stability(st.snapshot(), law, stability_rows(st));
}

// The one time-step choice, from the stability estimate and the lightest mass: every command's.
TimeStepResult choose_time_step(const TimeStepParams& p, const StabilityEstimate& e, double m_min);

} // namespace grains
