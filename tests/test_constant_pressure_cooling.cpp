// Constant pressure while cooling: on the periodic box and between walls, the knobbed mixture
// melted at (T_start, p) by the thermostat and the box's noise, then cooled slowly by damping;
// the time-averaged pressure the barostat (or the piston's wall force / Lx) sees equals the
// target within its error at three temperatures along the cooling, and the melt is the liquid
// it claims (stationary, at T_start).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "protocols/cooling_run.hpp"
#include "protocols/knobbed_mixture.hpp"
#include "thermal_helpers.hpp"

namespace grains {
namespace {

// scenes/crystallize_pressure.toml (periodic) and scenes/paper/NkkvsT.toml (walls), cooled ten
// times slower than the paper's b = 0.05, sampled every 20 steps.
Scene mixture(bool walls) {
    Scene sc;
    sc.source = walls ? "<test walls>" : "<test periodic>";
    sc.lattice.nx = walls ? 6 : 5;
    sc.lattice.ny = walls ? 5 : 6;
    sc.lattice.walls = walls;
    sc.lx = walls ? 6.0 : 6.15;
    sc.ly = walls ? 6.0 : 6.4;
    Scene::Crystallize& c = sc.crystallize;
    c.constant_pressure = true;
    c.pressure = 5e-3;
    c.start_temperature = 1e-3;
    c.melt_time = 200.0;
    c.damping = 0.005;
    c.rotational_damping = 0.005;
    c.stop_temperature = 1e-6;
    c.max_time = 2000.0;
    c.sample_every = 20;
    return sc;
}

void pressure_holds(bool walls) {
    const Scene sc = mixture(walls);
    const double p = sc.crystallize.pressure;
    const CrystallizeRun r = run_cooling_ic(sc, build_snapshot(sc), 0);
    ASSERT_TRUE(r.melt.measured);
    EXPECT_TRUE(r.melt.stationary) << "area drift " << r.melt.drift;
    // The melt's second half is at T_start (the thermostat) and at p.
    std::vector<double> t_melt, p_melt;
    for (const PathSample& s : r.path)
        if (s.phase == 0 && s.time > 0.5 * r.melt.time) {
            t_melt.push_back(s.temperature);
            p_melt.push_back(s.pressure);
        }
    const test::BlockMean tm = test::block_mean(t_melt, 10), pm = test::block_mean(p_melt, 10);
    std::printf("%s melt: %.0f time units, stationary %d (drift %.3g); <T> = %.4g +- %.2g, "
                "<P> / p = %.4f +- %.4f\n",
                walls ? "walls" : "periodic", r.melt.time, r.melt.stationary, r.melt.drift, tm.mean,
                tm.error, pm.mean / p, pm.error / p);
    EXPECT_LT(std::abs(tm.mean - sc.crystallize.start_temperature), 4.0 * tm.error + 0.02e-3);
    EXPECT_LT(std::abs(pm.mean - p), 4.0 * pm.error);
    // Three temperature windows along the cooling.
    const double edges[4] = {8e-4, 1e-4, 1e-5, 1e-6};
    for (int w = 0; w < 3; ++w) {
        std::vector<double> ps;
        for (const PathSample& s : r.path)
            if (s.phase == 1 && s.temperature < edges[w] && s.temperature >= edges[w + 1])
                ps.push_back(s.pressure);
        ASSERT_GE(ps.size(), 100u) << "window " << w;
        const test::BlockMean m = test::block_mean(ps, 10);
        std::printf("%s cooling, T in [%.0e, %.0e): %zu samples, <P> / p = %.4f +- %.4f\n",
                    walls ? "walls" : "periodic", edges[w + 1], edges[w], ps.size(), m.mean / p,
                    m.error / p);
        EXPECT_LT(std::abs(m.mean - p), 4.0 * m.error) << "window " << w;
        EXPECT_LT(m.error, 0.05 * p) << "window " << w;
    }
}

TEST(ConstantPressureCooling, BoxBarostatHoldsThePressureAtThreeTemperatures) {
    pressure_holds(false);
}

TEST(ConstantPressureCooling, PistonHoldsThePressureAtThreeTemperatures) {
    pressure_holds(true);
}

} // namespace
} // namespace grains
