#pragma once
// Runs the integration methods around the force field, step by step: each grain moves by
// exactly one method (velocity Verlet with optional exact damping, or the prescribed drive).
// It owns the clock (time, step, dt) and times what it runs.
#include <chrono>
#include <cstddef>
#include <functional>
#include <vector>

#include "displacement_bound.hpp"
#include "exec.hpp"
#include "force_field.hpp"
#include "prescribed_motion.hpp"
#include "rigid_body_method.hpp"
#include "state.hpp"
#include "timings.hpp"
#include "verlet_method.hpp"

namespace grains {

class Simulation;

class Integrator {
  public:
    Integrator(std::size_t n_grains, double dt);

    double dt() const { return dt_; }
    void set_dt(double dt);
    double time() const { return time_; }
    long step_index() const { return step_; }

    void set_damping(double b);
    double damping() const { return verlet_.damping(); }
    // Composite bodies of st move by the rigid-body method, the other grains by Verlet.
    void set_bodies(const State& st);
    void set_rotational_damping(double b_rot);
    double rotational_damping() const { return rigid_.rotational_damping(); }
    const RigidBodyMethod& rigid() const { return rigid_; }
    // The driven grain leaves the Verlet method's group for the prescribed motion's, and back.
    void start_drive(const Drive& d, State& st);
    void stop_drive();
    const PrescribedMotion& prescribed() const { return prescribed_; }

    // After every `every`-th step counted from now (0: none). A sampler that reads positions
    // only keeps the fused half-kicks, so velocities inside the loop are half a kick behind.
    void set_sampler(long every, bool reads_velocities);
    // Any change of drive, damping, dt or structure; a sampler may not make one (the loop
    // holds what it started with): run() throws std::logic_error if it did.
    void note_configuration_change() { ++generation_; }

    // n steps; sample(owner) is called where the sampler is due (one indirect call per sample:
    // the driven device samples every step).
    void run(State& st, ForceField& ff, const Exec& ex, long n,
             const std::function<void(Simulation&)>& sample, Simulation& owner);

    // How the drifts after a kicking force pass checked the list: by measuring every grain's
    // displacement, by the bound alone, or by the bound and then a measurement (the speed grew).
    struct DriftChecks {
        long measured = 0, bounded = 0, remeasured = 0;
    };
    const DriftChecks& drift_checks() const { return drift_checks_; }

    // Estimated split of the time spent in run(), given the list builds' exact time within it.
    Timings timings(double list_seconds) const;
    std::size_t bytes() const {
        return verlet_.bytes() + rigid_.bytes() +
               (chunk_d2_.capacity() + chunk_v2_.capacity()) * sizeof(double);
    }

  private:
    void regroup(); // the Verlet group: all grains but body sites and the driven grain
    // The drift after a force pass that kicked every grain, and the list's check: returns the
    // largest squared displacement since the list's build, or 0 where bound_ proves it below
    // half the skin (no rebuild either way).
    double drift_and_check_list(State& st, const VerletList& list, const Exec& ex,
                                const double* uxr, const double* uyr);

    std::size_t n_;
    double dt_;
    double time_ = 0.0;
    long step_ = 0;
    double t_base_ = 0.0; // time = t_base_ + (step_ - step_base_) dt: no drift over long runs
    long step_base_ = 0;
    VerletMethod verlet_;
    PrescribedMotion prescribed_;
    RigidBodyMethod rigid_;
    std::vector<std::pair<std::size_t, std::size_t>> body_sites_; // sorted site ranges
    long sampler_every_ = 0, sampler_next_ = -1; // the step after which it is next due
    bool sampler_reads_velocities_ = true;
    long generation_ = 0;
    std::vector<double> chunk_d2_, chunk_v2_;
    DisplacementBound bound_;
    double speed_ = 0.0; // the largest speed at the last drift
    DriftChecks drift_checks_;
    // Sampled timing: every 64th step and every 64th sampler call.
    long steps_ = 0, timed_steps_ = 0;
    double timed_forces_ = 0.0, timed_integration_ = 0.0, loop_ = 0.0;
    SampledClock sampler_clock_;
};

} // namespace grains
