#include "bussi_method.hpp"

#include <cmath>
#include <stdexcept>

#include "body_state.hpp"
#include "random_stream.hpp"

namespace grains {

namespace {
constexpr std::uint64_t kBussiPurpose = 0x42555353; // "BUSS": apart from other streams
} // namespace

double bussi_kinetic_energy(double k, double k0, double n_f, double c, double r1, double s) {
    return c * k + (1.0 - c) * k0 * (s + r1 * r1) / n_f +
           2.0 * r1 * std::sqrt(c * (1.0 - c) * k * k0 / n_f);
}

double gamma_deviate(RandomStream& rng, double shape) {
    if (shape < 1.0)
        return gamma_deviate(rng, shape + 1.0) * std::pow(rng.uniform(), 1.0 / shape);
    const double d = shape - 1.0 / 3.0, c = 1.0 / std::sqrt(9.0 * d);
    for (;;) {
        const double x = rng.normal(), v1 = 1.0 + c * x;
        if (v1 <= 0.0)
            continue;
        const double v = v1 * v1 * v1;
        if (std::log(rng.uniform()) < 0.5 * x * x + d - d * v + d * std::log(v))
            return d * v;
    }
}

void BussiMethod::attach(const MethodSetup& s) {
    if (!(t_.temperature >= 0.0) || !std::isfinite(t_.temperature))
        throw std::invalid_argument("Bussi temperature must be >= 0 and finite");
    if (!(t_.time_constant > 0.0) || !std::isfinite(t_.time_constant))
        throw std::invalid_argument("Bussi time constant must be > 0 and finite");
    for (const IntegrationMethod* m : s.others)
        if (dynamic_cast<const BussiMethod*>(m))
            throw std::invalid_argument("one Bussi thermostat per simulation");
}

void BussiMethod::begin_run(State&, ForceField&, const Exec&, double dt) {
    c_ = std::exp(-0.5 * dt / t_.time_constant);
}

void BussiMethod::rescale(State& st, long step, std::uint64_t half) const {
    const KineticTemperature kt = kinetic_temperature(st, !st.box.has_walls());
    const double n_f = static_cast<double>(kt.dof_translational + kt.dof_rotational);
    const double k = kt.translational + kt.rotational;
    if (!(n_f > 0.0) || !(k > 0.0))
        return; // nothing moves: no direction to scale
    RandomStream rng(
        StreamKey{t_.seed, t_.stream, static_cast<std::uint64_t>(step), half, kBussiPurpose});
    const double r1 = rng.normal();
    const double s = n_f > 1.0 ? 2.0 * gamma_deviate(rng, 0.5 * (n_f - 1.0)) : 0.0;
    const double k_new = bussi_kinetic_energy(k, 0.5 * n_f * t_.temperature, n_f, c_, r1, s);
    const double alpha = std::sqrt(k_new / k);
    for (std::size_t i = 0; i < st.size(); ++i)
        if (std::isfinite(st.inv_mass[i])) { // bodies; knob sites follow below
            st.vx[i] *= alpha;
            st.vy[i] *= alpha;
        }
    for (std::size_t b = 0; b < st.bodies.size(); ++b) {
        st.bodies.omega[b] *= alpha;
        set_site_velocities(st, b);
    }
}

double BussiMethod::step_one(const Step& s) {
    rescale(s.st, s.index, 0);
    return 0.0;
}

void BussiMethod::step_two(const Step& s) {
    rescale(s.st, s.index, 1);
}

} // namespace grains
