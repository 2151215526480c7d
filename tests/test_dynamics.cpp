// Integrator properties against closed forms and conservation laws.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numeric>

#include "body_state.hpp"
#include "events.hpp"
#include "fire.hpp"
#include "helpers.hpp"
#include "nonfinite.hpp"
#include "relax.hpp"
#include "simulation.hpp"

using grains::test::same_bits;

using namespace grains;

namespace {

// A periodic triangular crystal, compressed, with small random velocities (no contact changes).
Simulation warm_crystal(double dt, double damping = 0.0) {
    Snapshot s = hexagonal_lattice(LatticeSpec{8, 8, 1.0, false});
    for (double& d : s.diameter)
        d *= 1.02;
    for (std::size_t i = 0; i < s.size(); ++i)
        s.mass[i] = i % 3 == 0 ? 3.0 : 1.0;
    Simulation sim(State::from_snapshot(s), LinearSpring{}, dt);
    for (std::size_t i = 0; i < s.size(); ++i) {
        sim.state().vx[i] = 1e-2 * std::sin(2.1 * i + 0.3);
        sim.state().vy[i] = 1e-2 * std::cos(1.3 * i + 0.1);
    }
    sim.set_damping(damping);
    return sim;
}

double total_energy(Simulation& sim) {
    return sim.compute_forces_and_totals().energy + kinetic_energy(sim.state());
}

} // namespace

TEST(Dynamics, MomentumConservedInPeriodicCell) {
    Simulation sim = warm_crystal(0.02);
    State& st = sim.state();
    auto momentum = [&](int d) {
        double p = 0.0;
        for (std::size_t i = 0; i < st.size(); ++i)
            p += (d == 0 ? st.vx[i] : st.vy[i]) / st.inv_mass[i];
        return p;
    };
    const double px0 = momentum(0), py0 = momentum(1);
    sim.advance(2000);
    EXPECT_NEAR(momentum(0), px0, 1e-13);
    EXPECT_NEAR(momentum(1), py0, 1e-13);
}

TEST(Dynamics, EnergyErrorFallsAsDtSquared) {
    // Max |E(t) - E(0)| over a fixed time, for three time steps: fitted slope in log-log ~ 2.
    std::vector<double> ldt, lerr;
    for (double dt : {0.04, 0.02, 0.01}) {
        Simulation sim = warm_crystal(dt);
        const double e0 = total_energy(sim);
        double err = 0.0;
        const long steps = static_cast<long>(std::llround(20.0 / dt));
        for (long s = 0; s < steps; s += 5) {
            sim.advance(5);
            err = std::max(err, std::abs(total_energy(sim) - e0));
        }
        ldt.push_back(std::log(dt));
        lerr.push_back(std::log(err));
    }
    const double mx = std::accumulate(ldt.begin(), ldt.end(), 0.0) / 3;
    const double my = std::accumulate(lerr.begin(), lerr.end(), 0.0) / 3;
    double sxy = 0, sxx = 0;
    for (int k = 0; k < 3; ++k) {
        sxy += (ldt[k] - mx) * (lerr[k] - my);
        sxx += (ldt[k] - mx) * (ldt[k] - mx);
    }
    EXPECT_NEAR(sxy / sxx, 2.0, 0.15);
}

TEST(Dynamics, FreeDampedGrainDecaysExactlyExponentially) {
    for (double b : {0.0, 1e-3, 0.5, 50.0}) {
        Snapshot s;
        s.box = Box{10.0, 10.0, true, true};
        s.x = {5.0};
        s.y = {5.0};
        s.diameter = {1.0};
        s.mass = {0.3};
        const double dt = 0.01;
        Simulation sim(State::from_snapshot(s), LinearSpring{}, dt);
        sim.set_damping(b);
        sim.state().vx[0] = 1.5;
        sim.state().vy[0] = -0.5;
        sim.advance(300);
        const double f = std::exp(-b * sim.time() / 0.3);
        EXPECT_NEAR(sim.state().vx[0] / (1.5 * f), 1.0, 1e-12) << b;
        EXPECT_NEAR(sim.state().vy[0] / (-0.5 * f), 1.0, 1e-12) << b;
    }
}

TEST(Dynamics, DampedPairMatchesClosedForm) {
    // Two equal grains pressed together, released: relative overlap obeys
    // mu x'' = -k x - (b/2)... with damping on each grain; centre of mass still. Compare the
    // overlap with the exact damped-oscillator solution while in contact, from underdamped to
    // strongly overdamped.
    for (double b : {0.0, 0.05, 2.0, 20.0}) {
        const double m = 1.0, k = 1.0, x0 = 0.01; // k = eps/s^2 with eps = s = 1
        Snapshot s;
        s.box = Box{10.0, 10.0, true, true};
        s.x = {5.0 - 0.5 + 0.5 * x0, 5.0 + 0.5 - 0.5 * x0};
        s.y = {5.0, 5.0};
        s.diameter = {1.0, 1.0};
        s.mass = {m, m};
        // Relative coordinate: overlap q = s - r; (m/2) q'' = -k q - (b/2) q'.
        const double gamma = b / m, w0 = std::sqrt(2 * k / m);
        const double dt = std::min(0.002, 0.2 / std::max(gamma, 1e-9));
        Simulation sim(State::from_snapshot(s), LinearSpring{}, dt);
        sim.set_damping(b);
        auto exact = [&](double t) {
            const double h = 0.5 * gamma; // q'' + gamma q' + w0^2 q = 0, q(0) = x0, q'(0) = 0
            if (h < w0) {
                const double wd = std::sqrt(w0 * w0 - h * h);
                return x0 * std::exp(-h * t) * (std::cos(wd * t) + h / wd * std::sin(wd * t));
            }
            const double r = std::sqrt(h * h - w0 * w0), l1 = -h + r, l2 = -h - r;
            return x0 * (l2 * std::exp(l1 * t) - l1 * std::exp(l2 * t)) / (l2 - l1);
        };
        const double t_end = b < 1.0 ? 0.5 : (b < 10.0 ? 1.0 : 5.0); // still in contact
        const long steps = static_cast<long>(t_end / dt);
        sim.advance(steps);
        const double q =
            1.0 - (sim.state().xr[1] + sim.state().ux[1] - sim.state().xr[0] - sim.state().ux[0]);
        ASSERT_GT(q, 0.0);
        EXPECT_NEAR(q / exact(sim.time()), 1.0, 2e-3) << "b = " << b;
    }
}

TEST(Fire, ReachesItsForceTolerance) {
    Snapshot s = test::random_packing(40, 7.0, 6.0, true, 5);
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    FireParams p;
    p.force_tol = 1e-12;
    const FireResult r = fire_minimize(sim, p);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(r.max_force, 1e-12);
    sim.compute_forces();
    for (std::size_t i = 0; i < s.size(); ++i) {
        EXPECT_LT(std::abs(sim.state().fx[i]), 1e-12);
        EXPECT_LT(std::abs(sim.state().fy[i]), 1e-12);
    }
}

TEST(Drive, PrescribedCoordinateFollowsSine) {
    Snapshot s = test::device_lattice();
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    sim.start_drive(Drive{s.ports.input, 1e-6, 14.9, 0.0, true});
    const double y0 = sim.state().uy[s.ports.input];
    for (int k = 0; k < 5; ++k) {
        sim.advance(77);
        // Within the rotated phase's bound (the next test), not the library's sine to the ulp.
        EXPECT_NEAR(sim.state().ux[s.ports.input], 1e-6 * std::sin(14.9 * sim.time()), 1e-19);
        EXPECT_NEAR(sim.state().vx[s.ports.input], 1e-6 * 14.9 * std::cos(14.9 * sim.time()),
                    1.49e-18);
        EXPECT_EQ(sim.state().uy[s.ports.input], y0);
    }
}

TEST(Drive, RotatedPhaseStaysOnTheSineOverLongRunsAndDtChanges) {
    // The drive's sine and cosine advance by a rotation between anchors. At every step of 2e5,
    // through a change of dt, they must agree with the library's at sim.time() within the
    // rotation's rounding (64 steps of a few ulp: 3e-14) plus the rounding of the time itself,
    // which moves either phase by up to omega ulp(t) (relative to the amplitude).
    Snapshot s = test::device_lattice();
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    const double a = 1e-6, w = 14.9, t0 = 0.37;
    const std::size_t g = s.ports.input;
    sim.start_drive(Drive{static_cast<int>(g), a, w, t0, true});
    long samples = 0, outside = 0;
    double worst = 0.0;
    sim.set_sampler(
        1,
        [&](Simulation& x) {
            const double t = x.time(), ph = w * (t - t0);
            const double tol = 3e-14 + 4.0 * w * (std::nextafter(t, 2.0 * t) - t);
            const double ex = std::abs(x.state().ux[g] - a * std::sin(ph)) / a;
            const double ev = std::abs(x.state().vx[g] - a * w * std::cos(ph)) / (a * w);
            outside += ex > tol || ev > tol;
            worst = std::max(worst, std::max(ex, ev) / tol);
            ++samples;
        },
        false);
    sim.advance(100000);
    sim.set_dt(7e-4);
    for (int k = 0; k < 10; ++k)
        sim.advance(10000);
    EXPECT_EQ(samples, 200000);
    EXPECT_EQ(outside, 0) << "worst error / bound " << worst;
    EXPECT_GT(worst, 0.0) << "the rotation runs between anchors: not every step is the library's";
}

TEST(Drive, RestartWithAnotherFrequencyTurnsAtTheNewOne) {
    // A second drive at the same dt must not keep the first one's step rotation.
    Snapshot s = test::device_lattice();
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    const std::size_t g = s.ports.input;
    sim.start_drive(Drive{static_cast<int>(g), 1e-6, 1.0, 0.0, true});
    sim.advance(100);
    sim.stop_drive();
    const double t0 = sim.time();
    sim.start_drive(Drive{static_cast<int>(g), 1e-6, 20.0, t0, true});
    for (int k = 0; k < 70; ++k) {
        sim.advance(1);
        const double ph = 20.0 * (sim.time() - t0);
        EXPECT_NEAR(sim.state().ux[g], 1e-6 * std::sin(ph), 1e-19) << k;
        EXPECT_NEAR(sim.state().vx[g], 1e-6 * 20.0 * std::cos(ph), 2e-18) << k;
    }
}

TEST(Relax, DeviceReachesTargetPressureWithWalls) {
    for (double p : {1e-8, 1e-4, 0.1}) {
        Snapshot s = test::device_lattice();
        Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
        const RelaxResult r = relax_to_pressure(sim, PressureTarget{p, true, -1, 1e-6, 60});
        EXPECT_TRUE(r.converged);
        EXPECT_NEAR(r.pressure / p, 1.0, 1e-6);
        const ForceTotals t = sim.compute_forces_and_totals();
        EXPECT_EQ(t.pair_contacts + t.wall_contacts, 90u) << p;
    }
}

TEST(Events, FireInTimeOrderAndStop) {
    Snapshot s = test::device_lattice();
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    EventQueue q;
    std::vector<long> at;
    q.schedule({50, EventKind::sample, 0, [&](Simulation& x) { at.push_back(x.step_index()); }});
    q.schedule({10, EventKind::sample, 20, [&](Simulation& x) { at.push_back(x.step_index()); }});
    q.schedule({95, EventKind::stop, 0, nullptr});
    q.schedule({200, EventKind::sample, 0, [&](Simulation& x) { at.push_back(-x.step_index()); }});
    const RunReport r = run_events(sim, q);
    EXPECT_TRUE(r.stopped);
    EXPECT_EQ(sim.step_index(), 95);
    EXPECT_EQ(at, (std::vector<long>{10, 30, 50, 50, 70, 90}));
}

TEST(Failure, NonFiniteStateStopsWithLastGoodSaved) {
    Snapshot s = test::device_lattice();
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    sim.advance(10);
    sim.checkpoint();
    const double saved = sim.state().ux[7];
    sim.state().vx[7] = std::nan("");
    try {
        sim.advance(100);
        FAIL() << "a NaN velocity must stop the run";
    } catch (const NonFiniteState& e) {
        EXPECT_NE(std::string(e.what()).find("grain 7"), std::string::npos) << e.what();
    }
    EXPECT_EQ(sim.last_good().state.ux[7], saved);
    EXPECT_TRUE(std::isfinite(sim.last_good().state.vx[7]));
}

TEST(Sampler, PhaseCountsFromItsStart) {
    // Set at step 3 with every = 4: runs after steps 7 and 11, not at multiples of 4.
    Snapshot s = test::device_lattice();
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    sim.advance(3);
    std::vector<long> at;
    sim.set_sampler(4, [&](Simulation& x) { at.push_back(x.step_index()); });
    sim.advance(9);
    EXPECT_EQ(at, (std::vector<long>{7, 11}));
}

TEST(FixedNetwork, FallbackCountSurvivesInvalidation) {
    Snapshot s = test::device_lattice();
    for (double& d : s.diameter)
        d *= 1.01;
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    sim.use_fixed_network(true);
    sim.state().vx[0] = 50.0; // moves far: the network must give way
    sim.advance(200);
    ASSERT_GE(sim.forces().fixed_network_fallback_step(), 0);
    EXPECT_EQ(sim.forces().fixed_network_fallbacks(), 1);
    sim.invalidate_structure(); // a protocol's resize
    EXPECT_EQ(sim.forces().fixed_network_fallback_step(), -1);
    EXPECT_EQ(sim.forces().fixed_network_fallbacks(), 1);
}

TEST(FixedNetwork, MarginAccountsForMotionSinceTheListBuild) {
    // Two grains just outside the list's reach when it is built, then moved towards each other
    // by less than skin/2 each (no rebuild): a network built now must still see them meet, so
    // the run matches the same run on the Verlet list alone.
    Snapshot s;
    s.box = Box{20.0, 20.0, true, true};
    const double skin = 0.3;
    s.x = {5.0, 5.0 + 1.0 + skin + 0.01};
    s.y = {5.0, 5.0};
    s.diameter = {1.0, 1.0};
    s.mass = {1.0, 1.0};
    auto run = [&](bool fixed) {
        Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3, 1, skin);
        sim.compute_forces(); // builds the list: the pair is not in it
        sim.state().ux[0] = 0.14;
        sim.state().ux[1] = -0.14; // gap now 0.03
        sim.use_fixed_network(fixed);
        sim.state().vx[0] = 1.0;
        sim.state().vx[1] = -1.0;
        sim.advance(60); // free flight would overlap them by 0.09
        return sim.state();
    };
    const State a = run(true), b = run(false);
    ASSERT_LT(b.vx[0], 0.999) << "the grains must collide";
    EXPECT_NEAR(a.ux[0], b.ux[0], 1e-12);
    EXPECT_NEAR(a.vx[0], b.vx[0], 1e-12);
}

TEST(Determinism, DrivenSampledFusedRunBitIdenticalToStepByStep) {
    // The drive and a positions-only sampler keep the fused half-kicks; stepping one at a time
    // never fuses. Both must give the same bits, on the fixed network and on the Verlet list.
    for (bool fixed : {true, false}) {
        Snapshot s = test::device_lattice();
        for (double& d : s.diameter)
            d *= 1.02;
        std::vector<double> seen_a, seen_b;
        auto run = [&](bool one_by_one, std::vector<double>& seen) {
            Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
            sim.set_damping(1e-3);
            sim.use_fixed_network(fixed);
            sim.start_drive(Drive{s.ports.input, 1e-3, 14.9, 0.0, false});
            sim.set_sampler(
                3, [&](Simulation& x) { seen.push_back(x.state().ux[s.ports.output]); }, false);
            if (one_by_one)
                for (int k = 0; k < 3000; ++k)
                    sim.advance(1);
            else
                sim.advance(3000);
            return sim.state();
        };
        const State a = run(false, seen_a), b = run(true, seen_b);
        EXPECT_TRUE(same_bits(a.ux, b.ux)) << fixed;
        EXPECT_TRUE(same_bits(a.uy, b.uy)) << fixed;
        EXPECT_TRUE(same_bits(a.vx, b.vx)) << fixed;
        EXPECT_TRUE(same_bits(a.vy, b.vy)) << fixed;
        EXPECT_TRUE(same_bits(seen_a, seen_b)) << fixed;
        EXPECT_EQ(seen_a.size(), 1000u);
    }
}

TEST(Sampler, ChangingTheDriveInsideTheLoopIsRefused) {
    Snapshot s = test::device_lattice();
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    sim.start_drive(Drive{s.ports.input, 1e-6, 14.9, 0.0, false});
    sim.set_sampler(10, [](Simulation& x) { x.stop_drive(); });
    EXPECT_THROW(sim.advance(100), std::logic_error);
}
