// The force loop's variants (absolute positions, one diameter) against the general loop: each
// leaves out reads, not arithmetic, so forces, energy and virial must come out bit for bit. The
// one exception is the SIMD loop for absolute positions and one size without energy, which
// takes 1/r from a refined reciprocal square root: it must agree to a few roundings.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "force_kernel.hpp"
#include "helpers.hpp"
#include "max_displacement.hpp"
#include "model/hertzian_spring.hpp"
#include "model/lattice.hpp"
#include "simulation.hpp"

using namespace grains;

namespace {

bool same(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// Forces and totals of one compiled loop on a state whose list is current.
template <bool Walls, bool Absolute, bool Uniform, bool Energy = true>
ForceTotals loop_forces(State& st, const VerletList& list, std::vector<double>& fx,
                        std::vector<double>& fy) {
    KernelScratch scratch;
    ForceTotals t;
    Exec ex;
    evaluate_forces<LinearSpring, Walls, true, !Walls, Energy, Absolute, Uniform>(
        st, list, LinearSpring{}, ex, scratch, Energy ? &t : nullptr, nullptr);
    fx.assign(st.fx.begin(), st.fx.end());
    fy.assign(st.fy.begin(), st.fy.end());
    return t;
}

// Moves a packing so that reference and displacement both matter, and codes the same positions
// absolutely (reference zero) in a second state.
template <bool Walls> void check_variants(bool one_diameter) {
    Snapshot s = test::random_packing(80, 9.0, 8.0, Walls, 11);
    if (one_diameter)
        s.diameter.assign(s.size(), 1.05);
    State ref = State::from_snapshot(s);
    for (std::size_t i = 0; i < ref.size(); ++i) {
        ref.ux[i] = 0.05 * std::sin(1.3 * i);
        ref.uy[i] = 0.05 * std::cos(0.7 * i);
    }
    VerletList list(0.3);
    Exec ex;
    list.build(ref, ex);
    std::vector<double> fx, fy, gx, gy;
    const ForceTotals general = loop_forces<Walls, false, false>(ref, list, fx, fy);
    ASSERT_GT(general.pair_contacts, 50u);

    State abs = ref;
    abs.use_absolute_positions();
    VerletList abs_list(0.3);
    abs_list.build(abs, ex);
    ASSERT_EQ(abs_list.uniform_diameter() > 0.0, one_diameter);
    // The general loop on the absolutely coded state is the reference for its variants.
    const ForceTotals g_abs = loop_forces<Walls, false, false>(abs, abs_list, fx, fy);
    auto expect_same = [&](const ForceTotals& t, const char* what) {
        for (std::size_t i = 0; i < abs.size(); ++i) {
            ASSERT_TRUE(same(gx[i], fx[i]) && same(gy[i], fy[i])) << what << " grain " << i;
        }
        EXPECT_TRUE(same(t.energy, g_abs.energy)) << what;
        EXPECT_TRUE(same(t.virial_pairs, g_abs.virial_pairs)) << what;
        EXPECT_TRUE(same(t.virial_walls, g_abs.virial_walls)) << what;
        EXPECT_EQ(t.pair_contacts, g_abs.pair_contacts) << what;
        EXPECT_EQ(t.wall_contacts, g_abs.wall_contacts) << what;
    };
    expect_same(loop_forces<Walls, true, false>(abs, abs_list, gx, gy), "absolute");
    if (one_diameter) {
        expect_same(loop_forces<Walls, true, true>(abs, abs_list, gx, gy), "absolute, one size");
        expect_same(loop_forces<Walls, false, true>(abs, abs_list, gx, gy), "one size");
        // Forces only: each pair force within a few roundings of the law's (|f| <= ~0.4 here).
        loop_forces<Walls, true, true, false>(abs, abs_list, gx, gy);
        double worst = 0.0;
        for (std::size_t i = 0; i < abs.size(); ++i)
            worst = std::max({worst, std::abs(gx[i] - fx[i]), std::abs(gy[i] - fy[i])});
        EXPECT_LT(worst, 2e-15) << "forces-only loop, one size";
    } else {
        loop_forces<Walls, true, false, false>(abs, abs_list, gx, gy);
        for (std::size_t i = 0; i < abs.size(); ++i)
            ASSERT_TRUE(same(gx[i], fx[i]) && same(gy[i], fy[i])) << "forces-only, grain " << i;
    }
    // Recoding the positions rounds each coordinate once: the physics is unchanged.
    for (std::size_t i = 0; i < abs.size(); ++i) {
        EXPECT_NEAR(fx[i], ref.fx[i], 1e-12) << i;
        EXPECT_NEAR(fy[i], ref.fy[i], 1e-12) << i;
    }
    EXPECT_NEAR(g_abs.energy, general.energy, 1e-12 * std::abs(general.energy));
    EXPECT_EQ(g_abs.pair_contacts, general.pair_contacts);
}

} // namespace

TEST(KernelVariants, PeriodicVariantsGiveTheGeneralLoopsBits) {
    check_variants<false>(false);
    check_variants<false>(true);
}

TEST(KernelVariants, WalledVariantsGiveTheGeneralLoopsBits) {
    check_variants<true>(false);
    check_variants<true>(true);
}

TEST(KernelVariants, AbsoluteTrajectoryFollowsTheReferenceOne) {
    // A short thermal run coded both ways: the same motion up to the rounding of the recoding.
    Snapshot s = test::random_packing(60, 8.0, 7.0, false, 5);
    auto run = [&](bool absolute, int threads) {
        Simulation sim(State::from_snapshot(s), LinearSpring{}, 2e-3, threads);
        SimulationTestAccess::set_parallel_min(sim, 1);
        if (absolute)
            sim.use_absolute_positions();
        for (std::size_t i = 0; i < s.size(); ++i) {
            sim.state().vx[i] = 0.3 * std::sin(1.7 * i);
            sim.state().vy[i] = 0.3 * std::cos(2.3 * i);
        }
        sim.advance(300);
        return sim.state().snapshot();
    };
    const Snapshot a = run(false, 1), b = run(true, 1), c = run(true, 2);
    for (std::size_t i = 0; i < s.size(); ++i) {
        EXPECT_NEAR(a.dx(i, 0), b.dx(i, 0), 1e-9) << i;
        EXPECT_NEAR(a.dy(i, 0), b.dy(i, 0), 1e-9) << i;
        EXPECT_TRUE(same(b.x[i], c.x[i]) && same(b.y[i], c.y[i])) << "threads, grain " << i;
    }
}

TEST(KernelVariants, DriveReturnsAbsolutePositionsToAReference) {
    // The drive prescribes a displacement from the reference: it must not start from zero.
    Snapshot s = test::device_lattice();
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    sim.use_absolute_positions();
    const Snapshot before = sim.state().snapshot();
    sim.start_drive(Drive{0, 1e-6, 14.9, 0.0, false});
    EXPECT_FALSE(sim.state().absolute_positions);
    for (std::size_t i = 0; i < s.size(); ++i) {
        EXPECT_EQ(sim.state().xr[i], before.x[i]) << i;
        EXPECT_EQ(sim.state().ux[i], 0.0) << i;
    }
    sim.advance(10);
    EXPECT_NEAR(sim.state().xr[0] + sim.state().ux[0], before.x[0], 1e-5);
}

TEST(KernelVariants, ReferenceWrittenWhilePositionsAreAbsoluteIsRefused) {
    Snapshot s = test::random_packing(20, 6.0, 6.0, false, 2);
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    sim.use_absolute_positions();
    sim.state().xr[3] = 0.5; // code that forgot the positions are absolute
    sim.invalidate_structure();
    EXPECT_THROW(sim.advance(1), std::logic_error);
}

TEST(MaxDisplacement2, LargestValueAndAnyNonFiniteFlagged) {
    MaxDisplacement2 m;
    EXPECT_EQ(m.value(), 0.0);
    for (double d : {0.0, 3.5e-9, 2.25, 1e-300, 1e300, 7.0})
        m.add(d);
    EXPECT_EQ(m.value(), 1e300);
    const double inf = std::numeric_limits<double>::infinity();
    for (double bad : {inf, std::nan(""), -std::nan(""), 0.0 * inf}) {
        MaxDisplacement2 b;
        b.add(1.0);
        b.add(bad);
        b.add(4.0); // a finite value after it must not hide it
        EXPECT_EQ(b.value(), inf) << bad;
    }
}

TEST(KernelVariants, SimdLoopOnACrystalWithConsecutiveNeighbours) {
    // A compressed periodic crystal listed in index order: most SIMD columns are runs of eight
    // consecutive grains, which the AVX-512 loop reads with plain loads instead of gathers, as
    // the list's run table says. One crystal of whole groups, one of 2490 grains (a partial last
    // group, more than one chunk), each also after its grains moved and the list was rebuilt.
    for (const LatticeSpec l : {LatticeSpec{40, 24, 1.0, false}, LatticeSpec{83, 30, 1.0, false}}) {
        Snapshot s = hexagonal_lattice(l);
        for (std::size_t i = 0; i < s.size(); ++i) {
            s.diameter[i] = 1.02;
            s.x[i] += 0.01 * std::sin(1.3 * i);
            s.y[i] += 0.01 * std::cos(0.9 * i);
        }
        State st = State::from_snapshot(s);
        st.use_absolute_positions();
        VerletList list(0.3);
        Exec ex;
        for (int build = 0; build < 2; ++build) {
            if (build == 1) // a new table: the grains moved by up to 0.2, beyond skin / 2
                for (std::size_t i = 0; i < st.size(); ++i) {
                    st.ux[i] += 0.2 * std::sin(0.37 * i);
                    st.uy[i] += 0.2 * std::cos(0.41 * i);
                }
            list.build(st, ex);
            ASSERT_GT(list.uniform_diameter(), 0.0);
            // The run table against the columns themselves, every column of every whole group.
            ASSERT_TRUE(list.has_runs());
            std::size_t runs = 0;
            for (std::size_t b = 0; b + 8 <= st.size(); b += 8)
                for (std::size_t k = 0; k < list.stride(); ++k) {
                    bool run = true;
                    for (std::size_t q = 1; q < 8; ++q)
                        run = run && list.neighbour(b + q, k) == list.neighbour(b, k) + q;
                    runs += run ? 1 : 0;
                    ASSERT_EQ(list.run_starts(k)[b / 8],
                              run ? list.neighbour(b, k) : VerletList::no_run)
                        << "group " << b / 8 << ", column " << k;
                }
            if (st.size() % 8 != 0) {
                for (std::size_t k = 0; k < list.stride(); ++k) {
                    ASSERT_EQ(list.run_starts(k)[st.size() / 8], VerletList::no_run);
                }
            }
            if (build == 0) {
                EXPECT_GT(runs, st.size() / 8) << "the crystal should give consecutive columns";
            }
            std::vector<double> fx, fy, gx, gy, hx, hy;
            loop_forces<false, false, false>(st, list, fx, fy); // the general loop
            loop_forces<false, true, true, false>(st, list, gx, gy);
            double worst = 0.0, largest = 0.0;
            for (std::size_t i = 0; i < st.size(); ++i) {
                worst = std::max({worst, std::abs(gx[i] - fx[i]), std::abs(gy[i] - fy[i])});
                largest = std::max({largest, std::abs(fx[i]), std::abs(fy[i])});
            }
            EXPECT_GT(largest, 1e-3);
            EXPECT_LT(worst, 2e-15);
            // Loading a run or gathering it gives the same bits.
            list.gather_every_group();
            loop_forces<false, true, true, false>(st, list, hx, hy);
            EXPECT_TRUE(test::same_bits(gx, hx) && test::same_bits(gy, hy))
                << st.size() << " grains";
        }
    }
}

TEST(KernelVariants, ThermalCrystalBitIdenticalForOneAndTwoThreads) {
    // Above the parallel threshold (chunks of 2048 grains): absolute positions, one diameter,
    // the SIMD loop and the kicks in the force pass, undamped and damped.
    LatticeSpec l{80, 64, 1.0, false};
    Snapshot s = hexagonal_lattice(l);
    for (double& d : s.diameter)
        d *= 1.01;
    for (double b : {0.0, 0.05}) {
        auto run = [&](int threads) {
            Simulation sim(State::from_snapshot(s), LinearSpring{}, 0.01, threads);
            sim.use_absolute_positions();
            sim.set_damping(b);
            for (std::size_t i = 0; i < s.size(); ++i) {
                sim.state().vx[i] = 0.05 * std::sin(1.7 * i);
                sim.state().vy[i] = 0.05 * std::cos(2.3 * i);
            }
            sim.advance(300);
            return sim.state();
        };
        const State a = run(1), c = run(2);
        for (std::size_t i = 0; i < s.size(); ++i)
            ASSERT_TRUE(same(a.ux[i], c.ux[i]) && same(a.uy[i], c.uy[i]) &&
                        same(a.vx[i], c.vx[i]) && same(a.vy[i], c.vy[i]))
                << "b = " << b << ", grain " << i;
    }
}

TEST(KernelVariants, AbsolutePositionsWhileDrivingAreRefused) {
    Simulation sim(State::from_snapshot(test::device_lattice()), LinearSpring{}, 1e-3);
    sim.start_drive(Drive{0, 1e-6, 14.9, 0.0, false});
    EXPECT_THROW(sim.use_absolute_positions(), std::logic_error);
}

TEST(KernelVariants, WallTestSkippedOnlyInBlocksThatCannotReachAWall) {
    // The list marks the blocks with a grain within reach of a wall at its build; the others
    // skip the wall test until the next build. Blocks 1 and 3 start 0.95 skin from touching the
    // bottom and top walls, block 2 1.05 skin from the top one, block 0 far from both. Moved
    // 0.49 skin towards their walls (no rebuild), blocks 1 and 3 touch and block 2 does not: the
    // forces-only loop must give the bits of the totals loop, which tests every grain. With one
    // diameter and with two (each grain's own reach).
    const double skin = 0.3, spacing = 1.2;
    for (const bool absolute : {false, true})
        for (const bool two_sizes : {false, true}) {
            Snapshot s;
            s.box = Box{128 * spacing, 10.0, true, false}; // blocks 2 and 3 side by side
            for (int b = 0; b < 4; ++b)
                for (int l = 0; l < 64; ++l) {
                    const double d = two_sizes && l % 2 ? 1.02 : 1.0;
                    const double gap = b == 2 ? 1.05 * skin : 0.95 * skin; // 2 (height) - d
                    s.x.push_back(spacing * (b == 3 ? 64 + l : l) + 0.1 * b);
                    s.y.push_back(b == 0 ? 5.0 : b == 1 ? 0.5 * (d + gap) : 10.0 - 0.5 * (d + gap));
                    s.diameter.push_back(d);
                    s.mass.push_back(1.0);
                }
            Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3, 1, skin);
            if (absolute)
                sim.use_absolute_positions();
            sim.compute_forces(); // builds the list
            const std::size_t builds = sim.forces().list().builds();
            for (std::size_t i = 64; i < 256; ++i)
                sim.state().uy[i] += i < 128 ? -0.49 * skin : 0.49 * skin;
            sim.compute_forces();
            ASSERT_EQ(sim.forces().list().builds(), builds) << "moved under skin/2: no rebuild";
            const auto fy = sim.state().fy;
            sim.compute_forces_and_totals();
            EXPECT_TRUE(test::same_bits(fy, sim.state().fy)) << absolute << two_sizes;
            for (std::size_t i = 0; i < 256; ++i) {
                const int push = i >= 64 && i < 128 ? 1 : i >= 192 ? -1 : 0; // the wall's
                ASSERT_EQ((fy[i] > 0.0) - (fy[i] < 0.0), push)
                    << "grain " << i << ", " << absolute << two_sizes;
            }
        }
}

// A crystal meeting every condition of the AVX-512 pass (absolute positions, one diameter, a
// run table), and its forces under a law, against a brute-force sum over all pairs of it.
template <class Law> double worst_against_brute_force(const Law& law, bool& simd_ran) {
    Snapshot s = hexagonal_lattice(LatticeSpec{40, 24, 1.0, false});
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.diameter[i] = 1.02;
        s.x[i] += 0.01 * std::sin(1.3 * i);
        s.y[i] += 0.01 * std::cos(0.9 * i);
    }
    State st = State::from_snapshot(s);
    st.use_absolute_positions();
    VerletList list(0.3);
    Exec ex;
    list.build(st, ex);
    EXPECT_TRUE(list.has_runs());
    EXPECT_GT(list.uniform_diameter(), 0.0);
    KernelScratch scratch;
    evaluate_forces<Law, false, true, true, false, true, true>(st, list, law, ex, scratch, nullptr,
                                                               nullptr);
    simd_ran = scratch.simd_ran;
    const std::size_t n = st.size();
    const double Lx = st.box.Lx, Ly = st.box.Ly;
    double worst = 0.0, largest = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        double fx = 0.0, fy = 0.0;
        for (std::size_t j = 0; j < n; ++j) {
            if (j == i)
                continue;
            double dx = st.ux[i] - st.ux[j], dy = st.uy[i] - st.uy[j];
            dx -= Lx * std::round(dx / Lx);
            dy -= Ly * std::round(dy / Ly);
            const double r2 = dx * dx + dy * dy, sij = 1.02;
            if (r2 < sij * sij) {
                const double f = law.force_divr(std::sqrt(r2), sij);
                fx += f * dx;
                fy += f * dy;
            }
        }
        worst = std::max({worst, std::abs(st.fx[i] - fx), std::abs(st.fy[i] - fy)});
        largest = std::max({largest, std::abs(fx), std::abs(fy)});
    }
    EXPECT_GT(largest, 1e-4);
    return worst / largest;
}

// The Hertzian law without its pass: a law that declares none.
struct HertzianWithoutSimd : HertzianSpring {
    static constexpr bool has_simd_pass = false;
};

TEST(KernelVariants, LawWithoutASimdPassNeverRunsTheSimdPass) {
    bool simd = true;
    EXPECT_LT(worst_against_brute_force(HertzianWithoutSimd{{1.0}}, simd), 1e-13)
        << "the crystal got other forces";
    EXPECT_FALSE(simd) << "a law without a SIMD pass ran one";
}

// The Hertzian law's own AVX-512 form (through 1/r, one square root a contact) gives its
// forces: within a few roundings of the brute-force sum, and the pass did run.
TEST(KernelVariants, HertzianSimdPassGivesTheLawsForces) {
    bool simd = false;
    EXPECT_LT(worst_against_brute_force(HertzianSpring{1.0}, simd), 1e-13);
#if GRAINS_NEIGHBOUR_PASS_AVX512
    EXPECT_TRUE(simd) << "the Hertzian pass did not run on an AVX-512 build";
#endif
    EXPECT_LT(worst_against_brute_force(LinearSpring{1.0}, simd), 1e-13);
}
