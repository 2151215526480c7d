// The fixed network's forces, both passes (the SIMD pass of small networks and the portable
// one), against adding each pair's force to i and its negation to j in pair order, then the wall
// forces: the same sums, so the same bits; and against the Verlet list's forces.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "fixed_network.hpp"
#include "helpers.hpp"
#include "model/hertzian_spring.hpp"
#include "model/walls.hpp"
#include "simulation.hpp"

using grains::test::same_bits;

using namespace grains;

namespace {

// A walled or periodic lattice of nx x ny grains, squeezed into contact, with sizes spread by
// 1% and random displacements of order 1e-3 from its sites.
Snapshot jostled_lattice(int nx, int ny, bool walls, unsigned seed) {
    Snapshot s = hexagonal_lattice(LatticeSpec{nx, ny, 1.0, walls});
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.diameter[i] *= 1.02 + 0.01 * u(rng);
        s.x[i] += 1e-3 * u(rng);
        s.y[i] += 1e-3 * u(rng);
        s.mass[i] = 1.0 + 0.5 * u(rng);
    }
    return s;
}

} // namespace

TEST(FixedNetwork, ForcesAreThePairScatterBitForBit) {
    // Up to 32 grains take the SIMD pass where the build has it, 35 and 36 the portable one.
    struct Case {
        int nx, ny;
        bool walls;
    };
    for (const Case& c :
         {Case{6, 5, true}, Case{6, 4, false}, Case{8, 4, true}, Case{8, 4, false},
          Case{3, 2, true}, Case{4, 4, false}, Case{7, 5, true}, Case{6, 6, false}}) {
        const int nx = c.nx, ny = c.ny;
        const bool walls = c.walls;
        // Each law: the Hertzian one's vector form (a template force_divr, one square root) too.
        const auto check = [&](const auto law) {
            const Snapshot s = jostled_lattice(nx, ny, walls, 17u + nx);
            Simulation sim(State::from_snapshot(s), law, 1e-3);
            sim.compute_forces(); // a fresh list, and the Verlet list's forces
            State st = sim.state();
            const auto list_fx = st.fx, list_fy = st.fy;
            st.ux[3] += 2e-4; // displacements since the build: the network follows them
            st.uy[5] -= 3e-4;
            FixedNetwork net;
            net.build(sim.state(), sim.forces().list());
            net.select(st.box, law);
            ASSERT_GE(net.pairs(), 2 * s.size()) << "a squeezed lattice: most neighbours touch";
            const std::size_t n = st.size();
#if defined(GRAINS_TEST_AVX512_ENGINE)
            if (__builtin_cpu_supports("avx512f")) {
                EXPECT_EQ(net.simd_pass(), n <= 32) << n;
            }
#endif
            net.compute(st);
            std::vector<double> fx(n, 0.0), fy(n, 0.0);
            for (std::size_t p = 0; p < net.pairs(); ++p) {
                const FixedNetwork::Pair q = net.pair(p);
                const double dx = q.dxr + (st.ux[q.i] - st.ux[q.j]);
                const double dy = q.dyr + (st.uy[q.i] - st.uy[q.j]);
                const double f = law.force_divr(std::sqrt(dx * dx + dy * dy), q.s);
                fx[q.i] += f * dx;
                fy[q.i] += f * dy;
                fx[q.j] -= f * dx;
                fy[q.j] -= f * dy;
            }
            std::size_t wall_contacts = 0;
            for (std::size_t i = 0; i < n; ++i)
                for_each_wall_contact(st.box, st.yr[i] + st.uy[i], st.diameter[i],
                                      [&](const WallContact& c) {
                                          fy[i] += wall_ghost_force(law, c, st.diameter[i]);
                                          ++wall_contacts;
                                      });
            EXPECT_EQ(wall_contacts, net.wall_contacts());
            EXPECT_EQ(walls, wall_contacts > 0);
            for (std::size_t i = 0; i < n; ++i) {
                EXPECT_TRUE(same_bits(st.fx[i], fx[i])) << n << " " << walls << " grain " << i;
                EXPECT_TRUE(same_bits(st.fy[i], fy[i])) << n << " " << walls << " grain " << i;
            }
            // At the build's positions the network's forces are the Verlet list's.
            State at_build = sim.state();
            net.compute(at_build);
            for (std::size_t i = 0; i < n; ++i) {
                EXPECT_NEAR(at_build.fx[i], list_fx[i], 1e-14) << i;
                EXPECT_NEAR(at_build.fy[i], list_fy[i], 1e-14) << i;
            }
        };
        check(LinearSpring{});
        check(HertzianSpring{});
    }
}
