// The stability estimate against the dense spectrum and against runs at the limit; the inertia
// count against the dense count above 300 grains; the stability policy's dense and inertia paths
// on the relaxed device, stable and buckled; 1 vs 2 threads bit-identical at scale, fully
// periodic and on the fixed network; forces right after a fixed-network fallback; the scene
// paths for single-grain control and a held input y.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <sstream>

#include "body_state.hpp"
#include "helpers.hpp"
#include "io/scene_file.hpp"
#include "linear_response.hpp"
#include "measurements/measure.hpp"
#include "mechanical_stability.hpp"
#include "model/stability.hpp"
#include "nonfinite.hpp"
#include "protocols/prepare_scene.hpp"
#include "protocols/scene.hpp"
#include "relax.hpp"
#include "simulation.hpp"
#include "spectrum.hpp"

using namespace grains;

namespace {
using test::same_bits;

std::string num(double v) {
    std::ostringstream o;
    o.precision(17);
    o << v;
    return o.str();
}

} // namespace

TEST(Stability, OmegaMaxEstimateBoundsTheDenseOmegaMax) {
    std::vector<Snapshot> cases;
    {
        const Scene sc = parse_scene(builtin_device_scene(), "dev", {});
        cases.push_back(prepare_scene(sc, 1).sim->state().snapshot());
    }
    for (unsigned seed : {1u, 2u, 3u}) {
        cases.push_back(test::random_packing(40, 6.0, 5.5, seed % 2 == 0, seed));
        cases.back().mass[0] = 1e-3; // a light grain sets the limit
    }
    for (const Snapshot& s : cases) {
        const Spectrum sp = dense_spectrum(s, LinearSpring{s.eps});
        const double w_dense = sp.omega.back();
        const StabilityEstimate e = estimate_stability(s, LinearSpring{s.eps});
        EXPECT_GE(e.omega_max, w_dense);
        EXPECT_LE(e.omega_max, 10.0 * w_dense) << "an estimate this loose wastes steps";
    }
}

TEST(Stability, RunAtNineTenthsOfTheLimitStaysBoundedAndAboveItIsRefused) {
    const Scene sc0 = parse_scene(builtin_device_scene(), "dev", {});
    const PreparedScene p0 = prepare_scene(sc0, 1);
    const double limit = p0.time_step.dt_limit;
    {
        const Scene sc = parse_scene(builtin_device_scene(), "dev",
                                     {"dynamics.dt=" + num(0.9 * limit), "dynamics.damping=0"});
        PreparedScene p = prepare_scene(sc, 1);
        Simulation& sim = *p.sim;
        for (std::size_t i = 0; i < sim.state().size(); ++i)
            sim.state().vx[i] = 1e-4 * std::sin(1.3 * static_cast<double>(i));
        const double e0 = kinetic_energy(sim.state()) + sim.compute_forces_and_totals().energy;
        sim.advance(20000);
        const double e1 = kinetic_energy(sim.state()) + sim.compute_forces_and_totals().energy;
        EXPECT_LT(std::abs(e1 - e0), 0.5 * e0) << "energy must stay bounded at 0.9 dt_limit";
    }
    // The limit itself is velocity Verlet's 2 / omega_max of the dense spectrum: bounded at 0.9x
    // of it, exponential growth (or a non-finite stop) at 1.1x.
    const Snapshot relaxed = p0.sim->state().snapshot();
    const double w = dense_spectrum(relaxed, LinearSpring{}).omega.back();
    for (double f : {0.9, 1.1}) {
        Simulation sim(State::from_snapshot(relaxed), LinearSpring{}, f * 2.0 / w);
        for (std::size_t i = 0; i < sim.state().size(); ++i)
            sim.state().vx[i] = 1e-6 * std::sin(2.3 * static_cast<double>(i));
        const double e0 = kinetic_energy(sim.state()) + sim.compute_forces_and_totals().energy;
        bool blew_up = false;
        try {
            sim.advance(3000);
            blew_up =
                !(kinetic_energy(sim.state()) + sim.compute_forces_and_totals().energy < 1e3 * e0);
        } catch (const NonFiniteState&) {
            blew_up = true;
        }
        EXPECT_EQ(blew_up, f > 1.0) << f << " x 2/omega_max";
    }
    const Scene sc =
        parse_scene(builtin_device_scene(), "dev", {"dynamics.dt=" + num(1.1 * limit)});
    EXPECT_THROW(prepare_scene(sc, 1), SceneError);
}

TEST(Stability, InertiaCountAgreesWithDenseOn400Grains) {
    LatticeSpec l{20, 20, 1.0, true};
    Snapshot s = hexagonal_lattice(l);
    for (double& d : s.diameter)
        d *= 1.02;
    EXPECT_EQ(count_unstable_modes(s, LinearSpring{}),
              dense_spectrum(s, LinearSpring{}).n_negative);
    // Strongly compressed and randomly displaced: not at a minimum, several negative modes.
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> u(-0.2, 0.2);
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.x[i] += u(rng);
        s.y[i] = std::clamp(s.y[i] + u(rng), 0.45, s.box.Ly - 0.45);
        s.diameter[i] *= 1.2;
    }
    const int dense = dense_spectrum(s, LinearSpring{}).n_negative;
    EXPECT_GT(dense, 0);
    EXPECT_EQ(count_unstable_modes(s, LinearSpring{}), dense);
}

TEST(Stability, DenseAndInertiaPathsAgreeOnTheRelaxedDevice) {
    // The device relaxed at p = 0.1 is stable; at p = 0.294 it has buckled (4 negative modes)
    // and prepare_scene refuses it. Relaxed here without that refusal.
    for (const auto& [p, negative] : {std::pair{0.1, 0L}, std::pair{0.294, 4L}}) {
        const Scene sc = parse_scene(builtin_device_scene(), "dev", {"pressure.target=" + num(p)});
        const Snapshot lattice = build_snapshot(sc);
        Simulation sim(State::from_snapshot(lattice), sc.law, choose_time_step(sc, lattice).dt, 1,
                       scene_skin(sc));
        PressureTarget t;
        t.pressure = p;
        t.include_walls = sc.pressure.include_walls;
        relax_to_pressure(sim, t);
        const Snapshot s = sim.state().snapshot();
        const MechanicalStability policy = check_mechanical_stability(s, sc.law);
        const MechanicalStability dense = check_mechanical_stability(s, sc.law, true);
        const MechanicalStability sparse = check_mechanical_stability(s, sc.law, false);
        EXPECT_TRUE(policy.dense) << "30 grains: the dense spectrum decides";
        EXPECT_FALSE(sparse.dense);
        EXPECT_EQ(dense.n_negative, negative) << "p = " << p;
        EXPECT_EQ(sparse.n_negative, dense.n_negative) << "p = " << p;
        EXPECT_EQ(policy.n_negative, dense.n_negative);
        if (negative == 0) {
            EXPECT_GT(dense.lambda_min, 0.0);
        }
    }
}

TEST(Determinism, OneAndTwoThreadsBitIdenticalFullyPeriodicAtScale) {
    // 160 x 128 = 20480 grains: several chunks per thread.
    LatticeSpec l{160, 128, 1.0, false};
    Snapshot s = hexagonal_lattice(l);
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.diameter[i] *= 1.01;
        s.x[i] += 0.02 * std::sin(1.7 * static_cast<double>(i));
        s.mass[i] = 1.0 + 0.5 * std::cos(0.3 * static_cast<double>(i));
    }
    ASSERT_GE(s.size(), 20000u);
    auto run = [&](int threads) {
        Simulation sim(State::from_snapshot(s), LinearSpring{}, 0.01, threads);
        sim.advance(200);
        return sim.state();
    };
    const State a = run(1), b = run(2);
    EXPECT_TRUE(same_bits(a.ux, b.ux));
    EXPECT_TRUE(same_bits(a.uy, b.uy));
    EXPECT_TRUE(same_bits(a.vx, b.vx));
    EXPECT_TRUE(same_bits(a.vy, b.vy));
}

TEST(Determinism, OneAndTwoThreadsBitIdenticalOnTheFixedNetwork) {
    const Scene sc = parse_scene(builtin_device_scene(), "dev", {});
    auto run = [&](int threads) {
        PreparedScene p = prepare_scene(sc, threads);
        Simulation& sim = *p.sim;
        SimulationTestAccess::set_parallel_min(sim, 1); // split even 30 grains
        sim.set_damping(1e-3);
        sim.use_fixed_network(true);
        sim.start_drive(Drive{p.lattice.ports.input, 1e-6, 14.9, 0.0, false});
        sim.advance(5000);
        EXPECT_TRUE(sim.forces().fixed_network_active());
        return sim.state();
    };
    const State a = run(1), b = run(2);
    EXPECT_TRUE(same_bits(a.ux, b.ux));
    EXPECT_TRUE(same_bits(a.vy, b.vy));
}

TEST(FixedNetwork, ForcesRightAfterFallbackEqualAllPairs) {
    Snapshot s = test::device_lattice();
    for (double& d : s.diameter)
        d *= 1.01;
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    sim.use_fixed_network(true);
    sim.state().vx[7] = 20.0;
    long steps = 0;
    while (sim.forces().fixed_network_fallback_step() < 0 && steps < 1000) {
        sim.advance(1);
        ++steps;
    }
    ASSERT_GE(sim.forces().fixed_network_fallback_step(), 0);
    std::vector<double> fx, fy;
    test::reference_forces(sim.state().snapshot(), fx, fy);
    for (std::size_t i = 0; i < s.size(); ++i) {
        EXPECT_NEAR(sim.state().fx[i], fx[i], 1e-12) << i;
        EXPECT_NEAR(sim.state().fy[i], fy[i], 1e-12) << i;
    }
}

TEST(Scene, SingleGrainControlInflatesOnlyTheControlGrain) {
    const Scene sc = parse_scene(builtin_device_scene(), "dev",
                                 {"pressure.control=single", "pressure.target=0.03"});
    const PreparedScene p = prepare_scene(sc, 1);
    EXPECT_NEAR(p.contacts.pressure / 0.03, 1.0, 1e-6);
    const State& st = p.sim->state();
    for (std::size_t i = 0; i < st.size(); ++i) {
        if (static_cast<int>(i) != p.lattice.ports.control) {
            EXPECT_EQ(st.diameter[i], p.lattice.diameter[i]) << i;
        }
    }
    EXPECT_GT(st.diameter[p.lattice.ports.control], p.lattice.diameter[p.lattice.ports.control]);
}

TEST(Gain, HeldInputYMatchesLinearResponseWithHeldY) {
    const Scene sc =
        parse_scene(builtin_device_scene(), "dev", {"drive.hold_y=true", "gain.periods=3000"});
    PreparedScene p = prepare_scene(sc, 1);
    const int in = p.lattice.ports.input;
    const nlohmann::json j = measure_gain(sc, p);
    EXPECT_TRUE(j["hold_input_y"].get<bool>());
    EXPECT_EQ(p.sim->state().uy[in], 0.0) << "a held y never moves";
    EXPECT_LE(std::abs(j["gain"].get<double>() - j["gain_linear"].get<double>()),
              j["error_estimate"].get<double>());
}

TEST(Walls, GrainTouchingBothWalls) {
    // A cell thinner than the grain: two ghost contacts. At the middle the wall forces cancel and
    // sigma_yy Lx equals the force on each wall; off the middle the pressure is still -dE/dA.
    Snapshot s = test::one_grain_between_walls(0.4, 0.8);
    const ContactSummary mid = summarize_contacts(s, LinearSpring{});
    EXPECT_EQ(mid.n_wall_contacts, 2u);
    EXPECT_NEAR(mid.wall_force_bottom, 0.2, 1e-15);
    EXPECT_NEAR(mid.wall_force_top, 0.2, 1e-15);
    EXPECT_NEAR(mid.stress_yy * s.box.Lx, 0.2, 1e-15);
    Simulation sim0(State::from_snapshot(s), LinearSpring{}, 1e-3);
    sim0.compute_forces();
    EXPECT_NEAR(sim0.state().fy[0], 0.0, 1e-15);

    s.y = {0.35};
    const ContactSummary c = summarize_contacts(s, LinearSpring{});
    EXPECT_NEAR(c.energy, 0.25 * (std::pow(1 - 0.7, 2) + std::pow(1 - 0.9, 2)), 1e-15);
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    sim.compute_forces();
    EXPECT_NEAR(sim.state().fy[0], (1 - 0.7) - (1 - 0.9), 1e-15);
    const double h = 1e-6;
    auto energy_at = [&](double lam) {
        Snapshot t = s;
        t.box.Lx *= lam;
        t.box.Ly *= lam;
        t.x[0] *= lam;
        t.y[0] *= lam;
        return summarize_contacts(t, LinearSpring{}).energy;
    };
    const double p_fd = -(energy_at(1 + h) - energy_at(1 - h)) / (2 * h) / (2 * s.box.area());
    EXPECT_NEAR(c.pressure / p_fd, 1.0, 1e-7);
}

TEST(FixedNetwork, MissedContactCheckFindsAContactOutsideTheNetwork) {
    Snapshot s;
    s.box = Box{20.0, 20.0, true, true};
    s.x = {5.0, 6.05};
    s.y = {5.0, 5.0};
    s.diameter = {1.0, 1.0};
    s.mass = {1.0, 1.0};
    State st = State::from_snapshot(s);
    VerletList list(0.3);
    Exec ex;
    list.build(st, ex);
    FixedNetwork net;
    net.build(st, list);
    EXPECT_EQ(net.pairs(), 0u);
    EXPECT_EQ(net.find_missed_contact(st).first, -1);
    st.ux[1] = -0.1; // now overlapping by 0.05
    EXPECT_EQ(net.find_missed_contact(st), (std::pair<long, long>{0, 1}));
}
