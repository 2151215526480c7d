#include "protocols/melt.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "barostat_method.hpp"
#include "body_state.hpp"
#include "bussi_method.hpp"
#include "langevin_method.hpp"
#include "piston_method.hpp"

namespace grains {

namespace {

// The thermostat's and the box's noise per initial condition and copy (their own purposes
// inside the engine keep them apart from each other and from the placements).
std::uint64_t noise_stream(std::size_t ic, std::size_t copy) {
    return (static_cast<std::uint64_t>(ic) << 20) + static_cast<std::uint64_t>(copy);
}

void set_box_noise(Simulation& sim, double temperature, std::uint64_t seed, std::uint64_t stream) {
    if (BarostatMethod* b = sim.method<BarostatMethod>())
        b->set_noise(temperature, seed, stream);
    if (PistonMethod* p = sim.method<PistonMethod>())
        p->set_noise(temperature, seed, stream);
}

double mean_area(const std::vector<PathSample>& path, std::size_t b, std::size_t e) {
    double s = 0.0;
    for (std::size_t i = b; i < e; ++i)
        s += path[i].area;
    return s / static_cast<double>(e - b);
}

} // namespace

MeltOutcome melt_outcome_of(const std::vector<PathSample>& path, std::size_t first,
                            double tolerance) {
    MeltOutcome r;
    r.measured = true;
    std::size_t end = first;
    while (end < path.size() && path[end].phase == 0)
        ++end;
    r.time = end > first ? path[end - 1].time - path[first].time : 0.0;
    // The last two quarters' samples (at least two each: a short melt still compares).
    const std::size_t n = end - first;
    const std::size_t q = std::max<std::size_t>(2, n > 0 ? (n - 1) / 4 : 0);
    if (n >= 2 * q + 1) {
        const double a3 = mean_area(path, end - 2 * q, end - q);
        const double a4 = mean_area(path, end - q, end);
        r.drift = (a4 - a3) / a4;
        r.stationary = std::abs(r.drift) <= tolerance;
    } else {
        r.stationary = false;
    }
    return r;
}

namespace {

// Samples every crystallize.sample_every steps of `steps` into `path` (phase 0).
void run_sampled(Simulation& sim, const Scene& sc, const Mixture& m, long steps,
                 std::vector<PathSample>& path, const SampleObserver& observe) {
    const long every = sc.crystallize.sample_every;
    for (long s = 0; s < steps; s += every) {
        sim.advance(std::min(every, steps - s));
        path.push_back(sample_of(sim, m, sc.lattice.sigma, sim.time(), 0, 0));
        if (observe)
            observe(sim, path.back());
    }
}

long melt_steps_of(const Scene& sc, double dt) {
    return static_cast<long>(std::ceil(sc.crystallize.melt_time / dt));
}

} // namespace

MeltOutcome melt(Simulation& sim, const Scene& sc, const Mixture& m, std::size_t ic,
                 std::size_t copy, std::vector<PathSample>& path, bool extend,
                 const SampleObserver& observe) {
    const Scene::Crystallize& c = sc.crystallize;
    const double t0 = sim.time();
    MeltOutcome r;
    r.measured = true;
    const std::size_t first = path.size();
    path.push_back(sample_of(sim, m, sc.lattice.sigma, sim.time(), 0, 0));
    if (observe)
        observe(sim, path.back());
    const long melt_steps = melt_steps_of(sc, sim.dt());
    if (!c.constant_pressure) {
        run_sampled(sim, sc, m, melt_steps, path, observe);
        r.time = sim.time() - t0;
        return r;
    }
    const std::uint64_t seed = static_cast<std::uint64_t>(c.seed), stream = noise_stream(ic, copy);
    // Bussi's rescaling is global and barely disturbs the dynamics, so a short time constant
    // holds T_start against the heat of the placement's overlaps and of the compression (tau_p
    // = 20 ran the melt 13% hot): one time unit, or tau_p where that is shorter.
    const double tau = std::min(1.0, barostat_time_of(sc, m.bodies));
    if (c.thermostat == Scene::Crystallize::Thermostat::langevin) {
        // Friction <M> / tau: a body of the mean mass forgets its velocity in tau.
        double mass = 0.0;
        for (const BodySpec& b : m.bodies)
            mass += b.mass / static_cast<double>(m.bodies.size());
        sim.add_method<LangevinMethod>(
            LangevinThermostat{c.start_temperature, mass / tau, seed, stream});
    } else {
        sim.add_method<BussiMethod>(BussiThermostat{c.start_temperature, tau, seed, stream});
    }
    set_box_noise(sim, c.start_temperature, seed, stream);
    run_sampled(sim, sc, m, melt_steps, path, observe);
    for (int extra = 0;; ++extra) {
        r = melt_outcome_of(path, first, c.melt_tolerance);
        if (r.stationary || !extend || extra == kMeltExtraQuarters)
            break;
        melt_more(sim, sc, m, path, observe);
    }
    r.time = sim.time() - t0;
    return r;
}

void melt_more(Simulation& sim, const Scene& sc, const Mixture& m, std::vector<PathSample>& path,
               const SampleObserver& observe) {
    run_sampled(sim, sc, m, std::max(1L, melt_steps_of(sc, sim.dt()) / 4), path, observe);
}

void start_cooling(Simulation& sim, const Scene& sc) {
    sim.remove_method<BussiMethod>();
    if (sim.method<LangevinMethod>() != nullptr) {
        sim.remove_method<LangevinMethod>();
        // Its bath left the grains a drift; a periodic box's cooling conserves momentum, as
        // after a Bussi melt, so it starts from zero.
        if (momentum_fixed(sim.state().box))
            remove_total_momentum(sim.state());
    }
    set_box_noise(sim, 0.0, 0, 0);
    sim.set_damping(sc.crystallize.damping);
    sim.set_rotational_damping(sc.crystallize.rotational_damping);
}

} // namespace grains
