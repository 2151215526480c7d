#pragma once
// The driven grain: x_g(t) = x_g^0 + A sin(omega (t - t0)), prescribed rather than integrated
// (paper Eq. drive). Its y either follows the forces (the same damped velocity Verlet as the
// other grains) or is held where it was when the drive started.
#include <cmath>
#include <cstddef>

#include "integration_method.hpp"
#include "state.hpp"
#include "verlet_kicks.hpp"

namespace grains {

struct Drive {
    int grain = -1;
    double amplitude = 0.0;
    double omega = 0.0;
    double t0 = 0.0;
    bool hold_y = false; // hold the driven grain's y at its value when the drive starts
};

class PrescribedMotion final : public IntegrationMethod {
  public:
    const char* name() const override { return "the prescribed drive"; }
    bool active() const { return drive_.grain >= 0; }
    // The damping b its grain's y feels, as velocity Verlet applies it.
    void set_damping(double b) { damping_ = b; }
    void begin_run(State& st, ForceField&, const Exec&, double dt) override {
        if (damping_ > 0.0) // as VerletMethod::prepare computes it: the same bits
            dh_ = std::exp(-damping_ * (0.5 * dt) * st.inv_mass[grain()]);
    }
    double step_one(const Step& s) override {
        return kick_drift(s.st, s.pending, s.time, s.hdt, s.dt, s.forces.ux_ref(),
                          s.forces.uy_ref());
    }
    void step_two(const Step& s) override { kick(s.st, s.hdt); }
    const Drive& drive() const { return drive_; }
    std::size_t grain() const { return static_cast<std::size_t>(drive_.grain); }

    // Starts the drive at time t: the grain moves to its prescribed position at once.
    void start(const Drive& d, State& st, double t);
    void stop() { drive_ = Drive{}; }

    // The opening pass for the driven grain at the step ending at time t: y kicked and drifted
    // (or held), x and vx set. Returns its squared displacement from (ux_ref, uy_ref).
    double kick_drift(State& st, bool pending, double t, double hdt, double dt,
                      const double* ux_ref, const double* uy_ref);
    // The closing kick of y (x and vx are already those of time t).
    void kick(State& st, double hdt) const;

  private:
    // The grain at time t, one step dt after the last call (dt = 0: no step, an exact phase).
    void place(State& st, double t, double dt);

    Drive drive_;
    double damping_ = 0.0, dh_ = 1.0;
    double y_hold_ = 0.0;
    double t_ = 0.0, sin_ = 0.0, cos_ = 1.0;
    // From one step to the next the phase turns by omega dt: its sine and cosine follow by a
    // rotation (four multiplies where sin and cos cost about 20 ns a step), anchored to std::sin
    // and std::cos every `anchor_every` steps, when dt changes, and after any jump in time. The
    // rotation's rounding stays below 3e-14 of the amplitude; the rounding of t itself moves
    // either phase by up to omega ulp(t) (tested). A run gives the same bits however it is split
    // into advances.
    static constexpr int anchor_every = 64;
    int since_anchor_ = 0;
    double step_dt_ = 0.0, step_cos_ = 1.0, step_sin_ = 0.0;
};

// Inline: the driven device calls these every step.
inline void PrescribedMotion::place(State& st, double t, double dt) {
    const std::size_t g = grain();
    if (t != t_) {
        const double h = t - t_; // t_ is NaN after a start: no rotation then
        if (dt > 0.0 && dt == step_dt_ && since_anchor_ > 0 && std::abs(h - dt) <= 1e-9 * dt) {
            const double s = sin_ * step_cos_ + cos_ * step_sin_;
            cos_ = cos_ * step_cos_ - sin_ * step_sin_;
            sin_ = s;
            --since_anchor_;
        } else {
            const double ph = drive_.omega * (t - drive_.t0);
            sin_ = std::sin(ph);
            cos_ = std::cos(ph);
            if (dt > 0.0 && dt != step_dt_) {
                step_dt_ = dt;
                step_cos_ = std::cos(drive_.omega * dt);
                step_sin_ = std::sin(drive_.omega * dt);
            }
            since_anchor_ = dt > 0.0 ? anchor_every - 1 : 0;
        }
        t_ = t;
    }
    st.ux[g] = drive_.amplitude * sin_;
    st.vx[g] = drive_.amplitude * drive_.omega * cos_;
    if (drive_.hold_y) {
        st.uy[g] = y_hold_;
        st.vy[g] = 0.0;
    }
}

inline double PrescribedMotion::kick_drift(State& st, bool pending, double t, double hdt, double dt,
                                           const double* ux_ref, const double* uy_ref) {
    const std::size_t g = grain();
    const bool dh = damping_ > 0.0;
    if (!drive_.hold_y) { // the same operations as the Verlet method's opening pass
        const double a = hdt * st.inv_mass[g] * st.fy[g], d = dh ? dh_ : 1.0;
        double vyi = st.vy[g];
        if (pending)
            vyi = dh ? close_half<true>(vyi, a, d) : close_half<false>(vyi, a, d);
        vyi = dh ? open_half<true>(vyi, a, d) : open_half<false>(vyi, a, d);
        st.uy[g] = st.uy[g] + dt * vyi;
        st.vy[g] = vyi;
    }
    place(st, t, dt);
    const double ddx = st.ux[g] - ux_ref[g], ddy = st.uy[g] - uy_ref[g];
    return ddx * ddx + ddy * ddy;
}

inline void PrescribedMotion::kick(State& st, double hdt) const {
    if (drive_.hold_y)
        return;
    const std::size_t g = grain();
    const double a = hdt * st.inv_mass[g] * st.fy[g];
    st.vy[g] =
        damping_ > 0.0 ? close_half<true>(st.vy[g], a, dh_) : close_half<false>(st.vy[g], a, 1.0);
}

} // namespace grains
