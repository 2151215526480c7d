#pragma once
// Shared test fixtures: random dense packings, small devices.
#include <cstring>
#include <random>
#include <vector>

#include "model/lattice.hpp"
#include "model/snapshot.hpp"
#include "simulation.hpp"

namespace grains {

// The tests' peer of Simulation: what only tests may change.
struct SimulationTestAccess {
    // Split loops over threads from n grains on, to exercise threads on small systems.
    static void set_parallel_min(Simulation& sim, std::size_t n) { sim.set_parallel_min(n); }
};

} // namespace grains

namespace grains::test {

// The same bits (not merely equal: -0 and +0 differ, a NaN equals itself).
inline bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}
// Any two contiguous arrays of doubles (the state's are cache-line aligned, snapshots' are not).
template <class A, class B> bool same_bits(const A& a, const B& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// n grains of diameter in [0.8, 1.2] at random positions in an Lx x Ly cell (overlapping).
inline Snapshot random_packing(int n, double Lx, double Ly, bool walls, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Snapshot s;
    s.box.Lx = Lx;
    s.box.Ly = Ly;
    s.box.periodic_x = true;
    s.box.periodic_y = !walls;
    for (int i = 0; i < n; ++i) {
        s.x.push_back(Lx * u(rng));
        s.y.push_back(walls ? 0.3 + (Ly - 0.6) * u(rng) : Ly * u(rng));
        s.diameter.push_back(0.8 + 0.4 * u(rng));
        s.mass.push_back(0.5 + u(rng));
    }
    return s;
}

// One unit grain at (1.5, y) in a 3 x Ly cell, periodic in x, walls at y = 0 and Ly.
inline Snapshot one_grain_between_walls(double y, double Ly = 3.0) {
    Snapshot s;
    s.box = Box{3.0, Ly, true, false};
    s.x = {1.5};
    s.y = {y};
    s.diameter = {1.0};
    s.mass = {1.0};
    return s;
}

inline Snapshot device_lattice(double m_small = 0.01, double ratio = 10.0) {
    LatticeSpec l{6, 5, 1.0, true};
    Snapshot s = hexagonal_lattice(l);
    MassSpec m;
    m.pattern = MassPattern::d;
    m.alternate_even_rows = true;
    m.m_small = m_small;
    m.ratio = ratio;
    assign_masses(s, l, m);
    s.ports.input = lattice_index(l, 0, 0);
    s.ports.output = lattice_index(l, 4, 0);
    s.ports.control = lattice_index(l, 2, 3);
    return s;
}

// Pattern (d) lattice nx x ny between walls, m_L/m_S = 10, just compressed (p ~ 1e-3): a wide gap
// around omega = 14.9 with dense bands either side, repeated modes from the periodic direction.
inline Snapshot pattern_d_lattice(int nx, int ny) {
    const LatticeSpec l{nx, ny, 1.0, true};
    Snapshot s = hexagonal_lattice(l);
    MassSpec m;
    m.pattern = MassPattern::d;
    m.m_small = 0.01;
    m.ratio = 10;
    assign_masses(s, l, m);
    for (double& d : s.diameter)
        d *= 1 + 1e-3;
    return s;
}

} // namespace grains::test

#include <vector>

#include "model/contacts.hpp"
#include "model/linear_spring.hpp"

namespace grains::test {

// Reference forces from the model's evaluator over every contact (no engine involved).
inline void reference_forces(const Snapshot& s, std::vector<double>& fx, std::vector<double>& fy) {
    const LinearSpring law{s.eps};
    fx.assign(s.size(), 0.0);
    fy.assign(s.size(), 0.0);
    for_each_pair_contact(s, [&](const PairContact& c) {
        const double f = law.force_divr(c.r, c.s);
        fx[c.i] += f * c.dx;
        fy[c.i] += f * c.dy;
        fx[c.j] -= f * c.dx;
        fy[c.j] -= f * c.dy;
    });
    for_each_wall_contact(s, [&](std::size_t i, const WallContact& w) {
        fy[i] += wall_ghost_force(law, w, s.diameter[i]);
    });
}

} // namespace grains::test
