#pragma once
// Analytic Hessian of the total energy: for each contact the radial term
// k n n^T and the tangential term (U'(r)/r)(I - n n^T) = -(f/r)(I - n n^T); walls add 2 U''(2d)
// to yy only. Periodic images through the snapshot's minimum image; any mix of sizes.
#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "model/contacts.hpp"
#include "model/pair_law.hpp"

namespace grains {

// Calls emit(row, col, value) for every non-zero entry (duplicates are to be summed).
template <class Law, class Emit>
void assemble_hessian(const Snapshot& s, const Law& law, Emit&& emit) {
    for_each_pair_contact(s, [&](const PairContact& c) {
        const double nx = c.dx / c.r, ny = c.dy / c.r;
        const double k = law.stiffness(c.r, c.s);
        const double t = -law.force(c.r, c.s) / c.r; // U'(r)/r
        const double b[2][2] = {{k * nx * nx + t * (1 - nx * nx), (k - t) * nx * ny},
                                {(k - t) * nx * ny, k * ny * ny + t * (1 - ny * ny)}};
        const long i = static_cast<long>(c.i), j = static_cast<long>(c.j);
        for (int a = 0; a < 2; ++a)
            for (int d = 0; d < 2; ++d) {
                emit(2 * i + a, 2 * i + d, b[a][d]);
                emit(2 * j + a, 2 * j + d, b[a][d]);
                emit(2 * i + a, 2 * j + d, -b[a][d]);
                emit(2 * j + a, 2 * i + d, -b[a][d]);
            }
    });
    for_each_wall_contact(s, [&](std::size_t i, const WallContact& w) {
        const long r = 2 * static_cast<long>(i) + 1;
        emit(r, r, wall_ghost_stiffness(law, w, s.diameter[i]));
    });
}

// The scene's law, resolved once for the whole assembly.
template <class Emit> void assemble_hessian(const Snapshot& s, const PairLaw& law, Emit&& emit) {
    law.visit([&](const auto& l) { assemble_hessian(s, l, emit); });
}

Eigen::MatrixXd dense_hessian(const Snapshot& s, const PairLaw& law);
Eigen::SparseMatrix<double> sparse_hessian(const Snapshot& s, const PairLaw& law);

} // namespace grains
