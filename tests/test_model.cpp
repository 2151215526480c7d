// The pair law, walls and pressure against independent references: finite differences of the
// energy, closed forms, and the device's contact count.
#include <gtest/gtest.h>

#include <cmath>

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
