#pragma once
// The engine's front door: a State advanced by velocity Verlet with exact viscous damping and an
// optional prescribed drive. The step kernel is chosen once per change of
// features (walls, periodicity, damping) from a small dispatch table, so a scene without walls
// or damping runs a loop without their code.
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include <tbb/task_arena.h>

#include "fixed_network.hpp"
#include "force_kernel.hpp"
#include "model/linear_spring.hpp"
#include "state.hpp"
#include "verlet_list.hpp"

namespace grains {

// x_g(t) = x_g^0 + A sin(omega (t - t0)), prescribed rather than integrated (paper Eq. drive).
struct Drive {
    int grain = -1;
    double amplitude = 0.0;
    double omega = 0.0;
    double t0 = 0.0;
    bool hold_y = false; // hold the driven grain's y at its value when the drive starts
};

struct StepCounters {
    long steps = 0;
    double step_seconds = 0.0;
};

class Simulation {
  public:
    Simulation(State st, LinearSpring law, double dt, int threads = 1, double skin = 0.3);

    State& state() { return st_; }
    const State& state() const { return st_; }
    const LinearSpring& law() const { return law_; }
    double dt() const { return dt_; }
    void set_dt(double dt);
    double time() const { return time_; }
    long step_index() const { return step_; }
    int threads() const { return exec_.threads; }
    void set_threads(int threads);

    // Viscous damping F = -b v on every grain, applied exactly as v <- v exp(-b dt / m).
    void set_damping(double b);
    double damping() const { return damping_; }

    void start_drive(const Drive& d);
    void stop_drive();
    bool driving() const { return drive_.grain >= 0; }
    const Drive& drive() const { return drive_; }

    // Scale the diameters of all grains, or of one grain, by `factor` (a protocol step).
    void resize_all(double factor);
    void resize_grain(std::size_t i, double factor);

    // Run on a fixed contact network while no contact can change (small-amplitude drive), and
    // fall back to the Verlet list for good once one could.
    void use_fixed_network(bool on);
    bool fixed_network_active() const { return fixed_active_; }
    long fixed_network_fallback_step() const { return fixed_fallback_step_; }
    // Fallbacks since construction; unlike the step above, not reset by invalidate_structure().
    long fixed_network_fallbacks() const { return fixed_fallbacks_; }
    const FixedNetwork& fixed_network() const { return net_; }
    // Diameters or reference positions changed from outside: rebuild lists and forces.
    void invalidate_structure();

    // A sampler runs inside the step loop after every `every`-th step counted from the step at
    // which it is set (its phase is relative to its start), for per-step recording without
    // leaving the loop; every = 0 removes it. A sampler that reads positions only
    // (reads_velocities = false) keeps the fused half-kicks: velocities inside the loop are then
    // half a kick behind. A sampler may not change the drive, damping, time step or structure
    // (checked: it throws std::logic_error).
    void set_sampler(long every, std::function<void(Simulation&)> f, bool reads_velocities = true) {
        sampler_every_ = every;
        sampler_start_ = step_;
        sampler_reads_velocities_ = reads_velocities;
        sampler_ = std::move(f);
    }

    // Advance n velocity-Verlet steps.
    void advance(long n);

    // Recompute the forces (overwriting them) and, with them, energy, virial and contacts.
    ForceTotals compute_forces_and_totals();
    // Forces only (used by the minimiser).
    void compute_forces();

    double kinetic_energy() const;
    double pressure(const ForceTotals& t, bool include_walls = true) const;

    // Keep a copy of the current state as the last good one; a run that goes non-finite
    // throws NonFiniteState and leaves this copy for the caller to save.
    void checkpoint() {
        last_good_ = st_;
        last_good_time_ = time_;
    }
    const State& last_good() const { return last_good_; }
    double last_good_time() const { return last_good_time_; }
    // Tests lower the size at which loops go parallel, to exercise threads on small systems.
    void set_parallel_min(std::size_t n) { exec_.parallel_min = n; }

    VerletList& list() { return list_; }
    const VerletList& list() const { return list_; }
    const StepCounters& counters() const { return counters_; }
    std::size_t bytes() const;

    // Which kernel the dispatch table picked, for reports and tests.
    const char* kernel_name() const { return kernel_name_; }

  private:
    template <bool Walls, bool PX, bool PY, bool Damp> void advance_impl(long n);
    template <bool Energy> void forces_dispatch(ForceTotals* t);
    void select_kernel();
    void apply_drive_position(double t);
    void ensure_list();

    State st_;
    LinearSpring law_;
    double dt_;
    double time_ = 0.0;
    long step_ = 0;
    double t_base_ = 0.0; // time = t_base_ + (step_ - step_base_) dt: no drift over long runs
    long step_base_ = 0;
    double damping_ = 0.0;
    std::vector<double> damp_half_; // exp(-b dt / (2 m_i)), allocated only with damping
    double damp_dt_ = -1.0;
    Drive drive_;
    double drive_y_hold_ = 0.0;
    double drive_t_ = 0.0, drive_sin_ = 0.0, drive_cos_ = 1.0;
    FixedNetwork net_;
    long sampler_every_ = 0;
    long sampler_start_ = 0;
    bool sampler_reads_velocities_ = true;
    long config_generation_ = 0; // bumped by every change of drive, damping or dt
    std::function<void(Simulation&)> sampler_;
    bool fixed_requested_ = false, fixed_active_ = false;
    long fixed_fallback_step_ = -1;
    long fixed_fallbacks_ = 0;
    Exec exec_;
    std::unique_ptr<tbb::task_arena> arena_;
    VerletList list_;
    KernelScratch scratch_;
    std::vector<double> chunk_d2_;
    StepCounters counters_;
    using AdvanceFn = void (Simulation::*)(long);
    AdvanceFn advance_fn_ = nullptr;
    const char* kernel_name_ = "";
    bool forces_current_ = false;
    State last_good_;
    double last_good_time_ = 0.0;
};

} // namespace grains
