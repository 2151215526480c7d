#include "verlet_method.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace grains {

void VerletMethod::set_damping(double b) {
    if (!(b >= 0.0) || !std::isfinite(b))
        throw std::invalid_argument("damping b must be >= 0 and finite");
    damping_ = b;
    damp_dt_ = -1.0;
}

void VerletMethod::prepare(const State& st, double dt) {
    dt_ = dt;
    hdt_ = 0.5 * dt;
    const bool damp = damping_ > 0.0;
    if (damp && (damp_dt_ != dt || damp_half_.size() != st.size())) {
        damp_half_.resize(st.size());
        for (std::size_t i = 0; i < st.size(); ++i)
            damp_half_[i] = std::exp(-damping_ * hdt_ * st.inv_mass[i]);
        damp_dt_ = dt;
    }
    open_ = damp ? &open_kernel<true, false> : &open_kernel<false, false>;
    open_pending_ = damp ? &open_kernel<true, true> : &open_kernel<false, true>;
    close_ = damp ? &close_kernel<true> : &close_kernel<false>;
}

template <bool Damp, bool Pending>
void VerletMethod::open_kernel(const VerletMethod& m, State& st, const Exec& ex, const double* uxr_,
                               const double* uyr_, double* cd2) {
    const std::size_t n = st.size();
    const double dt = m.dt_, hdt = m.hdt_;
    double* __restrict ux = st.ux.data();
    double* __restrict uy = st.uy.data();
    double* __restrict vx = st.vx.data();
    double* __restrict vy = st.vy.data();
    const double* __restrict fx = st.fx.data();
    const double* __restrict fy = st.fy.data();
    const double* __restrict im = st.inv_mass.data();
    const double* __restrict dh = Damp ? m.damp_half_.data() : nullptr;
    const double* __restrict uxr = uxr_;
    const double* __restrict uyr = uyr_;
    ex.for_chunks(n, [&](std::size_t cb, std::size_t ce, std::size_t c) {
        double mx = 0.0, sum = 0.0;
        m.group_.for_ranges_in(cb, ce, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                double vxi = vx[i], vyi = vy[i];
                if constexpr (Pending) { // the previous step's kick(dt/2) damp(dt/2)
                    vxi = vxi + hdt * im[i] * fx[i];
                    vyi = vyi + hdt * im[i] * fy[i];
                    if constexpr (Damp) {
                        vxi *= dh[i];
                        vyi *= dh[i];
                    }
                }
                if constexpr (Damp) {
                    vxi *= dh[i];
                    vyi *= dh[i];
                }
                vxi += hdt * im[i] * fx[i];
                vyi += hdt * im[i] * fy[i];
                const double uxi = ux[i] + dt * vxi, uyi = uy[i] + dt * vyi;
                ux[i] = uxi;
                uy[i] = uyi;
                vx[i] = vxi;
                vy[i] = vyi;
                const double ddx = uxi - uxr[i], ddy = uyi - uyr[i];
                const double d2 = ddx * ddx + ddy * ddy;
                mx = d2 > mx ? d2 : mx;
                sum += d2; // non-finite anywhere makes the sum non-finite
            }
        });
        cd2[c] = std::isfinite(sum) ? mx : std::numeric_limits<double>::infinity();
    });
}

template <bool Damp>
void VerletMethod::close_kernel(const VerletMethod& m, State& st, const Exec& ex) {
    const double hdt = m.hdt_;
    double* __restrict vx = st.vx.data();
    double* __restrict vy = st.vy.data();
    const double* __restrict fx = st.fx.data();
    const double* __restrict fy = st.fy.data();
    const double* __restrict im = st.inv_mass.data();
    const double* __restrict dh = Damp ? m.damp_half_.data() : nullptr;
    ex.for_chunks(st.size(), [&](std::size_t cb, std::size_t ce, std::size_t) {
        m.group_.for_ranges_in(cb, ce, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                double vxi = vx[i] + hdt * im[i] * fx[i];
                double vyi = vy[i] + hdt * im[i] * fy[i];
                if constexpr (Damp) {
                    vxi *= dh[i];
                    vyi *= dh[i];
                }
                vx[i] = vxi;
                vy[i] = vyi;
            }
        });
    });
}

} // namespace grains
