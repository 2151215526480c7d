#pragma once
// Velocity Verlet on rigid composite bodies (2D: translation and one angle, no quaternions),
// the same Strang splitting as VerletMethod: damp(dt/2) kick(dt/2) drift(dt), forces,
// kick(dt/2) damp(dt/2), with exact viscous damping b on translation (v <- v exp(-b dt / M))
// and a separate rotational damping b_rot on the spin (omega <- omega exp(-b_rot dt / I)).
// After the drift each body's sites are placed from its pose; the kicks use the body force and
// torque summed from the site forces.
#include <cstddef>
#include <vector>

#include "exec.hpp"
#include "integration_method.hpp"
#include "state.hpp"

namespace grains {

class RigidBodyMethod final : public IntegrationMethod {
  public:
    const char* name() const override { return "rigid bodies"; }
    void begin_run(State& st, ForceField&, const Exec& ex, double dt) override {
        prepare(st, ex, dt);
    }
    double step_one(const Step& s) override {
        return kick_drift(s.st, s.ex, s.pending, s.forces.ux_ref(), s.forces.uy_ref());
    }
    void step_two(const Step& s) override { kick(s.st, s.ex); }

    // Takes the composite bodies of st (none: inactive, and the step loop skips it).
    void set_bodies(const State& st) { active_ = !st.bodies.empty(); }
    bool active() const { return active_; }

    void set_damping(double b);
    void set_rotational_damping(double b_rot);
    double damping() const { return damping_; }
    double rotational_damping() const { return rot_damping_; }

    // Damping factors for this dt, masses and inertias.
    void prepare(const State& st, const Exec& ex, double dt);

    // The opening pass (led, when `pending`, by the previous step's deferred closing kick);
    // returns the largest squared displacement of a body site from (ux_ref, uy_ref), +inf if
    // anything is non-finite.
    double kick_drift(State& st, const Exec& ex, bool pending, const double* ux_ref,
                      const double* uy_ref);
    // The closing kick(dt/2) damp(dt/2).
    void kick(State& st, const Exec& ex) const;

    std::size_t bytes() const override {
        return sizeof(double) *
               (damp_half_.capacity() + spin_half_.capacity() + chunk_d2_.capacity());
    }

  private:
    void close_body(State& st, std::size_t b) const;

    bool active_ = false;
    double damping_ = 0.0, rot_damping_ = 0.0;
    double dt_ = 0.0, hdt_ = 0.0;
    std::vector<double> damp_half_, spin_half_; // per body, empty without that damping
    std::vector<double> chunk_d2_;
};

} // namespace grains
