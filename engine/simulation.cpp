#include "simulation.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace grains {

Simulation::Simulation(State st, LinearSpring law, double dt, int threads, double skin)
    : st_(std::move(st)), law_(law), dt_(dt), list_(skin) {
    set_dt(dt);
    set_threads(threads);
    select_kernel();
    last_good_ = st_;
}

void Simulation::set_threads(int threads) {
    if (threads < 1)
        throw std::invalid_argument("threads must be >= 1, got " + std::to_string(threads));
    exec_.threads = threads;
    arena_ = std::make_unique<tbb::task_arena>(threads);
}

void Simulation::set_dt(double dt) {
    if (!(dt > 0.0) || !std::isfinite(dt))
        throw std::invalid_argument("time step must be positive and finite");
    t_base_ = time_;
    step_base_ = step_;
    dt_ = dt;
    ++config_generation_;
}

void Simulation::set_damping(double b) {
    if (!(b >= 0.0) || !std::isfinite(b))
        throw std::invalid_argument("damping b must be >= 0 and finite");
    damping_ = b;
    damp_dt_ = -1.0;
    ++config_generation_;
    select_kernel();
}

void Simulation::start_drive(const Drive& d) {
    if (d.grain < 0 || static_cast<std::size_t>(d.grain) >= st_.size())
        throw std::invalid_argument("drive grain " + std::to_string(d.grain) + " out of range");
    drive_ = d;
    ++config_generation_;
    drive_t_ = std::numeric_limits<double>::quiet_NaN();
    drive_y_hold_ = st_.uy[d.grain];
    apply_drive_position(time_);
}

void Simulation::stop_drive() {
    drive_ = Drive{};
    ++config_generation_;
}

void Simulation::resize_all(double factor) {
    for (double& d : st_.diameter)
        d *= factor;
    invalidate_structure();
}

void Simulation::invalidate_structure() {
    ++config_generation_;
    list_.invalidate();
    forces_current_ = false;
    fixed_active_ = false; // rebuilt at the next advance if requested
    fixed_fallback_step_ = -1;
}

void Simulation::use_fixed_network(bool on) {
    fixed_requested_ = on;
    fixed_active_ = false;
    fixed_fallback_step_ = -1;
}

void Simulation::resize_grain(std::size_t i, double factor) {
    if (i >= st_.size())
        throw std::invalid_argument("resize grain " + std::to_string(i) + " out of range");
    st_.diameter[i] *= factor;
    invalidate_structure();
}

void Simulation::apply_drive_position(double t) {
    const std::size_t g = static_cast<std::size_t>(drive_.grain);
    if (t != drive_t_) { // called twice per step at the same time: one sincos
        const double ph = drive_.omega * (t - drive_.t0);
        drive_sin_ = std::sin(ph);
        drive_cos_ = std::cos(ph);
        drive_t_ = t;
    }
    st_.ux[g] = drive_.amplitude * drive_sin_;
    st_.vx[g] = drive_.amplitude * drive_.omega * drive_cos_;
    if (drive_.hold_y) {
        st_.uy[g] = drive_y_hold_;
        st_.vy[g] = 0.0;
    }
}

void Simulation::select_kernel() {
    const bool walls = st_.box.has_walls();
    const bool px = st_.box.periodic_x, py = st_.box.periodic_y;
    const bool damp = damping_ > 0.0;
    // Dispatch table over the scene's features: each entry is a separately compiled loop.
#define GRAINS_PICK(W, X, Y, D)                                                                    \
    if (walls == W && px == X && py == Y && damp == D) {                                           \
        advance_fn_ = &Simulation::advance_impl<W, X, Y, D>;                                       \
        kernel_name_ = "advance<walls=" #W ",px=" #X ",py=" #Y ",damping=" #D ">";                 \
        return;                                                                                    \
    }
    GRAINS_PICK(true, true, false, true)
    GRAINS_PICK(true, true, false, false)
    GRAINS_PICK(false, true, true, true)
    GRAINS_PICK(false, true, true, false)
    GRAINS_PICK(true, false, false, true)
    GRAINS_PICK(true, false, false, false)
    GRAINS_PICK(false, false, true, true)
    GRAINS_PICK(false, false, true, false)
#undef GRAINS_PICK
    throw std::logic_error("no kernel for this combination of boundaries");
}

template <bool Energy> void Simulation::forces_dispatch(ForceTotals* t) {
    const bool walls = st_.box.has_walls();
    const bool px = st_.box.periodic_x, py = st_.box.periodic_y;
    if (walls && px)
        evaluate_forces<LinearSpring, true, true, false, Energy>(st_, list_, law_, exec_, scratch_,
                                                                 t);
    else if (!walls && px && py)
        evaluate_forces<LinearSpring, false, true, true, Energy>(st_, list_, law_, exec_, scratch_,
                                                                 t);
    else if (walls)
        evaluate_forces<LinearSpring, true, false, false, Energy>(st_, list_, law_, exec_, scratch_,
                                                                  t);
    else
        evaluate_forces<LinearSpring, false, false, true, Energy>(st_, list_, law_, exec_, scratch_,
                                                                  t);
}

void Simulation::ensure_list() {
    if (list_.needs_rebuild(st_, exec_))
        list_.build(st_, exec_);
#ifndef NDEBUG
    const auto missed = list_.find_missed_contact(st_);
    if (missed.first >= 0)
        throw std::logic_error("Verlet list missed the contact " + std::to_string(missed.first) +
                               "-" + std::to_string(missed.second));
#endif
}

void Simulation::compute_forces() {
    arena_->execute([&] {
        ensure_list();
        forces_dispatch<false>(nullptr);
    });
    forces_current_ = true;
}

ForceTotals Simulation::compute_forces_and_totals() {
    ForceTotals t;
    arena_->execute([&] {
        ensure_list();
        forces_dispatch<true>(&t);
    });
    forces_current_ = true;
    return t;
}

template <bool Walls, bool PX, bool PY, bool Damp> void Simulation::advance_impl(long nsteps) {
    const std::size_t n = st_.size();
    const double dt = dt_, hdt = 0.5 * dt_;
    if constexpr (Damp) {
        if (damp_dt_ != dt) { // exact damping factors, recomputed only when b or dt changes
            damp_half_.resize(n);
            for (std::size_t i = 0; i < n; ++i)
                damp_half_[i] = std::exp(-damping_ * hdt * st_.inv_mass[i]);
            damp_dt_ = dt;
        }
    }
    if (!forces_current_) {
        ensure_list();
        forces_dispatch<false>(nullptr);
        forces_current_ = true;
    }
    if (fixed_requested_ && !fixed_active_ && fixed_fallback_step_ < 0) {
        // A fresh list: up to skin/2 of motion since an older build would eat into the margin.
        list_.build(st_, exec_);
        net_.build(st_, list_);
        fixed_active_ = true;
    }
    double* __restrict ux = st_.ux.data();
    double* __restrict uy = st_.uy.data();
    double* __restrict vx = st_.vx.data();
    double* __restrict vy = st_.vy.data();
    const double* __restrict fx = st_.fx.data();
    const double* __restrict fy = st_.fy.data();
    const double* __restrict im = st_.inv_mass.data();
    const double* __restrict dh = Damp ? damp_half_.data() : nullptr;
    const bool drive = driving();
    chunk_d2_.resize(exec_.n_chunks(n));
    // Unless a sampler reads velocities, nothing looks at them between steps, so the second
    // half-kick of a step is fused into the first pass of the next (one pass over the arrays
    // less; the same operations in the same order, so the trajectory is bit-identical). The
    // driven grain's prescribed x and v are rewritten after every drift and every step, so the
    // drive does not need the unfused path either.
    const bool fuse = sampler_every_ == 0 || !sampler_reads_velocities_;
    const long generation = config_generation_;
    bool pending = false;
    for (long s = 0; s < nsteps; ++s) {
        // Strang splitting: damp(dt/2) kick(dt/2) drift(dt) force kick(dt/2) damp(dt/2). The
        // drift also measures the largest displacement since the last list build.
        const double* __restrict uxb = fixed_active_ ? net_.ux_at_build() : list_.ux_at_build();
        const double* __restrict uyb = fixed_active_ ? net_.uy_at_build() : list_.uy_at_build();
        double* __restrict cd2 = chunk_d2_.data();
        auto first_pass = [&](auto pending_tag) {
            constexpr bool Pending = decltype(pending_tag)::value;
            exec_.for_chunks(n, [&](std::size_t b, std::size_t e, std::size_t c) {
                double m = 0.0, sum = 0.0;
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
                    const double ddx = uxi - uxb[i], ddy = uyi - uyb[i];
                    const double d2 = ddx * ddx + ddy * ddy;
                    m = d2 > m ? d2 : m;
                    sum += d2; // non-finite anywhere makes the sum non-finite
                }
                cd2[c] = std::isfinite(sum) ? m : std::numeric_limits<double>::infinity();
            });
        };
        if (pending)
            first_pass(std::true_type{});
        else
            first_pass(std::false_type{});
        pending = false;
        time_ = t_base_ + static_cast<double>(step_ + 1 - step_base_) * dt;
        double max_d2 = 0.0;
        for (double v : chunk_d2_)
            max_d2 = v > max_d2 ? v : max_d2;
        if (drive) {
            apply_drive_position(time_);
            const std::size_t g = static_cast<std::size_t>(drive_.grain);
            const double ddx = ux[g] - uxb[g], ddy = uy[g] - uyb[g];
            max_d2 = std::max(max_d2, ddx * ddx + ddy * ddy); // the prescribed grain moved too
        }
        if (fixed_active_ && !net_.valid_for(max_d2)) { // a contact may change: Verlet list
            fixed_active_ = false;
            fixed_fallback_step_ = step_;
            ++fixed_fallbacks_;
            list_.invalidate();
        }
        if (fixed_active_) {
            net_.forces<LinearSpring, Walls>(st_, law_);
#ifndef NDEBUG
            const auto missed = net_.find_missed_contact(st_);
            if (missed.first >= 0)
                throw std::logic_error("fixed contact network missed the contact " +
                                       std::to_string(missed.first) + "-" +
                                       std::to_string(missed.second));
#endif
        } else {
            if (list_.needs_rebuild_given(max_d2))
                list_.build(st_, exec_);
#ifndef NDEBUG
            ensure_list(); // also checks for a missed contact
#endif
            evaluate_forces<LinearSpring, Walls, PX, PY, false>(st_, list_, law_, exec_, scratch_,
                                                                nullptr);
        }
        if (fuse && s + 1 < nsteps) {
            pending = true; // applied by the next step's first pass
        } else {
            exec_.for_chunks(n, [&](std::size_t b, std::size_t e, std::size_t) {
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
        }
        if (drive)
            apply_drive_position(time_);
        ++step_;
        if (sampler_every_ > 0 && (step_ - sampler_start_) % sampler_every_ == 0) {
            sampler_(*this);
            // The loop holds the drive, damping factors and dt it started with.
            if (config_generation_ != generation)
                throw std::logic_error("a sampler changed the drive, damping or time step inside "
                                       "the step loop: do it from an event between advances");
        }
    }
}

void Simulation::advance(long n) {
    if (n <= 0)
        return;
    const auto t0 = std::chrono::steady_clock::now();
    arena_->execute([&] { (this->*advance_fn_)(n); });
    counters_.steps += n;
    counters_.step_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double Simulation::kinetic_energy() const {
    double k = 0.0;
    for (std::size_t i = 0; i < st_.size(); ++i)
        k += 0.5 * (st_.vx[i] * st_.vx[i] + st_.vy[i] * st_.vy[i]) / st_.inv_mass[i];
    return k;
}

double Simulation::pressure(const ForceTotals& t, bool include_walls) const {
    const double vir = t.virial_pairs + (include_walls ? t.virial_walls : 0.0);
    return vir / (2.0 * st_.box.area());
}

std::size_t Simulation::bytes() const {
    return st_.bytes() + list_.bytes() + damp_half_.capacity() * sizeof(double);
}

} // namespace grains
