#include "rigid_body_method.hpp"

#include "max_displacement.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "body_state.hpp"

namespace grains {

void RigidBodyMethod::set_damping(double b) {
    if (!(b >= 0.0) || !std::isfinite(b))
        throw std::invalid_argument("damping b must be >= 0 and finite");
    damping_ = b;
}

void RigidBodyMethod::set_rotational_damping(double b_rot) {
    if (!(b_rot >= 0.0) || !std::isfinite(b_rot))
        throw std::invalid_argument("rotational damping must be >= 0 and finite");
    rot_damping_ = b_rot;
}

void RigidBodyMethod::prepare(const State& st, const Exec& ex, double dt) {
    dt_ = dt;
    hdt_ = 0.5 * dt;
    const RigidBodies& rb = st.bodies;
    const std::size_t nb = rb.size();
    damp_half_.clear();
    spin_half_.clear();
    if (damping_ > 0.0)
        for (std::size_t b = 0; b < nb; ++b)
            damp_half_.push_back(std::exp(-damping_ * hdt_ * st.inv_mass[rb.first[b]]));
    if (rot_damping_ > 0.0)
        for (std::size_t b = 0; b < nb; ++b)
            spin_half_.push_back(std::exp(-rot_damping_ * hdt_ / rb.inertia[b]));
    chunk_d2_.assign(ex.n_chunks(nb), 0.0);
}

void RigidBodyMethod::close_body(State& st, std::size_t b) const {
    RigidBodies& rb = st.bodies;
    const std::size_t i0 = rb.first[b];
    const double im = st.inv_mass[i0];
    double vx = st.vx[i0] + hdt_ * im * rb.fx[b];
    double vy = st.vy[i0] + hdt_ * im * rb.fy[b];
    double w = rb.omega[b] + hdt_ * rb.torque[b] / rb.inertia[b];
    if (!damp_half_.empty()) {
        vx *= damp_half_[b];
        vy *= damp_half_[b];
    }
    if (!spin_half_.empty())
        w *= spin_half_[b];
    st.vx[i0] = vx;
    st.vy[i0] = vy;
    rb.omega[b] = w;
}

double RigidBodyMethod::kick_drift(State& st, const Exec& ex, bool pending, const double* uxr,
                                   const double* uyr) {
    RigidBodies& rb = st.bodies;
    const double dt = dt_, hdt = hdt_;
    // Bodies are independent: chunks over bodies give the same result for any thread count.
    ex.for_chunks(rb.size(), [&](std::size_t cb, std::size_t ce, std::size_t c) {
        MaxDisplacement2 mx;
        for (std::size_t b = cb; b < ce; ++b) {
            sum_body_force(st, b);
            if (pending)
                close_body(st, b);
            const std::size_t i0 = rb.first[b], end = i0 + rb.count[b];
            const double im = st.inv_mass[i0];
            double vx = st.vx[i0], vy = st.vy[i0], w = rb.omega[b];
            if (!damp_half_.empty()) {
                vx *= damp_half_[b];
                vy *= damp_half_[b];
            }
            if (!spin_half_.empty())
                w *= spin_half_[b];
            vx += hdt * im * rb.fx[b];
            vy += hdt * im * rb.fy[b];
            w += hdt * rb.torque[b] / rb.inertia[b];
            st.vx[i0] = vx;
            st.vy[i0] = vy;
            rb.omega[b] = w;
            st.ux[i0] += dt * vx;
            st.uy[i0] += dt * vy;
            rb.theta[b] += dt * w;
            place_body_sites(st, b);
            for (std::size_t k = i0; k < end; ++k) {
                const double ddx = st.ux[k] - uxr[k], ddy = st.uy[k] - uyr[k];
                const double d2 = ddx * ddx + ddy * ddy;
                mx.add(d2);
            }
        }
        chunk_d2_[c] = mx.value();
    });
    double m = 0.0;
    for (double v : chunk_d2_)
        m = v > m ? v : m;
    return m;
}

void RigidBodyMethod::kick(State& st, const Exec& ex) const {
    ex.for_chunks(st.bodies.size(), [&](std::size_t cb, std::size_t ce, std::size_t) {
        for (std::size_t b = cb; b < ce; ++b) {
            sum_body_force(st, b);
            close_body(st, b);
            set_site_velocities(st, b);
        }
    });
}

} // namespace grains
