#pragma once
// The box barostat of barostat.hpp as an integration method: listed before the grains' methods,
// its step_one kicks the box with P_inst of the current state and scales the box, positions and
// velocities; its step_two scales the velocities again and kicks the box with the new P_inst.
// The grains' closing kick is never deferred past it (it reads their velocities).
#include "barostat.hpp"
#include "integration_method.hpp"
#include "piston_noise.hpp"

namespace grains {

class BarostatMethod final : public IntegrationMethod {
  public:
    // mass <= 0 or damping < 0 take barostat_defaults() when attached.
    explicit BarostatMethod(const BoxBarostat& b) : baro_(b) {}
    const char* name() const override { return "the box barostat"; }

    // Refuses (std::invalid_argument) walls, a non-finite value, another method moving the box,
    // and a mass and damping the time step cannot resolve.
    void attach(const MethodSetup& s) override;
    // P_inst (isotropic) or the diagonal stress of the state as it is now; refuses the fixed
    // network (std::logic_error).
    void begin_run(State& st, ForceField& forces, const Exec& ex, double dt) override;
    double step_one(const Step& s) override;
    void step_two(const Step& s) override;
    bool defers_closing() const override { return false; }
    bool moves_box() const override { return true; }
    // The anisotropic box takes its own pass over the contacts instead.
    bool needs_step_totals() const override { return baro_.isotropic; }

    const BoxBarostat& settings() const { return baro_; } // mass and damping resolved
    // The piston's noise from the next run on (temperature 0: none).
    void set_noise(double temperature, std::uint64_t seed, std::uint64_t stream) {
        baro_.temperature = temperature;
        baro_.seed = seed;
        baro_.stream = stream;
    }
    double box_rate() const { return area_rate_; } // dA/dt
    // P_inst of the state as the barostat last saw it.
    double pressure() const { return baro_p_; }
    // P_xx and P_yy as the anisotropic barostat last saw them (isotropic: not kept).
    const DiagonalStress& stress() const { return stress_; }

  private:
    double instantaneous_pressure(const State& st, const ForceField& forces, ForceTotals t) const;

    BoxBarostat baro_;
    double area_rate_ = 0.0, baro_p_ = 0.0;
    double rate_x_ = 0.0, rate_y_ = 0.0; // anisotropic: Ly dLx/dt and Lx dLy/dt
    DiagonalStress stress_;
    PistonNoise noise_;                      // friction and noise of a half step
    double shrink_x_ = 1.0, shrink_y_ = 1.0; // this step's velocity scaling
};

} // namespace grains
