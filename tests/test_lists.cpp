// Neighbour lists against an all-pairs reference, and thread-count independence. Each check is
// written once and run on every variant (OpenMM's shared test bodies).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "helpers.hpp"
#include "model/walls.hpp"
#include "simulation.hpp"

using grains::test::same_bits;

using namespace grains;

namespace {

// Brute force: every pair by the minimum image, plus walls.
void all_pairs_forces(const Snapshot& s, std::vector<double>& fx, std::vector<double>& fy) {
    const LinearSpring law{s.eps};
    const std::size_t n = s.size();
    fx.assign(n, 0.0);
    fy.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < n; ++j) {
            if (i == j)
                continue;
            const double dx = s.dx(i, j), dy = s.dy(i, j);
            const double sij = 0.5 * (s.diameter[i] + s.diameter[j]), r = std::hypot(dx, dy);
            if (r < sij) {
                fx[i] += law.force_divr(r, sij) * dx;
                fy[i] += law.force_divr(r, sij) * dy;
            }
        }
        for_each_wall_contact(s.box, s.py(i), s.diameter[i], [&](const WallContact& w) {
            fy[i] += wall_ghost_force(law, w, s.diameter[i]);
        });
    }
}

} // namespace

struct ListCase {
    const char* name;
    int n;
    double Lx, Ly;
    bool walls;
    double skin;
    bool absolute = false;     // positions absolute: the force loop reads no reference
    bool one_diameter = false; // every grain the same size: the loop reads no diameters
};

class ListVsAllPairs : public ::testing::TestWithParam<ListCase> {};

TEST_P(ListVsAllPairs, ForcesAgreeAfterMotion) {
    const ListCase c = GetParam();
    Snapshot s = test::random_packing(c.n, c.Lx, c.Ly, c.walls, 3);
    if (c.one_diameter)
        s.diameter.assign(s.size(), 1.1);
    for (int threads : {1, 2}) {
        Simulation sim(State::from_snapshot(s), LinearSpring{}, 2e-3, threads, c.skin);
        SimulationTestAccess::set_parallel_min(sim, 1);
        if (c.absolute)
            sim.use_absolute_positions();
        for (std::size_t i = 0; i < s.size(); ++i) { // random velocities: the list must follow
            sim.state().vx[i] = std::sin(1.7 * i);
            sim.state().vy[i] = std::cos(2.3 * i);
        }
        for (int round = 0; round < 5; ++round) {
            sim.advance(40);
            sim.compute_forces();
            EXPECT_EQ(sim.forces().list().find_missed_contact(sim.state()).first, -1);
            std::vector<double> fx, fy;
            all_pairs_forces(sim.state().snapshot(), fx, fy);
            for (std::size_t i = 0; i < s.size(); ++i) {
                EXPECT_NEAR(sim.state().fx[i], fx[i], 1e-12) << c.name << " grain " << i;
                EXPECT_NEAR(sim.state().fy[i], fy[i], 1e-12) << c.name << " grain " << i;
            }
        }
        EXPECT_GT(sim.forces().list().builds(), 1u) << "the test should exercise rebuilds";
        const std::string kernel = sim.report().kernel;
        EXPECT_EQ(kernel.find("[absolute positions]") != std::string::npos, c.absolute) << kernel;
        EXPECT_EQ(kernel.find("[one diameter]") != std::string::npos, c.one_diameter) << kernel;
        if (c.absolute) { // grains crossed the periodic boundary: the wrap kept the reference zero
            for (std::size_t i = 0; i < s.size(); ++i)
                ASSERT_TRUE(sim.state().xr[i] == 0.0 && sim.state().yr[i] == 0.0) << i;
        }
    }
}

INSTANTIATE_TEST_SUITE_P(
    Variants, ListVsAllPairs,
    ::testing::Values(
        ListCase{"walls", 60, 8.0, 7.0, true, 0.3}, ListCase{"periodic", 60, 8.0, 7.0, false, 0.3},
        ListCase{"tiny_two_cells", 5, 2.7, 2.8, false, 0.1}, // 2 cells per side, 5 grains
        ListCase{"two_cells", 10, 3.2, 3.3, false, 0.2},     // 2 cells per side
        ListCase{"walls_thin", 8, 3.0, 1.4, true, 0.2},      // one row of cells
        ListCase{"large_skin", 60, 8.0, 7.0, false, 0.9},
        ListCase{"walls_absolute", 60, 8.0, 7.0, true, 0.3, true},
        ListCase{"periodic_absolute", 60, 8.0, 7.0, false, 0.3, true},
        ListCase{"walls_one_diameter", 60, 8.0, 7.0, true, 0.3, false, true},
        ListCase{"periodic_one_diameter", 60, 8.0, 7.0, false, 0.3, false, true},
        ListCase{"periodic_absolute_one_diameter", 60, 8.0, 7.0, false, 0.3, true, true},
        ListCase{"two_cells_absolute_one_diameter", 10, 3.2, 3.3, false, 0.2, true, true}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(CellGrid, RefusesBoxBelowTwiceTheRange) {
    Snapshot s = test::random_packing(4, 2.0, 2.0, false, 1);
    EXPECT_THROW(Simulation(State::from_snapshot(s), LinearSpring{}, 1e-3, 1, 0.3).compute_forces(),
                 std::invalid_argument);
}

// Bitwise comparison of two states.
TEST(Determinism, OneAndTwoThreadsBitIdenticalOver1000Steps) {
    // A large enough system that the parallel loops really split (chunks of 2048 grains).
    LatticeSpec l{80, 64, 1.0, true};
    Snapshot s = hexagonal_lattice(l);
    for (double& d : s.diameter)
        d *= 1.01;
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.mass[i] = 1.0 + 0.5 * std::sin(0.3 * i);
        s.x[i] += 0.01 * std::sin(1.1 * i);
    }
    auto run = [&](int threads) {
        Simulation sim(State::from_snapshot(s), LinearSpring{}, 0.01, threads);
        sim.set_damping(0.01);
        sim.start_drive(Drive{0, 1e-3, 1.3, 0.0, false});
        sim.advance(1000);
        return sim;
    };
    Simulation a = run(1), b = run(2);
    EXPECT_TRUE(same_bits(a.state().ux, b.state().ux));
    EXPECT_TRUE(same_bits(a.state().uy, b.state().uy));
    EXPECT_TRUE(same_bits(a.state().vx, b.state().vx));
    EXPECT_TRUE(same_bits(a.state().vy, b.state().vy));
    const ForceTotals ta = a.compute_forces_and_totals(), tb = b.compute_forces_and_totals();
    EXPECT_EQ(std::memcmp(&ta.energy, &tb.energy, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&ta.virial_pairs, &tb.virial_pairs, sizeof(double)), 0);
    EXPECT_EQ(a.forces().list().builds(), b.forces().list().builds());
}

TEST(Determinism, FusedHalfKicksBitIdenticalToStepByStep) {
    // advance(n) fuses each step's last half-kick into the next step's first pass, or (plain
    // grains all moved by Verlet) applies both half-kicks in the force pass; stepping one at a
    // time does neither. All must give the same bits: damped in walls with diameters that
    // differ, and undamped with one diameter, reference and absolute positions; damped and
    // not with one mass (the kick reads no masses) and with two.
    struct Case {
        bool walls;
        unsigned seed;
        double damping;
        bool one_diameter, absolute, one_mass;
        int steps;
    };
    for (const Case c :
         {Case{true, 9, 0.3, false, false, false, 700},
          Case{false, 4, 0.0, true, false, false, 500}, Case{false, 4, 0.0, true, true, false, 500},
          Case{false, 4, 0.0, true, true, true, 500}, Case{false, 5, 0.3, true, true, true, 500},
          Case{false, 5, 0.3, true, true, false, 500}}) {
        Snapshot s = test::random_packing(60, 8.0, 7.0, c.walls, c.seed); // masses 0.5 + u
        if (c.one_diameter)
            s.diameter.assign(s.size(), 1.05);
        if (c.one_mass)
            s.mass.assign(s.size(), 2.5);
        auto run = [&](bool one_by_one) {
            Simulation sim(State::from_snapshot(s), LinearSpring{}, 2e-3);
            if (c.absolute)
                sim.use_absolute_positions();
            sim.set_damping(c.damping);
            for (std::size_t i = 0; i < s.size(); ++i)
                sim.state().vx[i] = std::sin(0.7 * i);
            if (one_by_one)
                for (int k = 0; k < c.steps; ++k)
                    sim.advance(1);
            else
                sim.advance(c.steps);
            return sim;
        };
        Simulation a = run(false), b = run(true);
        EXPECT_TRUE(same_bits(a.state().ux, b.state().ux)) << c.seed << c.absolute;
        EXPECT_TRUE(same_bits(a.state().uy, b.state().uy)) << c.seed << c.absolute;
        EXPECT_TRUE(same_bits(a.state().vx, b.state().vx)) << c.seed << c.absolute;
        EXPECT_TRUE(same_bits(a.state().vy, b.state().vy)) << c.seed << c.absolute;
    }
}
