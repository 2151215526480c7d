#pragma once
// Bussi's stochastic velocity rescaling (Bussi, Donadio and Parrinello, J. Chem. Phys. 126,
// 014101 (2007)): the kinetic energy K follows dK = (K0 - K) dt / tau + 2 sqrt(K K0 / (N_f tau))
// dW, K0 = N_f T / 2, solved exactly over each half step (their Eq. (A7)) and applied as one
// factor alpha = sqrt(K' / K) to every body's velocity and spin. Listed before the grains'
// methods, it rescales over dt/2 before their step and dt/2 after it, so it works with any of
// them (plain grains and rigid bodies alike). N_f as kinetic_temperature() counts it (2 per
// body, less 2 in a fully periodic box where the momentum is fixed, plus 1 per spin; there the
// total momentum must be zero, as thermal_velocities() leaves it, or its kinetic energy is
// taken from the other degrees of freedom). The
// noise comes from a Philox stream keyed on (seed, stream, step, half): any thread count gives
// the same bits.
#include <cstdint>

#include "integration_method.hpp"

namespace grains {

class RandomStream;

struct BussiThermostat {
    double temperature = 0.0;   // k_B T
    double time_constant = 1.0; // tau
    std::uint64_t seed = 0, stream = 0;
};

class BussiMethod final : public IntegrationMethod {
  public:
    explicit BussiMethod(const BussiThermostat& t) : t_(t) {}
    const char* name() const override { return "the Bussi thermostat"; }
    const BussiThermostat& settings() const { return t_; }

    void attach(const MethodSetup& s) override;
    void begin_run(State& st, ForceField& forces, const Exec& ex, double dt) override;
    double step_one(const Step& s) override;
    void step_two(const Step& s) override;
    bool defers_closing() const override { return false; }
    bool runs_with_drive() const override { return false; }

  private:
    void rescale(State& st, long step, std::uint64_t half) const;

    BussiThermostat t_;
    double c_ = 0.0; // exp(-dt / (2 tau))
};

// The kinetic energy after a time with exp(-t / tau) = c, from K (Bussi et al. Eq. (A7)):
// K0 = N_f T / 2; r1 a standard normal, s the sum of N_f - 1 squared standard normals.
double bussi_kinetic_energy(double k, double k0, double n_f, double c, double r1, double s);

// A Gamma(shape, 1) deviate by Marsaglia and Tsang (ACM TOMS 26, 363 (2000)); shape < 1 by
// Gamma(shape + 1) u^(1/shape). Twice it is the sum of 2 shape squared standard normals.
double gamma_deviate(RandomStream& rng, double shape);

} // namespace grains
