#pragma once
// A Langevin thermostat on the plain grains, integrated by BAOAB (Leimkuhler and Matthews,
// Appl. Math. Res. Express 2013, 34): kick(dt/2) drift(dt/2), the exact Ornstein-Uhlenbeck
// step v <- c v + sqrt((1 - c^2) T / m) xi with c = exp(-gamma dt / m), drift(dt/2), forces,
// kick(dt/2). It samples positions without the O(dt^2) bias of other splittings (exactly for
// a harmonic system); the kinetic temperature at whole steps falls short by about
// (omega dt)^2 / 4 of a mode of frequency omega. The friction gamma is a force per velocity like
// the damping b, which it replaces on its grains (b > 0 is refused). xi comes from a Philox
// stream keyed on (seed, stream, step, grain): the same for any thread count.
// Rigid bodies take the same BAOAB step in (x, y, theta): in 2D the angle drifts as a
// coordinate, so the splitting is the point particle's with the spin's own friction (the
// rigid-body method is left out of the step, and its rotational damping must be 0).
#include <cstdint>
#include <vector>

#include "integration_method.hpp"

namespace grains {

struct LangevinThermostat {
    double temperature = 0.0; // k_B T
    double friction = 1.0;    // gamma (mass / time)
    std::uint64_t seed = 0, stream = 0;
    // gamma_rot (mass length^2 / time) on a rigid body's spin; < 0: gamma I / M per body, the
    // spin relaxing in the time the translation does.
    double rotational_friction = -1.0;
};

class LangevinMethod final : public IntegrationMethod {
  public:
    explicit LangevinMethod(const LangevinThermostat& t) : t_(t) {}
    const char* name() const override { return "the Langevin thermostat"; }
    const LangevinThermostat& settings() const { return t_; }

    void attach(const MethodSetup& s) override;
    void begin_run(State& st, ForceField& forces, const Exec& ex, double dt) override;
    double step_one(const Step& s) override;
    void step_two(const Step& s) override;
    bool replaces_verlet() const override { return true; }
    bool moves_bodies() const override { return true; }
    void set_group(const GrainGroup& g) override { group_ = g; }
    std::size_t bytes() const override {
        return sizeof(double) *
               (c_.capacity() + noise_.capacity() + spin_c_.capacity() + spin_noise_.capacity() +
                chunk_d2_.capacity() + body_d2_.capacity());
    }

  private:
    double step_bodies(const Step& s);
    void kick_bodies(const Step& s) const;

    LangevinThermostat t_;
    GrainGroup group_;
    // Per grain (a body: its core site's entry): exp(-gamma dt / m), sqrt((1 - c^2) T / m).
    std::vector<double> c_, noise_;
    std::vector<double> spin_c_, spin_noise_; // per body: the same for the spin, I for m
    std::vector<double> chunk_d2_, body_d2_;
};

} // namespace grains
