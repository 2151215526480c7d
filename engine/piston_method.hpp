#pragma once
// The wall piston of piston.hpp as an integration method: listed before the grains' methods,
// its step_one kicks the top wall with F_top of the current state and moves it; its step_two
// kicks it again with the new F_top. The grains' closing kick is never deferred past it.
#include "integration_method.hpp"
#include "piston.hpp"
#include "piston_noise.hpp"

namespace grains {

class PistonMethod final : public IntegrationMethod {
  public:
    // mass <= 0 or damping < 0 take piston_defaults() when attached.
    explicit PistonMethod(const WallPiston& p) : piston_(p) {}
    const char* name() const override { return "the wall piston"; }

    // Refuses (std::invalid_argument) a fully periodic box (it needs the box barostat), a box
    // not periodic in x, another method moving the box, a non-finite value, a target pressure
    // <= 0, and a mass and damping the time step cannot resolve.
    void attach(const MethodSetup& s) override;
    // F_top of the state as it is now; refuses the fixed network (std::logic_error).
    void begin_run(State& st, ForceField& forces, const Exec& ex, double dt) override;
    double step_one(const Step& s) override;
    void step_two(const Step& s) override;
    bool defers_closing() const override { return false; }
    bool moves_box() const override { return true; }

    const WallPiston& settings() const { return piston_; } // mass and damping resolved
    // The wall's noise from the next run on (temperature 0: none).
    void set_noise(double temperature, std::uint64_t seed, std::uint64_t stream) {
        piston_.temperature = temperature;
        piston_.seed = seed;
        piston_.stream = stream;
    }
    double wall_rate() const { return wall_rate_; } // dLy/dt
    // F_top, the grains' force on the top wall, as the piston last saw it.
    double wall_force() const { return wall_force_; }

  private:
    WallPiston piston_;
    double wall_rate_ = 0.0, wall_force_ = 0.0;
    PistonNoise noise_; // friction and noise of a half step
    double load_ = 0.0; // p Lx
};

} // namespace grains
