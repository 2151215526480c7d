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
#include "helpers.hpp"
#include "simulation.hpp"

using namespace grains;

TEST(Barostat, WallsAndAnisotropyRefused) {
    Simulation walled(State::from_snapshot(test::random_packing(20, 5.0, 5.0, true, 1)),
                      LinearSpring{}, 0.01);
    EXPECT_THROW(walled.set_barostat(BoxBarostat{0.1}), std::invalid_argument);
    Simulation sim(State::from_snapshot(test::random_packing(20, 5.0, 5.0, false, 1)),
                   LinearSpring{}, 0.01);
    BoxBarostat b{0.1};
    b.isotropic = false;
    EXPECT_THROW(sim.set_barostat(b), std::invalid_argument);
    sim.set_barostat(BoxBarostat{0.1});
    EXPECT_TRUE(sim.barostat_on());
    EXPECT_GT(sim.barostat().mass, 0.0);
    EXPECT_GT(sim.barostat().damping, 0.0);
    sim.clear_barostat();
    EXPECT_FALSE(sim.barostat_on());
}

// T = 0 with grain damping, from a compressed and from a dilated start.
void relaxes_without_ringing(double L, double target, unsigned seed) {
    Simulation sim(State::from_snapshot(test::random_packing(64, L, L, false, seed)),
                   LinearSpring{}, 0.05);
    sim.set_damping(0.5);
    sim.advance(2000); // at fixed box first: the random overlaps resolved
    const double a0 = sim.state().box.area();
    sim.set_barostat(BoxBarostat{target});
    std::vector<double> area;
    for (int k = 0; k < 400; ++k) {
        sim.advance(100);
        area.push_back(sim.state().box.area());
    }
    const double a1 = area.back();
    const ForceTotals t = sim.compute_forces_and_totals();
    const double p = sim.pressure_with_kinetic(t, false);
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

// With the barostat on, 1 and 2 threads give the same trajectory, bit for bit.
TEST(Barostat, ThreadsBitIdentical) {
    auto run = [](int threads) {
        State st = State::from_snapshot(test::random_packing(200, 14.0, 14.0, false, 9));
        std::mt19937_64 rng(5);
        std::normal_distribution<double> g(0.0, 0.05);
        for (std::size_t i = 0; i < st.size(); ++i) {
            st.vx[i] = g(rng);
            st.vy[i] = g(rng);
        }
        Simulation sim(std::move(st), LinearSpring{}, 0.02, threads);
        sim.set_parallel_min(16);
        sim.set_barostat(BoxBarostat{0.05});
        sim.advance(1500);
        return sim.state();
    };
    const State a = run(1), b = run(2);
    EXPECT_EQ(std::memcmp(&a.box.Lx, &b.box.Lx, sizeof(double)), 0);
    EXPECT_EQ(a.ux, b.ux);
    EXPECT_EQ(a.uy, b.uy);
    EXPECT_EQ(a.vx, b.vx);
    EXPECT_NE(a.box.Lx, 14.0);
}
