// The Hertzian law through the engine and the analysis, against what defines it: the engine's
// forces are minus the gradient of its energy and the Hessian minus the gradient of those forces
// (finite differences, walls and periodic boxes), a compressed chain vibrates at the closed-form
// frequency 2 sqrt(k(r0)/m) in MD and in the spectrum, the energy error of MD falls as dt^2, and
// no force pass a law lacks ever runs (the kernel counts of summary.json).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "body_state.hpp"
#include "helpers.hpp"
#include "hessian.hpp"
#include "model/pair_law.hpp"
#include "simulation.hpp"
#include "spectrum.hpp"

using namespace grains;

namespace {

double energy_at(Simulation& sim) {
    return sim.compute_forces_and_totals().energy;
}

// Grains of a random packing squeezed to overlaps of a few percent (so every contact is smooth
// at the finite-difference step), with walls or periodic.
Snapshot squeezed(bool walls, unsigned seed) {
    Snapshot s = test::random_packing(24, 5.0, 5.0, walls, seed);
    for (double& d : s.diameter)
        d *= 1.05;
    return s;
}

long passes(const Simulation& sim, std::size_t law, ForcePass p) {
    return sim.timings().kernels.at(law, p);
}

} // namespace

TEST(HertzEngine, ForcesAreMinusTheGradientOfTheEnergy) {
    for (const bool walls : {true, false}) {
        Simulation sim(State::from_snapshot(squeezed(walls, 3)), HertzianSpring{1.3}, 1e-3);
        ASSERT_STREQ(sim.forces().law().name(), "hertzian");
        sim.compute_forces_and_totals();
        const auto fx = sim.state().fx, fy = sim.state().fy;
        const double h = 1e-6;
        double worst = 0.0, scale = 0.0;
        for (std::size_t i = 0; i < sim.state().size(); ++i)
            for (int axis = 0; axis < 2; ++axis) {
                auto& u = axis == 0 ? sim.state().ux : sim.state().uy;
                const double u0 = u[i];
                u[i] = u0 + h;
                const double ep = energy_at(sim);
                u[i] = u0 - h;
                const double em = energy_at(sim);
                u[i] = u0;
                const double f = axis == 0 ? fx[i] : fy[i];
                worst = std::max(worst, std::abs(f + (ep - em) / (2.0 * h)));
                scale = std::max(scale, std::abs(f));
            }
        ASSERT_GT(scale, 1e-3) << "the packing has contacts";
        EXPECT_LT(worst, 1e-6 * scale) << (walls ? "walls" : "periodic");
    }
}

TEST(HertzEngine, HessianIsMinusTheGradientOfTheEngineForces) {
    for (const bool walls : {true, false}) {
        const Snapshot s = squeezed(walls, 5);
        const HertzianSpring law{0.7};
        const Eigen::MatrixXd hess = dense_hessian(s, law);
        Simulation sim(State::from_snapshot(s), law, 1e-3);
        const double h = 1e-7;
        double worst = 0.0;
        for (std::size_t j = 0; j < s.size(); ++j)
            for (int axis = 0; axis < 2; ++axis) {
                auto& u = axis == 0 ? sim.state().ux : sim.state().uy;
                u[j] += h;
                sim.compute_forces();
                const auto fxp = sim.state().fx, fyp = sim.state().fy;
                u[j] -= 2.0 * h;
                sim.compute_forces();
                u[j] += h;
                const long col = 2 * static_cast<long>(j) + axis;
                for (std::size_t i = 0; i < s.size(); ++i) {
                    const double kx = -(fxp[i] - sim.state().fx[i]) / (2.0 * h);
                    const double ky = -(fyp[i] - sim.state().fy[i]) / (2.0 * h);
                    worst = std::max(worst, std::abs(kx - hess(2 * static_cast<long>(i), col)));
                    worst = std::max(worst, std::abs(ky - hess(2 * static_cast<long>(i) + 1, col)));
                }
            }
        EXPECT_LT(worst, 1e-6 * hess.cwiseAbs().maxCoeff()) << (walls ? "walls" : "periodic");
        // The Hertzian Hessian is not the linear one: its stiffness follows the overlap.
        EXPECT_GT((hess - dense_hessian(s, LinearSpring{0.7})).cwiseAbs().maxCoeff(), 0.1);
    }
}

// Four grains in a periodic row, each pressed into its neighbours to r0 = 0.95: the zone-boundary
// mode (neighbours moving opposite) has omega^2 = 4 k(r0) / m, k = d2U/dr2 at r0.
TEST(HertzEngine, CompressedChainVibratesAtTheClosedFormFrequency) {
    const double r0 = 0.95, m = 2.0;
    for (const PairLaw law : {PairLaw(HertzianSpring{1.0}), PairLaw(LinearSpring{1.0})}) {
        Snapshot s;
        s.box = Box{4 * r0, 3.0, true, true};
        for (int i = 0; i < 4; ++i) {
            s.x.push_back(r0 * (i + 0.5));
            s.y.push_back(1.5);
            s.diameter.push_back(1.0);
            s.mass.push_back(m);
        }
        const double k = law.visit([&](const auto& l) { return l.stiffness(r0, 1.0); });
        const double omega = 2.0 * std::sqrt(k / m);
        // The spectrum's highest longitudinal mode (the transverse ones are unstable: a pressed
        // straight chain buckles, which MD along the row never excites).
        const Spectrum sp = dense_spectrum(s, law);
        EXPECT_NEAR(sp.omega.back(), omega, 1e-10 * omega) << law.name();
        // MD: start in the mode at small amplitude; a quarter of a period later every grain is
        // at rest (velocity zero crossing, interpolated), the period resolved by 2000 steps.
        const double dt = 2.0 * std::numbers::pi / omega / 2000.0;
        Simulation sim(State::from_snapshot(s), law, dt);
        for (int i = 0; i < 4; ++i)
            sim.state().vx[i] = (i % 2 ? -1.0 : 1.0) * 1e-6 * omega;
        double v_prev = sim.state().vx[0], t_cross = -1.0;
        for (int step = 1; step <= 1000 && t_cross < 0.0; ++step) {
            sim.advance(1);
            const double v = sim.state().vx[0];
            if (v_prev > 0.0 && v <= 0.0)
                t_cross = (step - 1 + v_prev / (v_prev - v)) * dt;
            v_prev = v;
        }
        // Velocity Verlet's own frequency: (2/dt) asin(omega dt / 2).
        const double omega_verlet = 2.0 / dt * std::asin(omega * dt / 2.0);
        const double quarter = 0.5 * std::numbers::pi / omega_verlet;
        EXPECT_NEAR(t_cross, quarter, 1e-4 * quarter) << law.name();
    }
    // The two laws' frequencies differ: 1.5 sqrt(0.05) against 1 in k.
    EXPECT_NEAR(HertzianSpring{1.0}.stiffness(r0, 1.0), 1.5 * std::sqrt(0.05), 1e-15);
}

TEST(HertzEngine, EnergyErrorFallsAsTheSquareOfTheStep) {
    const Snapshot s = squeezed(true, 11);
    auto worst_error = [&](double dt) {
        Simulation sim(State::from_snapshot(s), HertzianSpring{1.0}, dt);
        std::mt19937_64 rng(2);
        std::normal_distribution<double> g(0.0, 0.01);
        for (std::size_t i = 0; i < s.size(); ++i) {
            sim.state().vx[i] = g(rng);
            sim.state().vy[i] = g(rng);
        }
        const double e0 = energy_at(sim) + kinetic_energy(sim.state());
        double worst = 0.0;
        const long steps = std::lround(2.0 / dt);
        for (long k = 0; k < steps; k += 10) {
            sim.advance(10);
            worst =
                std::max(worst, std::abs(energy_at(sim) + kinetic_energy(sim.state()) - e0) / e0);
        }
        return worst;
    };
    const double coarse = worst_error(4e-3), fine = worst_error(2e-3);
    EXPECT_GT(coarse, 0.0);
    EXPECT_NEAR(coarse / fine, 4.0, 0.6);
}

// The force passes are counted where they run, under their own law: on a machine with AVX-512
// both laws take the SIMD pass, on the list and on the fixed network, and each pass's count is
// its law's alone (a law without a pass: KernelVariants.LawWithoutASimdPassNeverRunsTheSimdPass).
TEST(HertzEngine, EachLawsPassesAreCountedUnderItself) {
    const Snapshot lattice = test::pattern_d_lattice(6, 5);
    const std::size_t hertz = law_index_v<HertzianSpring>, linear = law_index_v<LinearSpring>;
    for (const bool network : {false, true}) {
        Simulation h(State::from_snapshot(lattice), HertzianSpring{}, 1e-3);
        Simulation l(State::from_snapshot(lattice), LinearSpring{}, 1e-3);
        for (Simulation* sim : {&h, &l}) {
            sim->use_absolute_positions();
            sim->use_fixed_network(network);
            sim->state().vx[3] = 1e-6; // a small motion: the network stays valid
            sim->advance(50);
        }
        const ForcePass simd = network ? ForcePass::network_avx512 : ForcePass::pair_avx512;
        const ForcePass scalar = network ? ForcePass::network_scalar : ForcePass::pair_scalar;
        for (const std::size_t other : {linear}) {
            long counted = 0;
            for (const ForcePass p : {ForcePass::pair_scalar, ForcePass::pair_avx512,
                                      ForcePass::network_scalar, ForcePass::network_avx512})
                counted += passes(h, other, p);
            EXPECT_EQ(counted, 0) << "counted under its own law only";
        }
#if GRAINS_TEST_AVX512_ENGINE
        EXPECT_GT(passes(h, hertz, simd), 0) << "the Hertzian pass where it runs";
        EXPECT_GT(passes(l, linear, simd), 0) << "the linear pass where it runs";
        EXPECT_EQ(passes(h, hertz, scalar), 0);
#else
        EXPECT_GT(passes(h, hertz, scalar), 0);
        (void)simd;
#endif
    }
}
