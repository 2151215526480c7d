// The pair law, walls and pressure against independent references: finite differences of the
// energy, closed forms, and the device's contact count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "helpers.hpp"
#include "model/contacts.hpp"
#include "model/lattice.hpp"
#include "simulation.hpp"

using namespace grains;

namespace {

double total_energy(const Snapshot& s) {
    return summarize_contacts(s, LinearSpring{s.eps}).energy;
}

void expect_forces_match_gradient(const Snapshot& s0) {
    Simulation sim(State::from_snapshot(s0), LinearSpring{s0.eps}, 1e-3);
    sim.compute_forces();
    const State& st = sim.state();
    const double h = 1e-6;
    double fmax = 0.0;
    for (std::size_t i = 0; i < s0.size(); ++i)
        fmax = std::max({fmax, std::abs(st.fx[i]), std::abs(st.fy[i])});
    ASSERT_GT(fmax, 1e-3) << "test configuration has no overlaps";
    for (std::size_t i = 0; i < s0.size(); ++i) {
        for (int dim = 0; dim < 2; ++dim) {
            Snapshot p = s0, m = s0;
            (dim == 0 ? p.x : p.y)[i] += h;
            (dim == 0 ? m.x : m.y)[i] -= h;
            const double grad = (total_energy(p) - total_energy(m)) / (2 * h);
            const double f = dim == 0 ? st.fx[i] : st.fy[i];
            EXPECT_NEAR(f, -grad, 1e-7 * std::max(1.0, fmax)) << "grain " << i << " dim " << dim;
        }
    }
}

} // namespace

TEST(PairLaw, ForceIsMinusDerivativeOfEnergy) {
    const LinearSpring law{2.5};
    const double s = 1.1, h = 1e-6;
    for (double r : {0.5, 0.9, 1.0, 1.09}) {
        const double dudr = (law.energy(r + h, s) - law.energy(r - h, s)) / (2 * h);
        EXPECT_NEAR(law.force(r, s), -dudr, 1e-8);
        EXPECT_NEAR(law.force_divr(r, s) * r, law.force(r, s), 1e-14);
        const double d2 =
            (law.energy(r + h, s) - 2 * law.energy(r, s) + law.energy(r - h, s)) / (h * h);
        EXPECT_NEAR(law.stiffness(r, s), d2, 1e-3);
    }
    EXPECT_DOUBLE_EQ(law.energy(s, s), 0.0);
}

TEST(Forces, MatchEnergyGradientWithWalls) {
    expect_forces_match_gradient(test::random_packing(24, 5.0, 4.5, true, 7));
}

TEST(Forces, MatchEnergyGradientFullyPeriodic) {
    expect_forces_match_gradient(test::random_packing(24, 5.0, 4.6, false, 11));
}

TEST(Forces, MatchEnergyGradientAcrossPeriodicBoundary) {
    // Two grains that touch only through the periodic image in x, one pressed into a wall.
    Snapshot s;
    s.box = Box{3.0, 2.0, true, false};
    s.x = {0.05, 2.1};
    s.y = {0.45, 0.6};
    s.diameter = {1.0, 1.0};
    s.mass = {1.0, 1.0};
    expect_forces_match_gradient(s);
    const ContactSummary c = summarize_contacts(s, LinearSpring{});
    EXPECT_EQ(c.n_pair_contacts, 1u);
    EXPECT_EQ(c.n_wall_contacts, 1u);
}

TEST(Walls, GhostEnergyAndForceClosedForm) {
    // A grain at distance d from the bottom wall: E = U(2d)/2, F_y = -U'(2d) = eps/s (1 - 2d/s).
    Snapshot s = test::one_grain_between_walls(0.4);
    const ContactSummary c = summarize_contacts(s, LinearSpring{});
    EXPECT_NEAR(c.energy, 0.5 * 0.5 * (1 - 0.8) * (1 - 0.8), 1e-15);
    Simulation sim(State::from_snapshot(s), LinearSpring{}, 1e-3);
    sim.compute_forces();
    EXPECT_NEAR(sim.state().fy[0], 1.0 * (1 - 0.8), 1e-15);
    EXPECT_EQ(sim.state().fx[0], 0.0);
}

TEST(Pressure, ZeroAtContactAndProportionalToOverlap) {
    // Fully periodic triangular lattice at contact: p = 0; inflate by delta: p = sqrt(3) f / sigma
    // with f = eps delta/(1+delta) per contact (closed form for the perfect lattice).
    LatticeSpec l{8, 8, 1.0, false};
    Snapshot s = hexagonal_lattice(l);
    EXPECT_NEAR(summarize_contacts(s, LinearSpring{}).pressure, 0.0, 1e-15);
    for (double delta : {1e-8, 1e-6, 1e-3, 1e-2}) {
        Snapshot t = s;
        for (double& d : t.diameter)
            d *= 1 + delta;
        const ContactSummary c = summarize_contacts(t, LinearSpring{});
        const double sg = 1 + delta, f = (1.0 / sg) * (1 - 1.0 / sg);
        const double expect = 3.0 * 64 * f * 1.0 / (2.0 * t.box.area());
        EXPECT_EQ(c.n_pair_contacts, 3u * 64u);
        EXPECT_NEAR(c.pressure / expect, 1.0, 1e-9) << delta;
    }
}

TEST(Device, NinetyContactsCountingWalls) {
    Snapshot s = test::device_lattice();
    for (double& d : s.diameter)
        d *= 1 + 1e-9; // just into contact
    const ContactSummary c = summarize_contacts(s, LinearSpring{});
    EXPECT_EQ(c.n_pair_contacts, 78u);
    EXPECT_EQ(c.n_wall_contacts, 12u);
    EXPECT_EQ(c.n_contacts(), 90u);
}

namespace {

// A number in [0, 1) fixed by (a, b): splitmix64 of the pair.
double jitter(long a, long b, unsigned salt) {
    std::uint64_t z = (static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ULL) ^
                      (static_cast<std::uint64_t>(b) + 0xBF58476D1CE4E5B9ULL + salt);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

// The covered fraction by counting pixels, about h wide (the box an integer number of them
// each way), whose one sample point (jittered within the pixel, so that the lattice's rows do
// not alias with the grid's) lies in any grain, its periodic images included: an independent
// count, to about 2e-5 at h = 0.002 (measured: at most 1.3e-5 here).
double covered_by_pixels(const Snapshot& s, double h) {
    const long nx = std::lround(s.box.Lx / h), ny = std::lround(s.box.Ly / h);
    const double hx = s.box.Lx / static_cast<double>(nx), hy = s.box.Ly / static_cast<double>(ny);
    std::vector<char> in(static_cast<std::size_t>(nx * ny), 0);
    for (std::size_t i = 0; i < s.size(); ++i) {
        const double r = 0.5 * s.diameter[i], cx = s.px(i), cy = s.py(i);
        for (long a = static_cast<long>(std::floor((cx - r) / hx)) - 1;
             a <= static_cast<long>(std::ceil((cx + r) / hx)); ++a)
            for (long b = static_cast<long>(std::floor((cy - r) / hy)) - 1;
                 b <= static_cast<long>(std::ceil((cy + r) / hy)); ++b) {
                const double x = (a + jitter(a, b, 1)) * hx, y = (b + jitter(a, b, 2)) * hy;
                if ((x - cx) * (x - cx) + (y - cy) * (y - cy) > r * r)
                    continue;
                long ia = a, ib = b;
                if (s.box.periodic_x)
                    ia = ((a % nx) + nx) % nx;
                if (s.box.periodic_y)
                    ib = ((b % ny) + ny) % ny;
                if (ia < 0 || ib < 0 || ia >= nx || ib >= ny)
                    continue; // beyond a wall
                in[static_cast<std::size_t>(ib * nx + ia)] = 1;
            }
    }
    double n = 0.0;
    for (char c : in)
        n += c;
    return n / static_cast<double>(nx * ny);
}

} // namespace

// Each overlap counted once: against a pixel count of the union, on the walled device and a
// periodic crystal, just touching and compressed by 1% and 8% (where the sum of the disks'
// areas exceeds the box); refused (NaN) where three grains could share a point.
TEST(Contacts, CoveredFractionIsTheUnionsAreaByAPixelCount) {
    const Snapshot device = test::device_lattice();
    const Snapshot crystal = hexagonal_lattice(LatticeSpec{6, 6, 1.0, false});
    for (const Snapshot* base : {&device, &crystal})
        for (double grow : {1.0 + 1e-9, 1.01, 1.08}) {
            Snapshot s = *base;
            for (double& d : s.diameter)
                d *= grow;
            const double covered = covered_fraction(s), pixels = covered_by_pixels(s, 0.002);
            EXPECT_NEAR(covered, pixels, 5e-5) << grow;
            EXPECT_LE(covered, 1.0);
            if (grow > 1.05) {
                EXPECT_GT(packing_fraction(s) - covered, 0.05) << "the overlaps are counted";
            }
        }
    Snapshot squeezed = crystal;
    for (double& d : squeezed.diameter)
        d *= 1.2;
    EXPECT_TRUE(std::isnan(covered_fraction(squeezed)));
}

TEST(Lattice, PackingFractionsAndMassPatterns) {
    Snapshot w = hexagonal_lattice(LatticeSpec{10, 10, 1.0, true});
    EXPECT_NEAR(packing_fraction(w), 0.89, 0.005);
    Snapshot p = hexagonal_lattice(LatticeSpec{10, 10, 1.0, false});
    EXPECT_NEAR(packing_fraction(p), M_PI / (2 * std::sqrt(3.0)), 1e-12);
    Snapshot d = test::device_lattice();
    int light = 0;
    for (double m : d.mass)
        light += m < 0.05;
    EXPECT_EQ(light, 9);
    // Every light grain is surrounded by heavy ones.
    Snapshot t = d;
    for (double& x : t.diameter)
        x *= 1 + 1e-9;
    for_each_pair_contact(t, [&](const PairContact& c) {
        EXPECT_FALSE(d.mass[c.i] < 0.05 && d.mass[c.j] < 0.05) << c.i << " " << c.j;
    });
    LatticeSpec l{10, 10, 1.0, true};
    Snapshot b = hexagonal_lattice(l), dd = b, c = b;
    MassSpec mb;
    mb.pattern = MassPattern::b;
    mb.ratio = 10;
    assign_masses(b, l, mb);
    mb.pattern = MassPattern::d;
    assign_masses(dd, l, mb);
    mb.pattern = MassPattern::c;
    mb.n_large = 50;
    assign_masses(c, l, mb);
    auto heavy = [](const Snapshot& s) {
        int h = 0;
        for (double m : s.mass)
            h += m > 5;
        return h;
    };
    EXPECT_EQ(heavy(b), 25);
    EXPECT_EQ(heavy(dd), 75);
    EXPECT_EQ(heavy(c), 50);
}
