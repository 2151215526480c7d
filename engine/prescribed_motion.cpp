#include "prescribed_motion.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace grains {

void PrescribedMotion::start(const Drive& d, State& st, double t) {
    if (d.grain < 0 || static_cast<std::size_t>(d.grain) >= st.size())
        throw std::invalid_argument("drive grain " + std::to_string(d.grain) + " out of range");
    drive_ = d;
    t_ = std::numeric_limits<double>::quiet_NaN();
    y_hold_ = st.uy[grain()];
    place(st, t);
}

void PrescribedMotion::place(State& st, double t) {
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

double PrescribedMotion::kick_drift(State& st, bool pending, double t, double hdt, double dt,
                                    const double* dh, const double* ux_ref, const double* uy_ref) {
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

void PrescribedMotion::kick(State& st, double hdt, const double* dh) const {
    if (drive_.hold_y)
        return;
    const std::size_t g = grain();
    double vyi = st.vy[g] + hdt * st.inv_mass[g] * st.fy[g];
    if (dh)
        vyi *= dh[g];
    st.vy[g] = vyi;
}

} // namespace grains
