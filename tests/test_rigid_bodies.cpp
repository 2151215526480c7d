// Knobbed grains as rigid composite bodies: forces and torques are -grad E, constant-energy runs
// err as dt^2 and conserve momentum, sites of one body never interact, the molecular pressure is
// -dE/dA with rigid bodies, threads do not change a trajectory, and knobs fit the interstices.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include "body_state.hpp"
#include "helpers.hpp"
#include "model/lattice.hpp"
#include "simulation.hpp"
#include "time_step.hpp"

using namespace grains;

namespace {

// n bodies, a third plain, a third with 3 and a third with 6 knobs, at random overlapping poses.
std::vector<BodySpec> random_bodies(int n, const Box& box, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<BodySpec> b(n);
    for (int i = 0; i < n; ++i) {
        b[i].x = box.Lx * u(rng);
        b[i].y = box.has_walls() ? 0.3 + (box.Ly - 0.6) * u(rng) : box.Ly * u(rng);
        b[i].theta = 2.0 * std::numbers::pi * u(rng);
        b[i].mass = 0.5 + u(rng);
        b[i].geometry = KnobGeometry{(i % 3) * 3, 1.0, 0.5};
    }
    return b;
}

// Index of body i's core site in make_body_state's layout.
std::size_t core_site(const std::vector<BodySpec>& b, std::size_t i) {
    std::size_t s = 0;
    for (std::size_t k = 0; k < i; ++k)
        s += b[k].geometry.n_sites();
    return s;
}

// Composite-body index of body i (-1 for a plain disk).
long composite_index(const std::vector<BodySpec>& b, std::size_t i) {
    if (b[i].geometry.n_knobs == 0)
        return -1;
    long c = 0;
    for (std::size_t k = 0; k < i; ++k)
        c += b[k].geometry.n_knobs > 0 ? 1 : 0;
    return c;
}

Simulation make_sim(const Box& box, const std::vector<BodySpec>& b, double dt = 1e-3) {
    return Simulation(make_body_state(box, 1.0, b), LinearSpring{}, dt);
}

double energy(const Box& box, const std::vector<BodySpec>& b) {
    Simulation sim = make_sim(box, b);
    return sim.compute_forces_and_totals().energy;
}

// Body forces and torques against central differences of the engine's energy in x, y, theta.
void expect_forces_are_minus_grad_e(const Box& box, unsigned seed) {
    const std::vector<BodySpec> b = random_bodies(24, box, seed);
    Simulation sim = make_sim(box, b);
    const ForceTotals t = sim.compute_forces_and_totals();
    ASSERT_GT(t.pair_contacts, 10u);
    const State& st = sim.state();
    const double h = 1e-6;
    double worst = 0.0, largest = 0.0;
    for (std::size_t i = 0; i < b.size(); ++i) {
        const long c = composite_index(b, i);
        const std::size_t s = core_site(b, i);
        const double f[3] = {c < 0 ? st.fx[s] : st.bodies.fx[c], c < 0 ? st.fy[s] : st.bodies.fy[c],
                             c < 0 ? 0.0 : st.bodies.torque[c]};
        for (int d = 0; d < 3; ++d) {
            std::vector<BodySpec> p = b, m = b;
            double* cp[3] = {&p[i].x, &p[i].y, &p[i].theta};
            double* cm[3] = {&m[i].x, &m[i].y, &m[i].theta};
            *cp[d] += h;
            *cm[d] -= h;
            const double fd = -(energy(box, p) - energy(box, m)) / (2 * h);
            worst = std::max(worst, std::abs(fd - f[d]));
            largest = std::max(largest, std::abs(f[d]));
        }
    }
    EXPECT_GT(largest, 0.05);
    // Piecewise quadratic energy: the central difference is exact up to rounding ~ 1e-16 / h.
    EXPECT_LT(worst, 1e-7) << "largest force or torque " << largest;
    std::printf("[rigid] FD max |f - (-dE/dq)| = %.2e (largest %.3f)\n", worst, largest);
}

// A compressed periodic lattice of bodies, every third with 3 knobs, moving and spinning.
std::vector<BodySpec> warm_lattice(int nx, int ny, Box& box, double vscale, unsigned seed,
                                   int knob_every = 3, int n_knobs = 3) {
    const Snapshot l = hexagonal_lattice(LatticeSpec{nx, ny, 1.0, false});
    box = l.box;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<BodySpec> b(l.size());
    for (std::size_t i = 0; i < l.size(); ++i) {
        b[i].x = l.x[i];
        b[i].y = l.y[i];
        b[i].theta = std::numbers::pi * u(rng);
        b[i].vx = vscale * u(rng);
        b[i].vy = vscale * u(rng);
        b[i].omega = 4 * vscale * u(rng);
        b[i].geometry = KnobGeometry{i % knob_every == 0 ? n_knobs : 0, 1.02, 0.5};
    }
    return b;
}

double total_energy(Simulation& sim) {
    return sim.compute_forces_and_totals().energy + kinetic_energy(sim.state());
}

} // namespace

TEST(RigidBodies, ForcesAndTorquesAreMinusGradEPeriodic) {
    expect_forces_are_minus_grad_e(Box{6.0, 5.5, true, true}, 7);
}

TEST(RigidBodies, ForcesAndTorquesAreMinusGradEBetweenWalls) {
    expect_forces_are_minus_grad_e(Box{6.0, 4.0, true, false}, 11);
}

TEST(RigidBodies, SitesOfOneBodyNeverInteract) {
    // Six knobs 0.05 sigma from the centre overlap each other and the core.
    std::vector<BodySpec> b(1);
    b[0].x = 2.5;
    b[0].y = 2.5;
    b[0].omega = 0.3;
    b[0].vx = 0.1;
    b[0].geometry = KnobGeometry{6, 1.0, 0.05};
    Simulation sim = make_sim(Box{5.0, 5.0, true, true}, b);
    const ForceTotals t = sim.compute_forces_and_totals();
    EXPECT_EQ(t.pair_contacts, 0u);
    EXPECT_EQ(t.energy, 0.0);
    const State& st = sim.state();
    for (std::size_t i = 0; i < st.size(); ++i) {
        EXPECT_EQ(st.fx[i], 0.0);
        EXPECT_EQ(st.fy[i], 0.0);
    }
    EXPECT_EQ(st.bodies.torque[0], 0.0);
    sim.advance(500); // free flight: velocity and spin unchanged, the body stays rigid
    EXPECT_EQ(sim.state().vx[0], 0.1);
    EXPECT_EQ(sim.state().bodies.omega[0], 0.3);
    EXPECT_NEAR(sim.state().bodies.theta[0], 0.3 * 500 * 1e-3, 1e-12);
}

TEST(RigidBodies, EnergyErrorFallsAsDtSquared) {
    Box box;
    const std::vector<BodySpec> b = warm_lattice(8, 8, box, 0.05, 3);
    const double limit = estimate_stability(make_body_state(box, 1.0, b), LinearSpring{}).dt_limit;
    double err[2];
    const double dts[2] = {0.2 * limit, 0.1 * limit};
    for (int k = 0; k < 2; ++k) {
        Simulation sim = make_sim(box, b, dts[k]);
        const double e0 = total_energy(sim);
        err[k] = 0.0;
        const long every = 5 * (k + 1), steps = 400 * 5 * (k + 1); // the same times for both
        for (long s = 0; s < steps; s += every) {
            sim.advance(every);
            err[k] = std::max(err[k], std::abs(total_energy(sim) - e0));
        }
        EXPECT_LT(err[k], 1e-2 * e0);
    }
    std::printf("[rigid] dt %.4g %.4g: max |dE| %.3e %.3e, ratio %.3f\n", dts[0], dts[1], err[0],
                err[1], err[0] / err[1]);
    EXPECT_NEAR(err[0] / err[1], 4.0, 0.6);
}

TEST(RigidBodies, LinearMomentumConservedInPeriodicCell) {
    Box box;
    const std::vector<BodySpec> b = warm_lattice(8, 8, box, 0.05, 5);
    Simulation s2 = make_sim(box, b, 5e-3);
    auto momentum = [&](int d) {
        const State& st = s2.state();
        double p = 0.0;
        for (std::size_t i = 0; i < st.size(); ++i)
            if (std::isfinite(st.inv_mass[i]))
                p += (d == 0 ? st.vx[i] : st.vy[i]) / st.inv_mass[i];
        return p;
    };
    const double px0 = momentum(0), py0 = momentum(1);
    s2.advance(4000);
    EXPECT_NEAR(momentum(0), px0, 1e-13);
    EXPECT_NEAR(momentum(1), py0, 1e-13);
    EXPECT_GT(s2.forces().list().builds(), 1u); // sites moved across rebuilds (and reference wraps)
}

TEST(RigidBodies, AngularMomentumOfAnIsolatedClusterConserved) {
    // A cluster in the middle of a large periodic cell, with zero total momentum, never meets its
    // images nor crosses the boundary: an isolated system, so spin plus orbital angular momentum
    // sum I omega + M (x v_y - y v_x), with the (never wrapped) positions, is conserved.
    Box small;
    std::vector<BodySpec> b = warm_lattice(4, 4, small, 0.05, 9, 2, 6);
    const Box box{40.0, 40.0, true, true};
    double px = 0, py = 0, m = 0;
    for (BodySpec& s : b) {
        s.x += 18.0;
        s.y += 18.0;
        px += s.mass * s.vx;
        py += s.mass * s.vy;
        m += s.mass;
    }
    for (BodySpec& s : b) {
        s.vx -= px / m;
        s.vy -= py / m;
    }
    Simulation sim = make_sim(box, b, 5e-3);
    auto angular = [&] {
        const State& st = sim.state();
        double l = 0.0;
        for (std::size_t i = 0, c = 0; i < b.size(); ++i) {
            const std::size_t k = core_site(b, i);
            const double x = st.xr[k] + st.ux[k], y = st.yr[k] + st.uy[k];
            l += (x * st.vy[k] - y * st.vx[k]) / st.inv_mass[k];
            if (b[i].geometry.n_knobs > 0) {
                l += st.bodies.inertia[c] * st.bodies.omega[c];
                ++c;
            }
        }
        return l;
    };
    const double l0 = angular();
    double spin0 = 0.0;
    for (std::size_t c = 0; c < sim.state().bodies.size(); ++c)
        spin0 += sim.state().bodies.inertia[c] * sim.state().bodies.omega[c];
    sim.advance(4000);
    double spin = 0.0;
    for (std::size_t c = 0; c < sim.state().bodies.size(); ++c)
        spin += sim.state().bodies.inertia[c] * sim.state().bodies.omega[c];
    EXPECT_GT(std::abs(spin - spin0), 1e-4); // spin and orbit did exchange angular momentum
    EXPECT_NEAR(angular(), l0, 1e-12);
    std::printf("[rigid] L0 %.6e, |dL| %.2e, spin exchanged %.2e\n", l0, std::abs(angular() - l0),
                std::abs(spin - spin0));
}

namespace {

// -dE/dA under affine scaling of the body centres (bodies not deformed, angles kept).
void expect_molecular_pressure_is_minus_de_da(const Box& box, unsigned seed) {
    const std::vector<BodySpec> b = random_bodies(30, box, seed);
    Simulation sim = make_sim(box, b);
    const ForceTotals t = sim.compute_forces_and_totals();
    auto scaled = [&](double lambda) {
        Box bx = box;
        bx.Lx *= lambda;
        bx.Ly *= lambda;
        std::vector<BodySpec> s = b;
        for (BodySpec& q : s) {
            q.x *= lambda;
            q.y *= lambda;
        }
        return energy(bx, s);
    };
    const double h = 1e-6;
    const double fd = -(scaled(1 + h) - scaled(1 - h)) / (2 * h) / (2 * box.area());
    const double p = virial_pressure(sim.state(), t);
    ASSERT_GT(p, 1e-3);
    if (box.has_walls()) {
        ASSERT_GT(t.wall_contacts, 0u);
    }
    EXPECT_NEAR(p / fd, 1.0, 1e-7) << "virial " << p << " -dE/dA " << fd;
    EXPECT_EQ(pressure_with_kinetic(sim.state(), t), p); // at rest: no kinetic term
    std::printf("[rigid] pressure %.10f, -dE/dA %.10f\n", p, fd);
}

} // namespace

TEST(RigidBodies, MolecularPressureIsMinusDEdAPeriodic) {
    expect_molecular_pressure_is_minus_de_da(Box{6.0, 5.5, true, true}, 13);
}

TEST(RigidBodies, MolecularPressureIsMinusDEdABetweenWalls) {
    expect_molecular_pressure_is_minus_de_da(Box{6.0, 4.5, true, false}, 17);
}

TEST(RigidBodies, IdealGasPressureIsNTOverA) {
    const double T = 0.3;
    std::mt19937_64 rng(23);
    std::normal_distribution<double> g(0.0, 1.0);
    std::vector<BodySpec> b;
    for (int i = 0; i < 20; ++i)
        for (int j = 0; j < 20; ++j) {
            BodySpec s;
            s.x = 5.0 * i + 2.5;
            s.y = 5.0 * j + 2.5;
            s.mass = 1.0 + (i + j) % 2;
            s.geometry = KnobGeometry{(i + j) % 3 * 3, 1.0, 0.5};
            s.vx = std::sqrt(T / s.mass) * g(rng);
            s.vy = std::sqrt(T / s.mass) * g(rng);
            s.omega = std::sqrt(T / default_moment_of_inertia(s.mass, 1.0)) * g(rng);
            b.push_back(s);
        }
    Simulation sim = make_sim(Box{100.0, 100.0, true, true}, b, 0.01);
    sim.advance(50); // short flights (< 1.5 sigma): no body meets another
    const ForceTotals t = sim.compute_forces_and_totals();
    EXPECT_EQ(t.pair_contacts, 0u);
    EXPECT_EQ(virial_pressure(sim.state(), t), 0.0);
    const KineticTemperature k = kinetic_temperature(sim.state(), false);
    EXPECT_EQ(k.bodies, 400u);
    EXPECT_EQ(k.dof_translational, 800);
    EXPECT_EQ(k.dof_rotational, static_cast<long>(sim.state().bodies.size()));
    const double t_trans = 2.0 * k.translational / k.dof_translational;
    EXPECT_NEAR(pressure_with_kinetic(sim.state(), t), 400 * t_trans / 1e4, 1e-15);
    // Drawn at T: both the translational and the full temperature are T within the noise.
    EXPECT_NEAR(t_trans / T, 1.0, 0.15);
    EXPECT_NEAR(k.temperature / T, 1.0, 0.15);
    EXPECT_EQ(kinetic_temperature(sim.state(), true).dof_translational, 798);
    EXPECT_NEAR(kinetic_energy(sim.state()), k.translational + k.rotational, 1e-12);
}

TEST(RigidBodies, OneAndTwoThreadsBitIdentical) {
    // 300 six-knobbed and 300 plain bodies: 2400 sites, more than one chunk of the force loop.
    Box box;
    const std::vector<BodySpec> b = warm_lattice(24, 25 + 1, box, 0.05, 31, 2, 6);
    std::vector<State> end;
    for (int threads : {1, 2}) {
        Simulation sim(make_body_state(box, 1.0, b), LinearSpring{}, 5e-3, threads);
        SimulationTestAccess::set_parallel_min(sim, 1);
        sim.set_damping(0.02);
        sim.set_rotational_damping(0.01);
        sim.advance(200);
        end.push_back(sim.state());
    }
    ASSERT_GT(end[0].size(), Exec::chunk);
    auto same = [](const auto& a, const auto& c) {
        return a.size() == c.size() && std::memcmp(a.data(), c.data(), a.size() * 8) == 0;
    };
    EXPECT_TRUE(same(end[0].ux, end[1].ux));
    EXPECT_TRUE(same(end[0].uy, end[1].uy));
    EXPECT_TRUE(same(end[0].vx, end[1].vx));
    EXPECT_TRUE(same(end[0].vy, end[1].vy));
    EXPECT_TRUE(same(end[0].bodies.theta, end[1].bodies.theta));
    EXPECT_TRUE(same(end[0].bodies.omega, end[1].bodies.omega));
}

TEST(RigidBodies, KnobsInIntersticesOfAZeroPressureLatticeFeelNoForce) {
    // A 6-knob body in a zero-pressure periodic lattice of plain grains, knobs turned by 30
    // degrees into the six interstices: at the default offset they sit inside the holes, at
    // offset 1/sqrt(3) exactly on the holes' centres, touching the plain grains without overlap.
    for (double offset : {0.5, 1.0 / std::sqrt(3.0)}) {
        const Snapshot l = hexagonal_lattice(LatticeSpec{6, 6, 1.0, false});
        std::vector<BodySpec> b(l.size());
        for (std::size_t i = 0; i < l.size(); ++i) {
            b[i].x = l.x[i];
            b[i].y = l.y[i];
        }
        b[14].geometry = KnobGeometry{6, 1.0, offset};
        b[14].theta = std::numbers::pi / 6;
        Simulation sim = make_sim(l.box, b);
        const ForceTotals t = sim.compute_forces_and_totals();
        double fmax = 0.0;
        for (std::size_t i = 0; i < sim.state().size(); ++i)
            fmax = std::max({fmax, std::abs(sim.state().fx[i]), std::abs(sim.state().fy[i])});
        EXPECT_LT(fmax, 1e-12) << offset;
        EXPECT_LT(std::abs(sim.state().bodies.torque[0]), 1e-12) << offset;
        EXPECT_LT(t.energy, 1e-24) << offset;
        // Turned by 30 degrees more, the knobs point at the neighbours and push.
        b[14].theta = 0.0;
        Simulation pushed = make_sim(l.box, b);
        EXPECT_GT(pushed.compute_forces_and_totals().pair_contacts, 0u) << offset;
    }
}

TEST(RigidBodies, PlainBodiesAreOrdinaryGrains) {
    // Bodies without knobs: no body layer, the kernels of a scene of disks, no rotation counted.
    std::vector<BodySpec> b = random_bodies(9, Box{5.0, 5.0, true, true}, 3);
    for (BodySpec& s : b)
        s.geometry.n_knobs = 0;
    const State st = make_body_state(Box{5.0, 5.0, true, true}, 1.0, b);
    EXPECT_TRUE(st.bodies.empty());
    EXPECT_TRUE(st.bodies.body_of.empty());
    Simulation sim(st, LinearSpring{}, 1e-3);
    EXPECT_EQ(std::string(sim.report().kernel).find("rigid"), std::string::npos);
    EXPECT_EQ(kinetic_temperature(st, false).dof_rotational, 0);
}

TEST(RigidBodies, StabilityLimitFollowsTheStiffestSitePairAndInertia) {
    // Without composite bodies: the plain-grain estimate.
    Box box{6.0, 5.5, true, true};
    std::vector<BodySpec> plain = random_bodies(24, box, 7);
    for (BodySpec& s : plain)
        s.geometry.n_knobs = 0;
    const State sp = make_body_state(box, 1.0, plain);
    const double d_plain = estimate_stability(sp.snapshot(), LinearSpring{}).dt_limit;
    EXPECT_NEAR(estimate_stability(sp, LinearSpring{}).dt_limit / d_plain, 1.0, 1e-14);
    // Dilute (floor-bound) unit bodies: knob-knob stiffness 1/sigma_k^2 ~ 41.8 against 1, and a
    // knob's inverse mass 1/M + (sigma/2)^2 / (M sigma^2 / 8) = 3/M: the limit falls by
    // sqrt(41.8 * 3) ~ 11.2.
    std::vector<BodySpec> dilute(4);
    for (int i = 0; i < 4; ++i) {
        dilute[i].x = 2.0 + 4.0 * i;
        dilute[i].y = 2.0;
        dilute[i].geometry.n_knobs = i < 2 ? 3 : 0;
    }
    const Box big{16.0, 4.0, true, true};
    const double d_knobbed =
        estimate_stability(make_body_state(big, 1.0, dilute), LinearSpring{}).dt_limit;
    for (BodySpec& s : dilute)
        s.geometry.n_knobs = 0;
    const double d_disks =
        estimate_stability(make_body_state(big, 1.0, dilute), LinearSpring{}).dt_limit;
    const double sk = knob_diameter(1.0);
    EXPECT_NEAR(d_disks / d_knobbed, std::sqrt(3.0 / (sk * sk)), 1e-12);
    // A smaller inertia lowers it further: I = M sigma^2 / 32 gives 1 + 8 = 9 / M.
    for (int i = 0; i < 2; ++i) {
        dilute[i].geometry.n_knobs = 3;
        dilute[i].inertia = 1.0 / 32;
    }
    const double d_light =
        estimate_stability(make_body_state(big, 1.0, dilute), LinearSpring{}).dt_limit;
    EXPECT_NEAR(d_disks / d_light, std::sqrt(9.0 / (sk * sk)), 1e-12);
}
