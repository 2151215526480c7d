#pragma once
// Hexagonal lattices: Nx grains per row, Ny rows, odd rows shifted by
// sigma/2. Between walls Ly = sigma + (Ny - 1) sqrt(3)/2 sigma so rows 0 and Ny-1 touch the walls
// at zero pressure; fully periodic Ly = Ny sqrt(3)/2 sigma. Grain index = row * Nx + column.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "snapshot.hpp"

namespace grains {

struct LatticeSpec {
    int nx = 6;
    int ny = 5;
    double sigma = 1.0;
    bool walls = true; // false: fully periodic
};

inline int lattice_index(const LatticeSpec& l, int row, int column) {
    return row * l.nx + column;
}

inline Snapshot hexagonal_lattice(const LatticeSpec& l) {
    if (l.nx < 1 || l.ny < 1)
        throw std::invalid_argument("lattice needs nx >= 1 and ny >= 1");
    if (!l.walls && l.ny % 2 != 0)
        throw std::invalid_argument("a fully periodic hexagonal lattice needs an even ny, got " +
                                    std::to_string(l.ny));
    Snapshot s;
    const double h = std::sqrt(3.0) / 2.0 * l.sigma;
    s.box.Lx = l.nx * l.sigma;
    s.box.periodic_x = true;
    s.box.periodic_y = !l.walls;
    s.box.Ly = l.walls ? l.sigma + (l.ny - 1) * h : l.ny * h;
    const double y0 = l.walls ? 0.5 * l.sigma : 0.5 * h;
    for (int row = 0; row < l.ny; ++row)
        for (int col = 0; col < l.nx; ++col) {
            s.x.push_back((col + 0.25 + 0.5 * (row % 2)) * l.sigma);
            s.y.push_back(y0 + row * h);
        }
    s.diameter.assign(s.x.size(), l.sigma);
    s.mass.assign(s.x.size(), 1.0);
    return s;
}

enum class MassPattern { uniform, b, c, d, list };

struct MassSpec {
    MassPattern pattern = MassPattern::uniform;
    double m_small = 1.0;
    double ratio = 1.0;               // m_L / m_S
    int n_large = 0;                  // pattern c
    std::uint64_t seed = 1;           // pattern c
    bool alternate_even_rows = false; // b, d: which rows alternate (paper's N = 100: odd rows)
    std::vector<double> list;         // pattern list: one mass per grain
};

// (b): non-alternating rows all light, alternating rows light/heavy; (d): (b) inverted, so every
// light grain is surrounded by heavy ones; (c): n_large heavy grains placed at random.
inline void assign_masses(Snapshot& s, const LatticeSpec& l, const MassSpec& m) {
    const std::size_t n = s.size();
    const double ms = m.m_small, ml = m.m_small * m.ratio;
    s.mass.assign(n, ms);
    auto alternating = [&](int row) { return (row % 2 == 0) == m.alternate_even_rows; };
    switch (m.pattern) {
    case MassPattern::uniform:
        break;
    case MassPattern::b:
    case MassPattern::d: {
        if (l.nx % 2 != 0)
            throw std::invalid_argument("mass patterns b and d need an even nx");
        const bool inv = m.pattern == MassPattern::d;
        for (int row = 0; row < l.ny; ++row)
            for (int col = 0; col < l.nx; ++col) {
                const bool heavy_b = alternating(row) && col % 2 == 1;
                s.mass[lattice_index(l, row, col)] = (heavy_b != inv) ? ml : ms;
            }
        break;
    }
    case MassPattern::c: {
        if (m.n_large < 0 || static_cast<std::size_t>(m.n_large) > n)
            throw std::invalid_argument("n_large must lie in [0, N]");
        std::vector<std::size_t> idx(n);
        for (std::size_t i = 0; i < n; ++i)
            idx[i] = i;
        std::mt19937_64 rng(m.seed);
        for (std::size_t i = n - 1; i > 0; --i) { // Fisher-Yates: same on every platform
            const std::size_t j = rng() % (i + 1);
            std::swap(idx[i], idx[j]);
        }
        for (int k = 0; k < m.n_large; ++k)
            s.mass[idx[k]] = ml;
        break;
    }
    case MassPattern::list:
        if (m.list.size() != n)
            throw std::invalid_argument("mass list has " + std::to_string(m.list.size()) +
                                        " entries for " + std::to_string(n) + " grains");
        s.mass = m.list;
        break;
    }
}

} // namespace grains
