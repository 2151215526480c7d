// The wall piston: refusals, a T = 0 packing relaxes to the target normal stress, the wall's
// energy is conserved without damping, time averages of a thermal liquid and of an ideal gas,
// a rising wall keeps every contact listed, and threads give the same trajectory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

#include "barostat_method.hpp"
#include "body_state.hpp"
#include "helpers.hpp"
#include "model/contacts.hpp"
#include "piston.hpp"
#include "piston_method.hpp"
#include "simulation.hpp"
#include "thermal_helpers.hpp"

using namespace grains;

namespace {

// Normal stress from the contacts of a snapshot, independently of the engine:
// P_yy = (1/A) [sum m vy^2 + sum_pairs f_y dy + sum_walls F d].
double normal_stress(const Simulation& sim) {
    const State& st = sim.state();
    const Snapshot s = st.snapshot();
    const LinearSpring law = sim.forces().law().as<LinearSpring>();
    double w = 0.0;
    for_each_pair_contact(
        s, [&](const PairContact& c) { w += law.force_divr(c.r, c.s) * c.dy * c.dy; });
    for_each_wall_contact(s, [&](std::size_t i, const WallContact& c) {
        w += wall_ghost_virial(law, c, s.diameter[i]);
    });
    for (std::size_t i = 0; i < st.size(); ++i)
        w += st.vy[i] * st.vy[i] / st.inv_mass[i];
    return w / st.box.area();
}

// The grains' forces on the bottom and the top wall, from the contacts of a snapshot.
std::pair<double, double> wall_forces(const Simulation& sim) {
    const Snapshot s = sim.state().snapshot();
    double bottom = 0.0, top = 0.0;
    for_each_wall_contact(s, [&](std::size_t i, const WallContact& c) {
        (c.normal > 0 ? bottom : top) +=
            sim.forces().law().as<LinearSpring>().force(c.gap, s.diameter[i]);
    });
    return {bottom, top};
}

// H = K + E + W v^2 / 2 + p Lx Ly: conserved by the undamped piston, non-increasing with damping.
double piston_enthalpy(Simulation& sim) {
    const ForceTotals t = sim.compute_forces_and_totals();
    const WallPiston& p = sim.method<PistonMethod>()->settings();
    const Box& b = sim.state().box;
    return kinetic_energy(sim.state()) + t.energy +
           0.5 * p.mass * sim.method<PistonMethod>()->wall_rate() *
               sim.method<PistonMethod>()->wall_rate() +
           p.target_pressure * b.Lx * b.Ly;
}

// 40 polydisperse disks between walls, overlaps of the random start resolved by damping.
Simulation walled_packing(double Lx, double Ly, unsigned seed, double dt = 0.05) {
    Simulation sim(State::from_snapshot(test::random_packing(40, Lx, Ly, true, seed)),
                   LinearSpring{}, dt);
    sim.set_damping(0.5);
    sim.advance(2000);
    sim.set_damping(0.0);
    return sim;
}

} // namespace

TEST(Piston, Refusals) {
    Simulation periodic(State::from_snapshot(test::random_packing(20, 5.0, 5.0, false, 1)),
                        LinearSpring{}, 0.01);
    EXPECT_THROW(periodic.add_method<PistonMethod>(WallPiston{0.1}), std::invalid_argument);
    Simulation sim(State::from_snapshot(test::random_packing(20, 5.0, 5.0, true, 1)),
                   LinearSpring{}, 0.01);
    EXPECT_THROW(sim.add_method<PistonMethod>(WallPiston{-0.1}), std::invalid_argument);
    EXPECT_THROW(sim.add_method<PistonMethod>(WallPiston{0.0}), std::invalid_argument);
    EXPECT_THROW(sim.add_method<PistonMethod>(WallPiston{NAN}), std::invalid_argument);
    EXPECT_THROW(sim.add_method<PistonMethod>(WallPiston{0.1, INFINITY}), std::invalid_argument);
    EXPECT_THROW(sim.add_method<PistonMethod>(WallPiston{0.1, 1.0, NAN}), std::invalid_argument);
    EXPECT_EQ(sim.method<PistonMethod>(), nullptr);
    sim.add_method<PistonMethod>(WallPiston{0.1});
    EXPECT_NE(sim.method<PistonMethod>(), nullptr);
    EXPECT_GT(sim.method<PistonMethod>()->settings().mass, 0.0);
    EXPECT_GT(sim.method<PistonMethod>()->settings().damping, 0.0);
    EXPECT_THROW(sim.add_method<BarostatMethod>(BoxBarostat{0.1}), std::invalid_argument);
    sim.use_fixed_network(true);
    EXPECT_THROW(sim.advance(1), std::logic_error);
    sim.use_fixed_network(false);
    sim.start_drive(Drive{0, 1e-3, 1.0});
    EXPECT_THROW(sim.advance(1), std::logic_error);
    sim.stop_drive();
    sim.advance(10);
    sim.remove_method<PistonMethod>();
    EXPECT_EQ(sim.method<PistonMethod>(), nullptr);
}

// T = 0 with grain damping and the default (critical) piston, from a compressed and from a
// dilated start: the wall comes to rest where the normal stress, computed from the contacts,
// is the target, and H = K + E + W v^2/2 + p Lx Ly decreased all the way.
void relaxes_to_target(double ly, double target, unsigned seed) {
    Simulation sim = walled_packing(6.0, ly, seed);
    sim.set_damping(0.5);
    const double ly0 = sim.state().box.Ly, p0 = normal_stress(sim);
    sim.add_method<PistonMethod>(WallPiston{target});
    double h_prev = piston_enthalpy(sim), h0 = h_prev, rise = 0.0;
    for (int k = 0; k < 400; ++k) {
        sim.advance(100);
        const double h = piston_enthalpy(sim);
        rise = std::max(rise, h - h_prev);
        h_prev = h;
    }
    const double lx = sim.state().box.Lx;
    const double p_yy = normal_stress(sim);
    const auto [bottom, top] = wall_forces(sim);
    std::printf(
        "piston T=0: P_yy %.3g, Ly %.6g -> %.6g, P_yy/target - 1 = %.2g, F_top/(p Lx) - 1 = %.2g, "
        "largest rise of H %.2g of its drop %.3g\n",
        p0, ly0, sim.state().box.Ly, p_yy / target - 1.0, top / (target * lx) - 1.0, rise,
        h0 - h_prev);
    EXPECT_GT(std::abs(sim.state().box.Ly - ly0), 0.01);
    EXPECT_GT((sim.state().box.Ly - ly0) * (p0 - target), 0.0); // rises if it was over the target
    EXPECT_NEAR(p_yy / target, 1.0, 1e-6);
    EXPECT_NEAR(top / (target * lx), 1.0, 1e-6);
    EXPECT_NEAR(bottom / (target * lx), 1.0, 1e-6);
    EXPECT_NEAR(sim.method<PistonMethod>()->wall_force() / top, 1.0, 1e-12);
    EXPECT_LT(rise, 1e-9 * (h0 - h_prev));
}

TEST(Piston, CompressedPackingRelaxesToTarget) {
    relaxes_to_target(5.6, 0.01, 3);
}

TEST(Piston, DilatedPackingRelaxesToTarget) {
    relaxes_to_target(7.0, 0.3, 4);
}

// Knobbed bodies (n = 0, 3, 6) at T = 0 under the piston: the wall comes to rest where the force
// of all sites on it, knobs included (summed here from the snapshot), is p Lx.
TEST(Piston, KnobbedBodiesPushWithEverySite) {
    const Box box{6.0, 7.0, true, false};
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<BodySpec> b(24);
    for (std::size_t i = 0; i < b.size(); ++i) {
        b[i].x = box.Lx * u(rng);
        b[i].y = 0.6 + (box.Ly - 1.2) * u(rng);
        b[i].theta = 6.283185307179586 * u(rng);
        b[i].mass = 0.5 + u(rng);
        b[i].geometry = KnobGeometry{static_cast<int>(i % 3) * 3, 1.0, 0.5};
    }
    Simulation sim(make_body_state(box, 1.0, b), LinearSpring{}, 0.005);
    sim.set_damping(0.5);
    sim.set_rotational_damping(0.1);
    sim.advance(4000);
    const double target = 0.05;
    sim.add_method<PistonMethod>(WallPiston{target});
    sim.advance(80000); // plastic rearrangements go on for a while
    const Snapshot s = sim.state().snapshot();
    const auto& inv_mass = sim.state().inv_mass; // knob sites: +inf
    double top = 0.0;
    int knobs_on_top = 0;
    for_each_wall_contact(s, [&](std::size_t i, const WallContact& c) {
        if (c.normal > 0)
            return;
        top += sim.forces().law().as<LinearSpring>().force(c.gap, s.diameter[i]);
        knobs_on_top += std::isfinite(inv_mass[i]) ? 0 : 1;
    });
    std::printf("knobbed piston T=0: Ly 7 -> %.5g, F_top/(p Lx) - 1 = %.2g, %d knob sites on the "
                "top wall\n",
                sim.state().box.Ly, top / (target * box.Lx) - 1.0, knobs_on_top);
    EXPECT_GT(knobs_on_top, 0);
    EXPECT_NEAR(top / (target * box.Lx), 1.0, 1e-6);
}

// Without any damping the grains and the wall form one Hamiltonian system: H fluctuates by
// O(dt^2) (velocity Verlet) and does not drift. A wrong F_top (not -dE/dLy) would break both.
TEST(Piston, UndampedEnthalpyErrorScalesAsDtSquared) {
    auto spread = [](double dt) {
        Simulation sim = walled_packing(6.0, 7.0, 5);
        test::thermal_start(sim.state(), 0.01, 6);
        sim.set_dt(dt);
        sim.add_method<PistonMethod>(WallPiston{0.1, 0.0, 0.0});
        const double h0 = piston_enthalpy(sim);
        double worst = 0.0;
        const long steps = std::lround(20.0 / dt);
        for (int k = 0; k < 40; ++k) {
            sim.advance(steps / 40);
            worst = std::max(worst, std::abs(piston_enthalpy(sim) - h0));
        }
        return worst;
    };
    const double e1 = spread(0.04), e2 = spread(0.02);
    std::printf("piston undamped: max |H - H0| %.3g at dt 0.04, %.3g at dt 0.02 (ratio %.2f)\n", e1,
                e2, e1 / e2);
    EXPECT_GT(e1 / e2, 3.0);
    EXPECT_LT(e1 / e2, 5.0);
}

// A walled liquid (40 polydisperse disks, T ~ 0.01, no damping anywhere) under an undamped
// piston: the time-averaged F_top / Lx is the target, and so is the normal stress from the
// contacts (the virial theorem in y: an independent check of F_top). A noiseless damped piston
// would cool the liquid (it drains the wall's thermal energy), so the thermal tests run with
// gamma = 0, Andersen's NPH.
TEST(Piston, ThermalLiquidAveragesToTarget) {
    const double target = 0.1;
    Simulation sim = walled_packing(6.0, 7.0, 7);
    test::thermal_start(sim.state(), 0.01, 8);
    sim.add_method<PistonMethod>(WallPiston{target, 0.0, 0.0});
    sim.advance(4000); // equilibrate
    std::vector<double> f_top, p_yy, p_iso, temp;
    sim.set_sampler(10, [&](Simulation& s) {
        f_top.push_back(s.method<PistonMethod>()->wall_force() / s.state().box.Lx);
        p_yy.push_back(normal_stress(s));
    });
    sim.advance(100000);
    sim.set_sampler(0, nullptr);
    const test::BlockMean f = test::block_mean(f_top), y = test::block_mean(p_yy);
    std::printf("piston liquid: <F_top>/Lx = %.5g +- %.2g, <P_yy> = %.5g +- %.2g, target %.3g\n",
                f.mean, f.error, y.mean, y.error, target);
    EXPECT_LT(std::abs(f.mean - target), 4.0 * f.error);
    EXPECT_LT(f.error, 0.05 * target);
    EXPECT_LT(std::abs(y.mean - target), 4.0 * y.error);
    EXPECT_LT(y.error, 0.05 * target);
}

// The pressure formula against the walls: at fixed walls, the time-averaged force on the walls
// / Lx equals the time-averaged normal stress P_yy (virial theorem in y, exact). The isotropic
// pressure_with_kinetic = (P_xx + P_yy) / 2 is printed beside it: a confined liquid is layered at
// the walls, so its tangential stress P_xx differs from P_yy by a wall tension over Ly.
TEST(Piston, FixedWallsNormalStressMatchesWallForce) {
    Simulation sim = walled_packing(6.0, 6.3, 9);
    test::thermal_start(sim.state(), 0.01, 10);
    sim.advance(4000);
    std::vector<double> p_kin, diff_kin, diff_yy, f_wall;
    sim.set_sampler(10, [&](Simulation& s) {
        const ForceTotals t = s.compute_forces_and_totals();
        const auto [bottom, top] = wall_forces(s);
        const double f = 0.5 * (bottom + top) / s.state().box.Lx;
        f_wall.push_back(f);
        p_kin.push_back(pressure_with_kinetic(s.state(), t));
        diff_kin.push_back(p_kin.back() - f);
        diff_yy.push_back(normal_stress(s) - f);
    });
    sim.advance(100000);
    sim.set_sampler(0, nullptr);
    const test::BlockMean k = test::block_mean(p_kin), w = test::block_mean(f_wall);
    const test::BlockMean d = test::block_mean(diff_kin), dy = test::block_mean(diff_yy);
    std::printf("fixed walls: <F_wall>/Lx = %.5g +- %.2g, <P_yy> - <F_wall>/Lx = %.3g +- %.2g; "
                "<p_kin> = %.5g +- %.2g, <p_kin> - <F_wall>/Lx = %.3g +- %.2g\n",
                w.mean, w.error, dy.mean, dy.error, k.mean, k.error, d.mean, d.error);
    EXPECT_LT(std::abs(dy.mean), 4.0 * dy.error);
    EXPECT_LT(dy.error, 0.01 * w.mean);
    EXPECT_LT(w.error, 0.05 * w.mean);
}

// Grains that never touch: 40 grains of diameter 0.05 at distinct x with vx = 0 (walls push
// along y only, so they stay in their columns), between the bottom wall and the piston, T = 1.
// The virials of grains and wall give p <A> = N <T_y> + W <v_w^2> + <sum_walls F d>, the ideal
// gas with the wall as one more particle (T_y = sum m vy^2 / N; the last term, the grains'
// penetration into the walls, is small and printed). The wall is light (W = 4) so that the run
// holds many of its oscillations.
TEST(Piston, IdealGasObeysPvEqualsNT) {
    Snapshot s = test::random_packing(40, 6.0, 6.7, true, 11);
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.diameter[i] = 0.05;
        s.x[i] = (static_cast<double>(i) + 0.5) * s.box.Lx / static_cast<double>(s.size());
    }
    State st = State::from_snapshot(s);
    test::thermal_start(st, 1.0, 12);
    std::fill(st.vx.begin(), st.vx.end(), 0.0);
    Simulation sim(std::move(st), LinearSpring{}, 0.01);
    const double target = 1.0;
    sim.add_method<PistonMethod>(WallPiston{target, 4.0, 0.0});
    sim.advance(5000);
    std::vector<double> pa, nt, wall, diff;
    sim.set_sampler(10, [&](Simulation& s) {
        const State& st = s.state();
        double mvy2 = 0.0;
        for (std::size_t i = 0; i < st.size(); ++i)
            mvy2 += st.vy[i] * st.vy[i] / st.inv_mass[i];
        const double a = st.box.area(), w = s.method<PistonMethod>()->settings().mass *
                                            s.method<PistonMethod>()->wall_rate() *
                                            s.method<PistonMethod>()->wall_rate();
        pa.push_back(target * a);
        nt.push_back(mvy2);
        wall.push_back(normal_stress(s) * a - mvy2);
        diff.push_back(target * a - normal_stress(s) * a - w);
    });
    sim.advance(200000);
    sim.set_sampler(0, nullptr);
    const test::BlockMean a = test::block_mean(pa), t = test::block_mean(nt),
                          v = test::block_mean(wall);
    const test::BlockMean d = test::block_mean(diff);
    std::printf("piston ideal gas: p<A> = %.5g +- %.2g, N<T_y> = %.5g +- %.2g, <sum F d> = %.2g; "
                "p<A> - N<T_y> - W<v^2> - <sum F d> = %.3g +- %.2g\n",
                a.mean, a.error, t.mean, t.error, v.mean, d.mean, d.error);
    EXPECT_LT(std::abs(d.mean), 4.0 * d.error);
    EXPECT_LT(d.error, 0.02 * a.mean);
    EXPECT_EQ(sim.state().vx, AlignedVector<double>(40, 0.0)); // the grains never touched
}

// A packing released under a low pressure pushes the wall far up: the list, built on a cell grid
// of the current Ly, keeps every contact (checked by brute force after every step), and the
// forces match the model's reference forces at the end.
TEST(Piston, RisingWallKeepsEveryContactListed) {
    Simulation sim(State::from_snapshot(test::random_packing(60, 6.0, 5.0, true, 13)),
                   LinearSpring{}, 0.02);
    const double ly0 = sim.state().box.Ly;
    sim.add_method<PistonMethod>(WallPiston{1e-3});
    long missed = 0, contacts = 0;
    sim.set_sampler(1, [&](Simulation& s) {
        missed += s.forces().list().find_missed_contact(s.state()).first >= 0 ? 1 : 0;
        for_each_pair_contact(s.state().snapshot(), [&](const PairContact&) { ++contacts; });
    });
    sim.advance(3000);
    sim.set_sampler(0, nullptr);
    const double ly1 = sim.state().box.Ly;
    std::printf("rising wall: Ly %.3g -> %.3g, %ld contacts seen, %ld steps missed one\n", ly0, ly1,
                contacts, missed);
    EXPECT_GT(ly1, 1.5 * ly0);
    EXPECT_GT(contacts, 1000);
    EXPECT_EQ(missed, 0);
    std::vector<double> fx, fy;
    test::reference_forces(sim.state().snapshot(), fx, fy);
    sim.compute_forces();
    for (std::size_t i = 0; i < fx.size(); ++i) {
        EXPECT_NEAR(sim.state().fx[i], fx[i], 1e-12);
        EXPECT_NEAR(sim.state().fy[i], fy[i], 1e-12);
    }
}

// With the piston on, 1 and 2 threads give the same trajectory, bit for bit.
TEST(Piston, ThreadsBitIdentical) {
    auto run = [](int threads) {
        State st = State::from_snapshot(test::random_packing(200, 10.0, 18.0, true, 14));
        test::thermal_start(st, 0.01, 15);
        Simulation sim(std::move(st), LinearSpring{}, 0.02, threads);
        SimulationTestAccess::set_parallel_min(sim, 16);
        sim.add_method<PistonMethod>(WallPiston{0.05});
        sim.advance(1500);
        return sim.state();
    };
    const State a = run(1), b = run(2);
    EXPECT_EQ(a.box.Ly, b.box.Ly);
    EXPECT_EQ(a.ux, b.ux);
    EXPECT_EQ(a.uy, b.uy);
    EXPECT_EQ(a.vx, b.vx);
    EXPECT_EQ(a.vy, b.vy);
    EXPECT_NE(a.box.Ly, 18.0);
}

// A piston set and cleared before a run leaves nothing behind: the run is bit for bit that of a
// simulation that never had one (the scene without a piston runs the plain step loop).
TEST(Piston, ClearedPistonLeavesTheRunUnchanged) {
    auto run = [](bool piston) {
        State st = State::from_snapshot(test::random_packing(60, 6.0, 8.0, true, 16));
        test::thermal_start(st, 0.01, 17);
        Simulation sim(std::move(st), LinearSpring{}, 0.02);
        if (piston) {
            sim.add_method<PistonMethod>(WallPiston{0.05});
            sim.remove_method<PistonMethod>();
        }
        sim.advance(500);
        return sim.state();
    };
    const State a = run(false), b = run(true);
    EXPECT_EQ(a.box.Ly, b.box.Ly);
    EXPECT_EQ(a.ux, b.ux);
    EXPECT_EQ(a.uy, b.uy);
    EXPECT_EQ(a.vx, b.vx);
}
