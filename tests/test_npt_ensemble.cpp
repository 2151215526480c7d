// The box barostat with its noise (a Langevin piston) and a thermostat on the grains samples the
// isothermal-isobaric ensemble: the area's fluctuation obeys the compressibility relation
// <dA^2> = k_B T <A> / K_T, for an ideal gas (K_T = p exactly) and for a dense liquid (K_T from
// the equation of state, measured at constant area on both sides of <A>).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "barostat_method.hpp"
#include "body_state.hpp"
#include "helpers.hpp"
#include "langevin_method.hpp"
#include "piston_method.hpp"
#include "simulation.hpp"
#include "thermal_helpers.hpp"

using namespace grains;

namespace {

// var(A) k / (T <A>), 1 where the relation holds: the squared deviations from the whole
// series' mean, averaged per block (blocks many correlation times long), give its error.
struct Ratio {
    double mean = 0.0, error = 0.0, area = 0.0;
};
Ratio fluctuation_ratio(const std::vector<double>& a, double k, double temperature, int nb = 20) {
    double m = 0.0;
    for (double v : a)
        m += v / static_cast<double>(a.size());
    std::vector<double> d2(a.size());
    for (std::size_t i = 0; i < a.size(); ++i)
        d2[i] = (a[i] - m) * (a[i] - m) * k / (temperature * m);
    const test::BlockMean r = test::block_mean(d2, nb);
    return {r.mean, r.error, m};
}

// P_inst = (sum_pairs f.r + sum m v^2) / (2 A) of the current state.
double instantaneous_pressure(Simulation& sim) {
    const ForceTotals t = sim.compute_forces_and_totals();
    return (t.virial_pairs + 2.0 * kinetic_energy(sim.state())) / (2.0 * sim.state().box.area());
}

Simulation thermostatted(Snapshot s, double temperature, double friction, double dt,
                         std::uint64_t seed) {
    State st = State::from_snapshot(s);
    test::thermal_start(st, temperature, seed);
    Simulation sim(std::move(st), LinearSpring{}, dt);
    sim.add_method<LangevinMethod>(LangevinThermostat{temperature, friction, seed, 0});
    return sim;
}

// The box's mass for a ring period tau at bulk modulus k and area a, and its critical damping.
BoxBarostat noisy_box(double p, double k, double a, double tau, double temperature,
                      std::uint64_t seed) {
    const double omega = 2.0 * M_PI / tau, w = k / (a * omega * omega);
    BoxBarostat b{p, w, 2.0 * std::sqrt(k * w / a)};
    b.temperature = temperature;
    b.seed = seed;
    return b;
}

} // namespace

// Forty grains of diameter 0.05 at area fraction ~0.002 (collisions rare): p(A) ~ A^M exp(-p A
// / T) for some M near N, whose variance is T <A> / p for every M; the mean is printed beside
// the NPT ideal gas's (N + 1) T / p.
TEST(NptEnsemble, IdealGasAreaFluctuationMatchesCompressibility) {
    const double p = 1.0, temperature = 1.0;
    Snapshot s = test::random_packing(40, 6.3, 6.3, false, 31);
    for (double& d : s.diameter)
        d = 0.05;
    Simulation sim = thermostatted(s, temperature, 1.0, 0.01, 32);
    sim.add_method<BarostatMethod>(noisy_box(p, p, 40.0, 5.0, temperature, 33));
    sim.advance(50000);
    std::vector<double> a;
    sim.set_sampler(
        10, [&](Simulation& x) { a.push_back(x.state().box.area()); }, false);
    sim.advance(1000000);
    sim.set_sampler(0, nullptr);
    const Ratio r = fluctuation_ratio(a, p, temperature);
    std::printf("NPT ideal gas: var(A) p / (T <A>) = %.4f +- %.4f; p <A> / T = %.3f (N + 1 = 41)\n",
                r.mean, r.error, p * r.area / temperature);
    EXPECT_LT(std::abs(r.mean - 1.0), 4.0 * r.error);
    EXPECT_LT(r.error, 0.05);
    EXPECT_NEAR(p * r.area / temperature, 41.0, 3.0);
    // Without the noise the damped box takes its own motion's heat away: 0.19 +- 0.005 here
    // (and 0.64 +- 0.02 for the liquid below).
}

// The piston's noise between walls, on the same gas: the wall's motion is at the grains'
// temperature, <W (dLy/dt)^2> = T, and p Lx <Ly> / T = N + 1 (the free height Ly less a
// diameter). T is 0.03 eps: the walls' barrier is about eps / 4, and at T = 1 grains leak
// through it. The wall weighs 0.25 (ring period 18): a wall much lighter than a grain rings
// against it faster than the step resolves (mass 0.006 put the wall's motion far off).
// (The height's variance is not tested: the gas redistributes between the walls over ~150
// time units, so it needs ~100 times this run.)
TEST(NptEnsemble, PistonNoiseHoldsTheWallAtTheGrainsTemperature) {
    const double p = 0.03, temperature = 0.03, lx = 6.3;
    Snapshot s = test::random_packing(40, lx, 6.3, true, 51);
    for (double& d : s.diameter)
        d = 0.05;
    Simulation sim = thermostatted(s, temperature, 0.3, 0.005, 52);
    const double k = p * lx / 6.3, omega = 2.0 * M_PI / 18.0, w = k / (omega * omega);
    WallPiston piston{p, w, 2.0 * std::sqrt(k * w)};
    piston.temperature = temperature;
    piston.seed = 53;
    sim.add_method<PistonMethod>(piston);
    sim.advance(50000);
    std::vector<double> ly, kin;
    sim.set_sampler(
        10,
        [&](Simulation& x) {
            const double r = x.method<PistonMethod>()->wall_rate();
            ly.push_back(x.state().box.Ly);
            kin.push_back(w * r * r / temperature);
        },
        false);
    sim.advance(2000000);
    sim.set_sampler(0, nullptr);
    const test::BlockMean e = test::block_mean(kin), h = test::block_mean(ly);
    const double n1 = p * lx * (h.mean - 0.05) / temperature,
                 n1_err = p * lx * h.error / temperature;
    std::printf("NPT ideal gas, piston: <W Ly'^2> / T = %.4f +- %.4f; p Lx (<Ly> - d) / T = %.2f "
                "+- %.2f (N + 1 = 41)\n",
                e.mean, e.error, n1, n1_err);
    EXPECT_LT(std::abs(e.mean - 1.0), 4.0 * e.error);
    EXPECT_LT(e.error, 0.03);
    EXPECT_LT(std::abs(n1 - 41.0), 4.0 * n1_err);
}

// 64 grains of diameters 0.8-1.2 at T = 1e-3 eps, packing fraction ~0.6 (a dense liquid of
// nearly hard disks, p ~ 5e-3): K_T = -A dP/dA from constant-area runs at <A> (1 -+ 3%).
TEST(NptEnsemble, DenseLiquidAreaFluctuationMatchesCompressibility) {
    const double temperature = 1e-3, p = 5e-3, dt = 0.05;
    const Snapshot s0 = test::random_packing(64, 9.6, 9.6, false, 41);
    Simulation npt = thermostatted(s0, temperature, 0.1, dt, 42);
    npt.add_method<BarostatMethod>(noisy_box(p, 0.02, 92.0, 10.0, temperature, 43));
    npt.advance(200000);
    std::vector<double> a;
    npt.set_sampler(
        10, [&](Simulation& x) { a.push_back(x.state().box.area()); }, false);
    npt.advance(1200000);
    npt.set_sampler(0, nullptr);
    double mean_a = 0.0;
    for (double v : a)
        mean_a += v / static_cast<double>(a.size());
    // The equation of state on both sides of <A>: the configuration scaled to each area.
    const double rel = 0.03;
    test::BlockMean pm[2];
    for (int side = 0; side < 2; ++side) {
        const double target = mean_a * (side == 0 ? 1.0 - rel : 1.0 + rel);
        Snapshot s = npt.state().snapshot();
        const double f = std::sqrt(target / s.box.area());
        for (std::size_t i = 0; i < s.size(); ++i) {
            s.x[i] = f * (s.x[i] + s.ux[i]);
            s.y[i] = f * (s.y[i] + s.uy[i]);
            s.ux[i] = s.uy[i] = 0.0;
        }
        s.box.Lx *= f;
        s.box.Ly *= f;
        Simulation nvt = thermostatted(s, temperature, 0.1, dt, 44 + side);
        nvt.advance(50000);
        std::vector<double> ps;
        for (int k = 0; k < 24000; ++k) {
            nvt.advance(25);
            ps.push_back(instantaneous_pressure(nvt));
        }
        pm[side] = test::block_mean(ps);
    }
    const double k_t = -mean_a * (pm[1].mean - pm[0].mean) / (2.0 * rel * mean_a);
    const double k_err = mean_a * std::hypot(pm[0].error, pm[1].error) / (2.0 * rel * mean_a);
    const Ratio r = fluctuation_ratio(a, k_t, temperature);
    const double err = std::hypot(r.error, r.mean * k_err / k_t);
    std::printf("NPT dense liquid: <A> = %.4g (packing fraction %.3f), P(A -+ 3%%) = %.5g, %.5g "
                "(+- %.1g); K_T = %.4g +- %.2g; var(A) K_T / (T <A>) = %.4f +- %.4f\n",
                mean_a, 64 * M_PI * 0.25 * 1.0133 / mean_a, pm[0].mean, pm[1].mean, pm[0].error,
                k_t, k_err, r.mean, err);
    EXPECT_LT(std::abs(r.mean - 1.0), 4.0 * err);
    EXPECT_LT(err, 0.1);
}
