#pragma once
// The driven grain: x_g(t) = x_g^0 + A sin(omega (t - t0)), prescribed rather than integrated
// (paper Eq. drive). Its y either follows the forces (the same damped velocity Verlet as the
// other grains) or is held where it was when the drive started.
#include <cmath>
#include <cstddef>

#include "state.hpp"

namespace grains {

struct Drive {
    int grain = -1;
    double amplitude = 0.0;
    double omega = 0.0;
    double t0 = 0.0;
    bool hold_y = false; // hold the driven grain's y at its value when the drive starts
};

class PrescribedMotion {
  public:
    bool active() const { return drive_.grain >= 0; }
    const Drive& drive() const { return drive_; }
    std::size_t grain() const { return static_cast<std::size_t>(drive_.grain); }

    // Starts the drive at time t: the grain moves to its prescribed position at once.
    void start(const Drive& d, State& st, double t);
    void stop() { drive_ = Drive{}; }

    // The opening pass for the driven grain at the step ending at time t (dh: its damping
    // factor, or none): y kicked and drifted (or held), x and vx set. Returns its squared
    // displacement from (ux_ref, uy_ref).
    double kick_drift(State& st, bool pending, double t, double hdt, double dt, const double* dh,
                      const double* ux_ref, const double* uy_ref);
    // The closing kick of y (x and vx are already those of time t).
    void kick(State& st, double hdt, const double* dh) const;

  private:
    void place(State& st, double t);

    Drive drive_;
    double y_hold_ = 0.0;
    double t_ = 0.0, sin_ = 0.0, cos_ = 1.0;
};

// Inline: the driven device calls these every step.
inline void PrescribedMotion::place(State& st, double t) {
    const std::size_t g = grain();
    if (t != t_) { // one sincos per step
        const double ph = drive_.omega * (t - drive_.t0);
        sin_ = std::sin(ph);
        cos_ = std::cos(ph);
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
                                           const double* dh, const double* ux_ref,
                                           const double* uy_ref) {
    const std::size_t g = grain();
    if (!drive_.hold_y) { // the same operations as the Verlet method's opening pass
        const double im = st.inv_mass[g], fy = st.fy[g];
        double vyi = st.vy[g];
        if (pending) {
            vyi = vyi + hdt * im * fy;
            if (dh)
                vyi *= dh[g];
        }
        if (dh)
            vyi *= dh[g];
        vyi += hdt * im * fy;
        st.uy[g] = st.uy[g] + dt * vyi;
        st.vy[g] = vyi;
    }
    place(st, t);
    const double ddx = st.ux[g] - ux_ref[g], ddy = st.uy[g] - uy_ref[g];
    return ddx * ddx + ddy * ddy;
}

inline void PrescribedMotion::kick(State& st, double hdt, const double* dh) const {
    if (drive_.hold_y)
        return;
    const std::size_t g = grain();
    double vyi = st.vy[g] + hdt * st.inv_mass[g] * st.fy[g];
    if (dh)
        vyi *= dh[g];
    st.vy[g] = vyi;
}

} // namespace grains
