// mean_local_psi6 against lattices whose hexatic order is known exactly.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "model/lattice.hpp"
#include "order_parameters.hpp"
#include "voronoi_nkk.hpp"

namespace grains {
namespace {

double psi6_of(const std::vector<double>& x, const std::vector<double>& y, const Box& box) {
    return mean_local_psi6(voronoi_neighbours(x, y, box), x, y, box);
}

TEST(OrderParameters, HexagonalLatticeHasPsi6One) {
    LatticeSpec l;
    l.nx = 8;
    l.ny = 8;
    l.walls = false;
    const Snapshot s = hexagonal_lattice(l);
    EXPECT_NEAR(psi6_of(s.x, s.y, s.box), 1.0, 1e-12);
}

TEST(OrderParameters, SquareLatticeHasPsi6Zero) {
    // Four neighbours at right angles: exp(6 i theta) = 1, -1, 1, -1, so |psi6| = 0 exactly.
    Box box;
    box.Lx = box.Ly = 8.0;
    box.periodic_x = box.periodic_y = true;
    std::vector<double> x, y;
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 8; ++j) {
            x.push_back(i + 0.5);
            y.push_back(j + 0.5);
        }
    EXPECT_NEAR(psi6_of(x, y, box), 0.0, 1e-12);
}

TEST(OrderParameters, RotatingTheCrystalKeepsItsModulus) {
    // |psi6| is the local order's modulus: a crystal turned by any angle keeps 1. Open box
    // (no images), so only the bulk grains have six neighbours; compare with the unrotated one.
    LatticeSpec l;
    l.nx = 7;
    l.ny = 7;
    const Snapshot s = hexagonal_lattice(l);
    Box open;
    open.Lx = open.Ly = 100.0;
    open.periodic_x = open.periodic_y = false;
    std::vector<double> x(s.x), y(s.y), xr(s.size()), yr(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        x[i] += 40.0;
        y[i] += 40.0;
        const double c = std::cos(0.3), sn = std::sin(0.3);
        xr[i] = 50.0 + c * (x[i] - 50.0) - sn * (y[i] - 50.0);
        yr[i] = 50.0 + sn * (x[i] - 50.0) + c * (y[i] - 50.0);
    }
    EXPECT_NEAR(psi6_of(xr, yr, open), psi6_of(x, y, open), 1e-9);
    EXPECT_LT(psi6_of(x, y, open), 1.0); // the rim's cells are not hexagons
}

} // namespace
} // namespace grains
