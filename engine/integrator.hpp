#pragma once
// Sequences the integration methods (integration_method.hpp) around the force field, step by
// step: each grain moves by exactly one grain method (velocity Verlet with optional exact
// damping, or a thermostat in its place; rigid bodies; the prescribed drive), and the methods
// added from outside (a barostat, the piston, a thermostat that rescales) wrap them in the
// order added. It owns the clock (time, step, dt), no physics, and times what it runs.
#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "exec.hpp"
#include "force_field.hpp"
#include "integration_method.hpp"
#include "prescribed_motion.hpp"
#include "rigid_body_method.hpp"
#include "state.hpp"
#include "timings.hpp"
#include "verlet_method.hpp"

namespace grains {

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

    // Methods added beside the grains' (attached already): step_one in the order added, before
    // the grain methods', step_two after theirs in reverse. One that replaces Verlet takes its
    // group instead (refused where damping b > 0 would then act on nothing).
    void add(std::unique_ptr<IntegrationMethod> m);
    // Removes the added methods for which pred is true.
    void remove_if(const std::function<bool(const IntegrationMethod&)>& pred);
    std::span<const std::unique_ptr<IntegrationMethod>> added() const { return added_; }

    // After every `every`-th step counted from now (0: none). A sampler that reads positions
    // only keeps the fused half-kicks, so velocities inside the loop are half a kick behind.
    void set_sampler(long every, bool reads_velocities);
    // Any change of drive, damping, dt or structure; a sampler may not make one (the loop
    // holds what it started with): run() throws std::logic_error if it did.
    void note_configuration_change() { ++generation_; }

    // n steps; sample() is called at the end of a step where the sampler is due (one indirect
    // call per sample: the driven device samples every step). A method that moves the box or
    // cannot run beside a drive is refused with one (std::logic_error).
    void run(State& st, ForceField& ff, const Exec& ex, long n,
             const std::function<void()>& sample);

    using DriftChecks = VerletMethod::DriftChecks;
    const DriftChecks& drift_checks() const { return verlet_.drift_checks(); }

    // Estimated split of the time spent in run(), given the list builds' exact time within it.
    Timings timings(double list_seconds) const;
    std::size_t bytes() const;

  private:
    // The Verlet group: all grains but body sites and the driven grain (or that group to the
    // method that replaces Verlet).
    void regroup();
    void sequence(); // the methods run() steps, into sequence_

    std::size_t n_;
    double dt_;
    double time_ = 0.0;
    long step_ = 0;
    double t_base_ = 0.0; // time = t_base_ + (step_ - step_base_) dt: no drift over long runs
    long step_base_ = 0;
    VerletMethod verlet_;
    PrescribedMotion prescribed_;
    RigidBodyMethod rigid_;
    std::vector<std::unique_ptr<IntegrationMethod>> added_;
    std::vector<IntegrationMethod*> sequence_; // in step_one's order, for one run
    std::vector<std::pair<std::size_t, std::size_t>> body_sites_; // sorted site ranges
    long sampler_every_ = 0, sampler_next_ = -1; // the step after which it is next due
    bool sampler_reads_velocities_ = true;
    long generation_ = 0;
    // Sampled timing: every 64th step and every 64th sampler call.
    long steps_ = 0, timed_steps_ = 0;
    double timed_forces_ = 0.0, timed_integration_ = 0.0, loop_ = 0.0;
    SampledClock sampler_clock_;
};

} // namespace grains
