#include "verlet_method.hpp"

#include "max_displacement.hpp"
#include "verlet_kicks.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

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
    // Masses may change between runs (a protocol's edit): the factors follow them.
    if (damp && (damp_dt_ != dt || damp_inv_mass_ != st.inv_mass)) {
        damp_half_.resize(st.size());
        for (std::size_t i = 0; i < st.size(); ++i)
            damp_half_[i] = std::exp(-damping_ * hdt_ * st.inv_mass[i]);
        damp_dt_ = dt;
        damp_inv_mass_ = st.inv_mass;
    }
    open_ = damp ? &open_kernel<true, false> : &open_kernel<false, false>;
    open_pending_ = damp ? &open_kernel<true, true> : &open_kernel<false, true>;
    close_ = damp ? &close_kernel<true> : &close_kernel<false>;
}

namespace {

// One range of the opening pass on raw restrict pointers, so that it vectorises (captured
// through a lambda, the pointers lose restrict and GCC leaves the loop scalar). It measures the
// largest squared displacement from (uxr, uyr) and, for a drift only, the largest squared speed
// (what a DisplacementBound needs); a drift measuring the speed alone never reads uxr, uyr.
template <bool Damp, bool Pending, bool Drift_only, bool Measure_d = true, bool Measure_v = false>
void open_range(std::size_t b, std::size_t e, double dt, double hdt, double* __restrict ux,
                double* __restrict uy, double* __restrict vx, double* __restrict vy,
                const double* __restrict fx, const double* __restrict fy,
                const double* __restrict im, const double* __restrict dh,
                const double* __restrict uxr, const double* __restrict uyr, MaxDisplacement2& md,
                MaxDisplacement2& mv) {
    MaxDisplacement2 d2, v2;
    for (std::size_t i = b; i < e; ++i) {
        double vxi = vx[i], vyi = vy[i];
        if constexpr (!Drift_only) {
            const double ax = hdt * im[i] * fx[i], ay = hdt * im[i] * fy[i];
            const double d = Damp ? dh[i] : 1.0;
            if constexpr (Pending) { // the previous step's kick(dt/2) damp(dt/2)
                vxi = close_half<Damp>(vxi, ax, d);
                vyi = close_half<Damp>(vyi, ay, d);
            }
            vxi = open_half<Damp>(vxi, ax, d);
            vyi = open_half<Damp>(vyi, ay, d);
            vx[i] = vxi;
            vy[i] = vyi;
        }
        const double uxi = ux[i] + dt * vxi, uyi = uy[i] + dt * vyi;
        ux[i] = uxi;
        uy[i] = uyi;
        if constexpr (Measure_d) {
            const double ddx = uxi - uxr[i], ddy = uyi - uyr[i];
            d2.add(ddx * ddx + ddy * ddy);
        }
        if constexpr (Measure_v)
            v2.add(vxi * vxi + vyi * vyi);
    }
    md.add_bits(d2.bits());
    mv.add_bits(v2.bits());
}

} // namespace

template <bool Damp, bool Pending>
void VerletMethod::open_kernel(const VerletMethod& m, State& st, const Exec& ex, const double* uxr,
                               const double* uyr, double* cd2) {
    const std::size_t n = st.size();
    const double dt = m.dt_, hdt = m.hdt_;
    double* ux = st.ux.data();
    double* uy = st.uy.data();
    double* vx = st.vx.data();
    double* vy = st.vy.data();
    const double* fx = st.fx.data();
    const double* fy = st.fy.data();
    const double* im = st.inv_mass.data();
    const double* dh = Damp ? m.damp_half_.data() : nullptr;
    ex.for_chunks(n, [&](std::size_t cb, std::size_t ce, std::size_t c) {
        MaxDisplacement2 md, mv;
        m.group_.for_ranges_in(cb, ce, [&](std::size_t b, std::size_t e) {
            open_range<Damp, Pending, false>(b, e, dt, hdt, ux, uy, vx, vy, fx, fy, im, dh, uxr,
                                             uyr, md, mv);
        });
        cd2[c] = md.value();
    });
}

template <bool Measure_d>
void VerletMethod::drift_kernel(const VerletMethod& m, State& st, const Exec& ex, const double* uxr,
                                const double* uyr, double* cd2, double* cv2) {
    const double dt = m.dt_;
    double* ux = st.ux.data();
    double* uy = st.uy.data();
    double* vx = st.vx.data();
    double* vy = st.vy.data();
    ex.for_chunks(st.size(), [&](std::size_t cb, std::size_t ce, std::size_t c) {
        MaxDisplacement2 md, mv;
        m.group_.for_ranges_in(cb, ce, [&](std::size_t b, std::size_t e) {
            open_range<false, false, true, Measure_d, true>(b, e, dt, 0.0, ux, uy, vx, vy, nullptr,
                                                            nullptr, nullptr, nullptr, uxr, uyr, md,
                                                            mv);
        });
        if constexpr (Measure_d)
            cd2[c] = md.value();
        cv2[c] = mv.value();
    });
}

void VerletMethod::drift(State& st, const Exec& ex, const double* ux_ref, const double* uy_ref,
                         double* chunk_d2, double* chunk_v2) const {
    drift_kernel<true>(*this, st, ex, ux_ref, uy_ref, chunk_d2, chunk_v2);
}

void VerletMethod::drift_measuring_speed(State& st, const Exec& ex, double* chunk_v2) const {
    drift_kernel<false>(*this, st, ex, nullptr, nullptr, nullptr, chunk_v2);
}

const StepKick* VerletMethod::step_kick(State& st) {
    const bool all = group_.ranges.size() == 1 && group_.ranges[0].first == 0 &&
                     group_.ranges[0].second == st.size();
    if (!all)
        return nullptr;
    step_kick_ = StepKick{hdt_, st.inv_mass.data(), damp_half(), st.vx.data(), st.vy.data()};
    const double* im = st.inv_mass.data();
    step_kick_.one_mass =
        st.size() > 0 && std::all_of(im, im + st.size(), [&](double v) {
            return std::bit_cast<std::uint64_t>(v) == std::bit_cast<std::uint64_t>(im[0]);
        });
    if (step_kick_.one_mass) {
        step_kick_.one_inv_mass = im[0];
        if (step_kick_.damp_half)
            step_kick_.one_damp_half = step_kick_.damp_half[0];
    }
    return &step_kick_;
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
                const double d = Damp ? dh[i] : 1.0;
                vx[i] = close_half<Damp>(vx[i], hdt * im[i] * fx[i], d);
                vy[i] = close_half<Damp>(vy[i], hdt * im[i] * fy[i], d);
            }
        });
    });
}

void VerletMethod::begin_run(State& st, ForceField&, const Exec& ex, double dt) {
    prepare(st, dt);
    chunk_d2_.resize(ex.n_chunks(st.size()));
    chunk_v2_.resize(ex.n_chunks(st.size()));
}

namespace {

double largest(const std::vector<double>& chunk) {
    double m = 0.0;
    for (double v : chunk)
        m = v > m ? v : m;
    return m;
}

} // namespace

double VerletMethod::step_one(const Step& s) {
    const VerletList& list = s.forces.list();
    // What the bound knows: nothing after a run starts or a sampler had the state; a list build
    // at the last force pass put every grain at its build position.
    if (s.touched)
        bound_.forget();
    else if (list.builds() != seen_builds_)
        bound_.start_at_build(list.builds());
    double d2;
    if (s.kicked) {
        d2 = drift_and_check_list(s.st, list, s.ex, s.forces.ux_ref(), s.forces.uy_ref());
    } else {
        kick_drift(s.st, s.ex, s.pending, s.forces.ux_ref(), s.forces.uy_ref(), chunk_d2_.data());
        d2 = largest(chunk_d2_);
    }
    seen_builds_ = list.builds();
    return d2;
}

double VerletMethod::drift_and_check_list(State& st, const VerletList& list, const Exec& ex,
                                          const double* uxr, const double* uyr) {
    const double half_skin = 0.5 * list.skin();
    // Every coordinate the bound covers stays within half the skin of one at the build.
    const double scale = list.build_scale() + half_skin;
    // Read the build positions only where the last step's speed, with room to grow, could
    // carry the bound past half the skin.
    if (bound_.known_for(list.builds()) && bound_.after(dt_ * 1.25 * speed_, scale) < half_skin) {
        drift_measuring_speed(st, ex, chunk_v2_.data());
        speed_ = std::sqrt(largest(chunk_v2_)); // +inf where anything is non-finite
        bound_.add(dt_ * speed_, scale);
        if (bound_.proves_below(half_skin)) {
            ++drift_checks_.bounded;
#ifndef NDEBUG
            const double d2 = list.max_displacement2(st, ex);
            if (!(d2 <= bound_.value() * bound_.value()))
                throw std::logic_error("displacement bound " + std::to_string(bound_.value()) +
                                       " below a measured displacement " +
                                       std::to_string(std::sqrt(d2)));
#endif
            // No rebuild, as a measurement would have found. Only the list reads this 0: a
            // kicking force pass ran on the list, never on the fixed network.
            return 0.0;
        }
        ++drift_checks_.remeasured;
        const double d2 = list.max_displacement2(st, ex); // the speed grew: measure
        bound_.set_measured(d2, list.builds());
        return d2;
    }
    ++drift_checks_.measured;
    drift(st, ex, uxr, uyr, chunk_d2_.data(), chunk_v2_.data());
    speed_ = std::sqrt(largest(chunk_v2_));
    const double d2 = largest(chunk_d2_);
    bound_.set_measured(d2, list.builds());
    return d2;
}

} // namespace grains
