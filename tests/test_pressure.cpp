// The reported pressure is -dE/dA under isotropic affine scaling of box and positions (SPEC
// section 3), checked by a central finite difference of the total energy; the stress's yy
// component balances the force on each wall.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "body_state.hpp"
#include "helpers.hpp"
#include "model/contacts.hpp"
#include "relax.hpp"
#include "simulation.hpp"

using namespace grains;

namespace {

// E(lambda) with box and positions (reference and displacement) scaled by lambda, diameters kept.
double scaled_energy(Snapshot s, double lambda) {
    s.box.Lx *= lambda;
    s.box.Ly *= lambda;
    for (std::vector<double>* v : {&s.x, &s.y, &s.ux, &s.uy})
        for (double& c : *v)
            c *= lambda;
    return summarize_contacts(s, LinearSpring{s.eps}).energy;
}

// -dE/dA = -(dE/dlambda) / (2 A) at lambda = 1. The energy is piecewise quadratic in lambda, so
// the central difference is exact up to rounding unless a contact opens within h.
double pressure_by_finite_difference(const Snapshot& s) {
    const double h = 1e-6;
    const double dedl = (scaled_energy(s, 1 + h) - scaled_energy(s, 1 - h)) / (2 * h);
    return -dedl / (2.0 * s.box.area());
}

void expect_pressure_is_minus_dE_dA(const Snapshot& s) {
    const ContactSummary c = summarize_contacts(s, LinearSpring{s.eps});
    ASSERT_GT(c.pressure, 1e-4) << "test configuration has no overlaps";
    const double fd = pressure_by_finite_difference(s);
    EXPECT_NEAR(c.pressure / fd, 1.0, 1e-7) << "reported " << c.pressure << " -dE/dA " << fd;
    EXPECT_NEAR(0.5 * (c.stress_xx + c.stress_yy), c.pressure, 1e-12 * c.pressure);
    // The engine's force kernel reports the same pressure.
    Simulation sim(State::from_snapshot(s), LinearSpring{s.eps}, 1e-4);
    const ForceTotals t = sim.compute_forces_and_totals();
    EXPECT_NEAR(virial_pressure(sim.state(), t, true) / c.pressure, 1.0, 1e-12);
    EXPECT_NEAR(virial_pressure(sim.state(), t, false) / c.pressure_no_walls, 1.0, 1e-12);
}

Snapshot relaxed_device(double p) {
    Snapshot s = test::device_lattice();
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    relax_to_pressure(sim, PressureTarget{p, true, -1, 1e-9, 60}, FireParams{1e-14});
    return sim.state().snapshot();
}

} // namespace

TEST(Pressure, RelaxedDeviceIsMinusDEdA) {
    const Snapshot s = relaxed_device(0.1);
    expect_pressure_is_minus_dE_dA(s);
    EXPECT_NEAR(summarize_contacts(s, LinearSpring{}).pressure, 0.1, 1e-9);
}

TEST(Pressure, PerturbedDeviceIsMinusDEdA) {
    Snapshot s = relaxed_device(0.1);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-0.02, 0.02);
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.ux[i] += u(rng);
        s.uy[i] += u(rng);
    }
    expect_pressure_is_minus_dE_dA(s);
}

TEST(Pressure, FullyPeriodicPackingIsMinusDEdA) {
    expect_pressure_is_minus_dE_dA(test::random_packing(40, 6.0, 5.5, false, 21));
}

TEST(Pressure, BidisperseBetweenWallsIsMinusDEdA) {
    Snapshot s = test::random_packing(40, 6.0, 5.8, true, 5);
    for (std::size_t i = 0; i < s.size(); ++i)
        s.diameter[i] = i % 2 ? 1.4 : 1.0;
    // Press some grains into the walls so both wall terms count.
    s.y[0] = 0.3;
    s.y[1] = s.box.Ly - 0.35;
    const ContactSummary c = summarize_contacts(s, LinearSpring{});
    ASSERT_GT(c.wall_force_bottom, 0.0);
    ASSERT_GT(c.wall_force_top, 0.0);
    expect_pressure_is_minus_dE_dA(s);
}

TEST(Pressure, WallTermIsForceTimesDistance) {
    // One grain, one wall: E = (1/4)(1 - 2d)^2, so -dE/dlambda = d (1 - 2d) = F d (not F 2d).
    Snapshot s = test::one_grain_between_walls(0.4);
    const ContactSummary c = summarize_contacts(s, LinearSpring{});
    EXPECT_NEAR(c.pressure, 0.4 * (1 - 0.8) / (2 * 9.0), 1e-15);
    EXPECT_NEAR(c.wall_force_bottom, 0.2, 1e-15);
    EXPECT_EQ(c.wall_force_top, 0.0);
}

TEST(Pressure, StressYYBalancesEachWall) {
    // Mechanical equilibrium: sigma_yy Lx equals the total force on the bottom and on the top wall.
    for (double p : {1e-3, 0.1, 0.25}) {
        const Snapshot s = relaxed_device(p);
        const ContactSummary c = summarize_contacts(s, LinearSpring{});
        EXPECT_NEAR(c.stress_yy * s.box.Lx / c.wall_force_bottom, 1.0, 1e-9) << p;
        EXPECT_NEAR(c.stress_yy * s.box.Lx / c.wall_force_top, 1.0, 1e-9) << p;
        EXPECT_NEAR(c.stress_xy, 0.0, 1e-9 * p);
    }
}

TEST(Relax, SingleGrainControlBracketsReachableTargets) {
    // p = 0.02 needs Delta ~ 0.21 of the control grain; the first guess N p / sqrt(3) for 0.03
    // is above 0.5, which used to end the search before it bracketed.
    for (double p : {0.005, 0.02, 0.03}) {
        Snapshot s = test::device_lattice();
        Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
        const RelaxResult r =
            relax_to_pressure(sim, PressureTarget{p, true, s.ports.control, 1e-6, 60});
        EXPECT_TRUE(r.converged) << p;
        EXPECT_NEAR(r.pressure / p, 1.0, 1e-6) << p;
        EXPECT_NEAR(summarize_contacts(sim.state().snapshot(), LinearSpring{}).pressure / p, 1.0,
                    1e-6);
        EXPECT_GT(r.delta, 0.0);
        EXPECT_LT(r.delta, 1.0);
    }
}

TEST(Relax, UnreachablePressureIsRefusedWithTheReason) {
    Snapshot s = test::device_lattice();
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    try {
        relax_to_pressure(sim, PressureTarget{1e6, true, s.ports.control, 1e-6, 60});
        FAIL() << "p = 1e6 cannot be reached by inflating one grain";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("not reached"), std::string::npos) << e.what();
    }
}

TEST(Relax, TargetBelowTheEntryPressureIsRefusedAtOnce) {
    Snapshot s = test::device_lattice();
    for (double& d : s.diameter)
        d *= 1.05; // already compressed: p ~ 0.07
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    try {
        relax_to_pressure(sim, PressureTarget{0.01, true, -1, 1e-6, 60});
        FAIL() << "inflation cannot lower the pressure";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("already above"), std::string::npos) << e.what();
    }
}

TEST(Relax, UnconvergedRelaxationIsReportedAsSuch) {
    Snapshot s = test::device_lattice();
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    FireParams f;
    f.max_steps = 3; // far too few
    try {
        relax_to_pressure(sim, PressureTarget{0.1, true, -1, 1e-6, 60}, f);
        FAIL() << "3 FIRE steps cannot relax the device";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("FIRE did not relax"), std::string::npos) << e.what();
    }
}
