// The box barostat: refusals, and a damped packing relaxes to the target pressure without
// ringing. (Without a barostat every other test runs unchanged, bit for bit.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include "barostat.hpp"
#include "barostat_method.hpp"
#include "body_state.hpp"
#include "helpers.hpp"
#include "model/contacts.hpp"
#include "simulation.hpp"
#include "thermal_helpers.hpp"

using namespace grains;

TEST(Barostat, WallsAndBadValuesRefused) {
    Simulation walled(State::from_snapshot(test::random_packing(20, 5.0, 5.0, true, 1)),
                      LinearSpring{}, 0.01);
    EXPECT_THROW(walled.add_method<BarostatMethod>(BoxBarostat{0.1}), std::invalid_argument);
    Simulation sim(State::from_snapshot(test::random_packing(20, 5.0, 5.0, false, 1)),
                   LinearSpring{}, 0.01);
    EXPECT_THROW(sim.add_method<BarostatMethod>(BoxBarostat{NAN}), std::invalid_argument);
    EXPECT_THROW(sim.add_method<BarostatMethod>(BoxBarostat{0.1, INFINITY}), std::invalid_argument);
    EXPECT_EQ(sim.method<BarostatMethod>(), nullptr);
    sim.add_method<BarostatMethod>(BoxBarostat{0.1});
    EXPECT_NE(sim.method<BarostatMethod>(), nullptr);
    EXPECT_GT(sim.method<BarostatMethod>()->settings().mass, 0.0);
    EXPECT_GT(sim.method<BarostatMethod>()->settings().damping, 0.0);
    sim.remove_method<BarostatMethod>();
    EXPECT_EQ(sim.method<BarostatMethod>(), nullptr);
}

// T = 0 with grain damping, from a compressed and from a dilated start.
void relaxes_without_ringing(double L, double target, unsigned seed) {
    Simulation sim(State::from_snapshot(test::random_packing(64, L, L, false, seed)),
                   LinearSpring{}, 0.05);
    sim.set_damping(0.5);
    sim.advance(2000); // at fixed box first: the random overlaps resolved
    const double a0 = sim.state().box.area();
    sim.add_method<BarostatMethod>(BoxBarostat{target});
    std::vector<double> area;
    for (int k = 0; k < 400; ++k) {
        sim.advance(100);
        area.push_back(sim.state().box.area());
    }
    const double a1 = area.back();
    const ForceTotals t = sim.compute_forces_and_totals();
    const double p = pressure_with_kinetic(sim.state(), t, false);
    EXPECT_NEAR(p / target, 1.0, 1e-6) << "P " << p << " target " << target;
    // Overshoot: how far the area went past its final value, relative to the whole change.
    double over = 0.0;
    for (double a : area)
        over = std::max(over, a1 > a0 ? a - a1 : a1 - a);
    const double rel = over / std::abs(a1 - a0);
    std::printf("barostat T=0: A %.6g -> %.6g, overshoot %.3g of the change, P/target - 1 = %.2g\n",
                a0, a1, rel, p / target - 1.0);
    EXPECT_LT(rel, 0.03);
}

TEST(Barostat, CompressedPackingRelaxesWithoutRinging) {
    relaxes_without_ringing(7.6, 0.01, 3);
}

TEST(Barostat, DilatedPackingRelaxesWithoutRinging) {
    relaxes_without_ringing(7.6, 0.2, 4);
}

// With the barostat on (isotropic or not), 1 and 2 threads give the same trajectory, bit for bit.
void threads_bit_identical(bool isotropic) {
    auto run = [isotropic](int threads) {
        State st = State::from_snapshot(test::random_packing(200, 14.0, 14.0, false, 9));
        std::mt19937_64 rng(5);
        std::normal_distribution<double> g(0.0, 0.05);
        for (std::size_t i = 0; i < st.size(); ++i) {
            st.vx[i] = g(rng);
            st.vy[i] = g(rng);
        }
        Simulation sim(std::move(st), LinearSpring{}, 0.02, threads);
        SimulationTestAccess::set_parallel_min(sim, 16);
        sim.add_method<BarostatMethod>(BoxBarostat{0.05, 0.0, -1.0, isotropic});
        sim.advance(1500);
        return sim.state();
    };
    const State a = run(1), b = run(2);
    EXPECT_EQ(std::memcmp(&a.box.Lx, &b.box.Lx, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a.box.Ly, &b.box.Ly, sizeof(double)), 0);
    EXPECT_EQ(a.ux, b.ux);
    EXPECT_EQ(a.uy, b.uy);
    EXPECT_EQ(a.vx, b.vx);
    EXPECT_NE(a.box.Lx, 14.0);
}

TEST(Barostat, ThreadsBitIdentical) {
    threads_bit_identical(true);
}

TEST(Barostat, AnisotropicThreadsBitIdentical) {
    threads_bit_identical(false);
}

// Diagonal stress from the contacts of a snapshot (brute force, no engine list).
DiagonalStress stress_from_contacts(const Simulation& sim) {
    const Snapshot s = sim.state().snapshot();
    DiagonalStress p;
    for_each_pair_contact(s, [&](const PairContact& c) {
        const double f = sim.forces().law().as<LinearSpring>().force_divr(c.r, c.s);
        p.xx += f * c.dx * c.dx;
        p.yy += f * c.dy * c.dy;
    });
    const State& st = sim.state();
    for (std::size_t i = 0; i < st.size(); ++i) {
        p.xx += st.vx[i] * st.vx[i] / st.inv_mass[i];
        p.yy += st.vy[i] * st.vy[i] / st.inv_mass[i];
    }
    p.xx /= st.box.area();
    p.yy /= st.box.area();
    return p;
}

// T = 0 with grain damping: a packing stretched in x and squeezed in y (P_yy well above P_xx)
// relaxes under the anisotropic barostat to P_xx = P_yy = target (from the contacts), where the
// isotropic one would keep the difference; the box changes its aspect ratio to get there.
TEST(Barostat, AnisotropicPackingRelaxesToTargetStress) {
    Simulation relax(State::from_snapshot(test::random_packing(64, 7.6, 7.6, false, 25)),
                     LinearSpring{}, 0.05);
    relax.set_damping(0.5);
    relax.advance(2000);
    State st = relax.state();
    scale_box_and_positions(st, 1.04, 0.96);
    Simulation sim(std::move(st), LinearSpring{}, 0.05);
    sim.set_damping(0.5);
    const double target = 0.05;
    sim.compute_forces();
    const DiagonalStress p0 = stress_from_contacts(sim);
    const double aspect0 = sim.state().box.Lx / sim.state().box.Ly;
    sim.add_method<BarostatMethod>(BoxBarostat{target, 0.0, -1.0, false});
    EXPECT_NEAR(sim.method<BarostatMethod>()->stress().xx / p0.xx, 1.0, 1e-12);
    EXPECT_NEAR(sim.method<BarostatMethod>()->stress().yy / p0.yy, 1.0, 1e-12);
    sim.advance(40000);
    const DiagonalStress p1 = stress_from_contacts(sim);
    const double aspect1 = sim.state().box.Lx / sim.state().box.Ly;
    std::printf("anisotropic barostat T=0: P_xx %.4g -> %.8g, P_yy %.4g -> %.8g, Lx/Ly %.4g -> "
                "%.4g\n",
                p0.xx, p1.xx, p0.yy, p1.yy, aspect0, aspect1);
    EXPECT_GT(p0.yy / p0.xx, 1.2);
    EXPECT_NEAR(p1.xx / target, 1.0, 1e-6);
    EXPECT_NEAR(p1.yy / target, 1.0, 1e-6);
    EXPECT_LT(aspect1, 0.98 * aspect0); // isotropic scaling keeps it exactly
}

// A periodic liquid (50 polydisperse disks, T ~ 0.01, no grain damping) under the barostat: the
// time-averaged P_inst is the target within its error, and so is the pressure recomputed from
// the state (pressure_with_kinetic over a fresh force pass, independent of the barostat's sums).
TEST(Barostat, ThermalLiquidAveragesToTarget) {
    const double target = 0.1;
    State st = State::from_snapshot(test::random_packing(50, 7.6, 7.6, false, 21));
    Simulation sim(std::move(st), LinearSpring{}, 0.05);
    sim.set_damping(0.5);
    sim.advance(2000);
    sim.set_damping(0.0);
    test::thermal_start(sim.state(), 0.01, 22);
    sim.add_method<BarostatMethod>(BoxBarostat{target});
    sim.advance(4000);
    std::vector<double> p_inst, p_state, temp;
    sim.set_sampler(10, [&](Simulation& s) {
        p_inst.push_back(s.method<BarostatMethod>()->pressure());
        const ForceTotals t = s.compute_forces_and_totals();
        p_state.push_back(pressure_with_kinetic(s.state(), t, false));
        temp.push_back(2.0 * kinetic_energy(s.state()) / (2.0 * s.state().size() - 2.0));
    });
    sim.advance(100000);
    sim.set_sampler(0, nullptr);
    const test::BlockMean p = test::block_mean(p_inst), q = test::block_mean(p_state);
    std::printf("barostat liquid: <P_inst> = %.5g +- %.2g, <p_kin> = %.5g +- %.2g, target %.3g; "
                "T %.4g -> %.4g\n",
                p.mean, p.error, q.mean, q.error, target, temp.front(), temp.back());
    EXPECT_LT(std::abs(p.mean - target), 4.0 * p.error);
    EXPECT_LT(p.error, 0.05 * target);
    EXPECT_LT(std::abs(q.mean - target), 4.0 * q.error);
}

// Grains that never touch: 40 grains at distinct x with vx = 0 (no forces: they stay in their
// columns), T = 1. P_inst = K / A with K = sum m vy^2 / 2 = N T_y / 2, and the box scaling keeps
// K A fixed (v ~ 1/L), so the damped box comes to rest at A = sqrt(K0 A0 / p) (closed form);
// undamped, the box oscillates and its virial gives p <A> = <K> + W <(dA/dt)^2> (the box is one
// more degree of freedom).
TEST(Barostat, IdealGas) {
    const double target = 1.0;
    auto gas = [] {
        Snapshot s = test::random_packing(40, 8.0, 8.0, false, 23);
        for (std::size_t i = 0; i < s.size(); ++i) {
            s.diameter[i] = 0.05;
            s.x[i] = (static_cast<double>(i) + 0.5) * s.box.Lx / static_cast<double>(s.size());
        }
        State st = State::from_snapshot(s);
        test::thermal_start(st, 1.0, 24);
        std::fill(st.vx.begin(), st.vx.end(), 0.0);
        return Simulation(std::move(st), LinearSpring{}, 0.05);
    };
    {
        Simulation sim = gas();
        const double ka = kinetic_energy(sim.state()) * sim.state().box.area();
        sim.add_method<BarostatMethod>(BoxBarostat{target});
        sim.advance(20000);
        const double a = sim.state().box.area(), k = kinetic_energy(sim.state());
        std::printf("barostat ideal gas, damped: A = %.8g, closed form %.8g; K/(pA) - 1 = %.2g\n",
                    a, std::sqrt(ka / target), k / (target * a) - 1.0);
        EXPECT_NEAR(a / std::sqrt(ka / target), 1.0, 1e-9);
        EXPECT_NEAR(k / (target * a), 1.0, 1e-9);
    }
    Simulation sim = gas();
    sim.add_method<BarostatMethod>(BoxBarostat{target, 0.0, 0.0});
    std::vector<double> diff, pa;
    sim.set_sampler(10, [&](Simulation& s) {
        const double a = s.state().box.area(), r = s.method<BarostatMethod>()->box_rate();
        pa.push_back(target * a);
        diff.push_back(target * a - kinetic_energy(s.state()) -
                       s.method<BarostatMethod>()->settings().mass * r * r);
    });
    sim.advance(100000);
    sim.set_sampler(0, nullptr);
    const test::BlockMean d = test::block_mean(diff), a = test::block_mean(pa);
    std::printf("barostat ideal gas, undamped: p<A> = %.5g +- %.2g, p<A> - <K> - W<A'^2> = %.3g "
                "+- %.2g\n",
                a.mean, a.error, d.mean, d.error);
    EXPECT_LT(std::abs(d.mean), 4.0 * d.error);
    EXPECT_LT(d.error, 0.02 * a.mean);
    EXPECT_EQ(sim.state().vx, AlignedVector<double>(40, 0.0));
}

namespace {

// 30 knobbed bodies (n = 0, 3, 6 in turn) at random in a periodic 7 x 7 box, moving.
Simulation knobbed_liquid() {
    const Box box{7.0, 7.0, true, true};
    std::mt19937_64 rng(27);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<BodySpec> b(30);
    for (std::size_t i = 0; i < b.size(); ++i) {
        b[i].x = box.Lx * u(rng);
        b[i].y = box.Ly * u(rng);
        b[i].theta = 6.283185307179586 * u(rng);
        b[i].vx = 0.1 * (u(rng) - 0.5);
        b[i].vy = 0.1 * (u(rng) - 0.5);
        b[i].omega = u(rng) - 0.5;
        b[i].mass = 0.5 + u(rng);
        b[i].geometry = KnobGeometry{static_cast<int>(i % 3) * 3, 1.0, 0.5};
    }
    return Simulation(make_body_state(box, 1.0, b), LinearSpring{}, 0.005);
}

} // namespace

// Knobbed bodies: the anisotropic barostat's (P_xx + P_yy) / 2, molecular virial per component,
// is the isotropic pressure_with_kinetic of the same state (molecular virial as a whole).
TEST(Barostat, AnisotropicStressOfKnobbedBodiesTracesToPressure) {
    Simulation sim = knobbed_liquid();
    const ForceTotals t = sim.compute_forces_and_totals();
    ASSERT_GT(t.pair_contacts, 10u);
    const double p = pressure_with_kinetic(sim.state(), t);
    sim.add_method<BarostatMethod>(BoxBarostat{0.1, 0.0, -1.0, false});
    const DiagonalStress& s = sim.method<BarostatMethod>()->stress();
    std::printf("knobbed stress: P_xx %.6g, P_yy %.6g, p %.6g\n", s.xx, s.yy, p);
    EXPECT_NEAR(0.5 * (s.xx + s.yy) / p, 1.0, 1e-12);
    EXPECT_GT(std::abs(s.xx - s.yy), 1e-3 * p); // the components are not the same number
}

// The same bodies, isotropic: the barostat's pressure as it is set up (before any step) is the
// molecular pressure_with_kinetic, the virial made molecular once (the setup's totals already
// are), and a run of one step starts from the same value.
TEST(Barostat, IsotropicPressureOfKnobbedBodiesAtSetUpIsMolecularOnce) {
    Simulation sim = knobbed_liquid();
    const ForceTotals t = sim.compute_forces_and_totals();
    ASSERT_GT(t.pair_contacts, 10u);
    const double p = pressure_with_kinetic(sim.state(), t);
    sim.add_method<BarostatMethod>(BoxBarostat{0.1, 0.0, -1.0, true});
    EXPECT_NEAR(sim.method<BarostatMethod>()->pressure() / p, 1.0, 1e-12);
}
