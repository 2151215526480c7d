// Stiff and extreme cases: each runs correctly against an independent reference
// or is refused with a clear error before it starts.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "helpers.hpp"
#include "io/scene_file.hpp"
#include "model/stability.hpp"
#include "protocols/prepare_scene.hpp"
#include "protocols/scene.hpp"
#include "simulation.hpp"

using namespace grains;

static std::string num(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}

TEST(Extreme, MassRatio1e4HeavyGrainMovesCorrectly) {
    // Heavy (left) and light (right) grain pressed together and released: while in contact the
    // overlap is x0 cos(omega t), omega = sqrt(k / mu); the heavy grain recoils by (m_l/M) of the
    // opening. dt comes from the stability estimate, i.e. from the light grain.
    const double ml = 0.01, mh = 100.0, x0 = 1e-3, M = ml + mh, mu = ml * mh / M;
    Snapshot s;
    s.box = Box{10.0, 10.0, true, true};
    s.x = {4.5 + 0.5 * x0, 5.5 - 0.5 * x0};
    s.y = {5.0, 5.0};
    s.diameter = {1.0, 1.0};
    s.mass = {mh, ml};
    const StabilityEstimate e = estimate_stability(s, LinearSpring{});
    EXPECT_NEAR(e.omega_max, std::sqrt(12 * 0.5 * (1 + std::sqrt(2.0)) / ml), 1e-9)
        << "the limit is set by the light grain";
    const double dt = 0.1 * e.dt_limit, w = std::sqrt(1.0 / mu);
    Simulation sim(State::from_snapshot(s), LinearSpring{}, dt);
    const long steps = static_cast<long>(0.25 * M_PI / w / dt); // to omega t = pi/4
    sim.advance(steps);
    const double t = sim.time(), opening = x0 * (1 - std::cos(w * t));
    EXPECT_NEAR(sim.state().ux[0] / (-(ml / M) * opening), 1.0, 1e-3);
    EXPECT_NEAR(sim.state().ux[1] / ((mh / M) * opening), 1.0, 1e-3);
}

TEST(Extreme, DeviceAtMassRatio1e4RunsStably) {
    const Scene sc =
        parse_scene(builtin_device_scene(), "dev", {"masses.ratio=1e4", "pressure.target=1e-3"});
    PreparedScene p = prepare_scene(sc, 1);
    Simulation& sim = *p.sim;
    sim.set_damping(sc.dynamics.damping);
    sim.start_drive(Drive{p.lattice.ports.input, 1e-6, sc.drive.omega, 0.0, false});
    sim.advance(20000);
    const ForceTotals t = sim.compute_forces_and_totals();
    EXPECT_TRUE(std::isfinite(t.energy));
    EXPECT_EQ(t.pair_contacts + t.wall_contacts, 90u);
    double umax = 0.0;
    for (std::size_t i = 0; i < sim.state().size(); ++i)
        umax = std::max(umax, std::abs(sim.state().ux[i]));
    EXPECT_LT(umax, 1e-4) << "a 1e-6 drive must not blow up";
}

TEST(Extreme, PressuresFrom1e8ToTheStabilityLimit) {
    for (double p : {1e-8, 1e-6, 1e-3, 0.1, 0.29}) {
        const Scene sc = parse_scene(builtin_device_scene(), "dev", {"pressure.target=" + num(p)});
        const PreparedScene ps = prepare_scene(sc, 1);
        EXPECT_NEAR(ps.contacts.pressure / p, 1.0, 1e-5) << p;
        EXPECT_TRUE(ps.network_intact) << p;
        EXPECT_GT(ps.lambda_min, 0.0) << p;
    }
}

TEST(Extreme, PressureBeyondInflationIsRefused) {
    try { // refused on load (Delta sigma/sigma <= 1 caps p near 1.7) or, as here, by relaxing
        const Scene sc = parse_scene(builtin_device_scene(), "dev.toml", {"pressure.target=1"});
        prepare_scene(sc, 1);
        FAIL() << "p = 1 cannot be reached by inflating the device";
    } catch (const SceneError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("pressure.target"), std::string::npos) << m;
        EXPECT_NE(m.find("not reached"), std::string::npos) << m;
    }
}

TEST(Extreme, PressureJustBeyondPcIsRefusedAsUnstable) {
    // Just beyond p_c ~ 0.294 the relaxed lattice is a saddle (rows soft against sliding).
    const Scene sc = parse_scene(builtin_device_scene(), "dev", {"pressure.target=0.296"});
    try {
        prepare_scene(sc, 1);
        FAIL() << "0.296 lies beyond the device's stability limit";
    } catch (const SceneError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("pressure.target"), std::string::npos) << m;
        EXPECT_NE(m.find("unstable"), std::string::npos) << m;
    }
}

TEST(Extreme, PressureBeyondPcIsReportedAsNetworkChange) {
    const Scene sc = parse_scene(builtin_device_scene(), "dev", {"pressure.target=0.33"});
    const PreparedScene ps = prepare_scene(sc, 1);
    EXPECT_FALSE(ps.network_intact);
    EXPECT_NE(ps.warning.find("stability limit"), std::string::npos);
}

TEST(Extreme, TinyDriveDisplacementsResolved) {
    // Linear regime: u1(t) / A0 must be the same for A0 = 1e-9 and 1e-6 to ~1e-6 relative, with
    // output displacements of order 1e-12 (not lost in the rounding of coordinates ~ 5).
    auto run = [](double a0) {
        const Scene sc = parse_scene(builtin_device_scene(), "dev", {"pressure.target=0.1"});
        PreparedScene p = prepare_scene(sc, 1);
        Simulation& sim = *p.sim;
        sim.set_damping(1e-3);
        sim.start_drive(Drive{p.lattice.ports.input, a0, 14.9, 0.0, false});
        std::vector<double> u;
        for (int k = 0; k < 200; ++k) {
            sim.advance(50);
            u.push_back(sim.state().ux[p.lattice.ports.output] / a0);
        }
        return u;
    };
    const std::vector<double> small = run(1e-9), big = run(1e-6);
    double peak = 0.0, diff = 0.0;
    for (std::size_t k = 0; k < small.size(); ++k) {
        peak = std::max(peak, std::abs(big[k]));
        diff = std::max(diff, std::abs(small[k] - big[k]));
    }
    EXPECT_GT(peak * 1e-9, 1e-13) << "output displacement should be ~1e-12 or more";
    EXPECT_LT(diff / peak, 1e-5);
}

TEST(Extreme, StrongDampingRunsWithAutomaticStep) {
    for (double b : {0.0, 1e-3, 1.0, 100.0}) {
        const Scene sc = parse_scene(builtin_device_scene(), "dev", {"dynamics.damping=" + num(b)});
        PreparedScene p = prepare_scene(sc, 1);
        Simulation& sim = *p.sim;
        EXPECT_LE(sim.dt() * b / 0.01, 0.5 + 1e-12);
        sim.set_damping(b);
        sim.start_drive(Drive{p.lattice.ports.input, 1e-6, 14.9, 0.0, false});
        sim.advance(5000);
        EXPECT_TRUE(std::isfinite(sim.compute_forces_and_totals().energy)) << b;
        EXPECT_LT(std::abs(sim.state().ux[p.lattice.ports.output]), 1e-4) << b;
    }
}
