#pragma once
// What both partial-spectrum paths share: the sparse mass-weighted dynamical matrix, the
// shift-and-invert solve that collects the modes nearest a shift, and the edges from the modes.
#include <algorithm>
#include <cmath>

#include <Eigen/SparseCore>
#include <Spectra/SymEigsShiftSolver.h>

#include "partial_spectrum.hpp"

namespace grains {

// D = M^-1/2 H M^-1/2 over the 2N degrees of freedom.
Eigen::SparseMatrix<double> sparse_dynamical_matrix(const Snapshot& s, const PairLaw& law);

// Appends the frequency of the eigenpair (l, e) of d and takes in its residual.
inline void append_mode(const Eigen::SparseMatrix<double>& d, double l, const Eigen::VectorXd& e,
                        PartialSpectrum& out) {
    out.omega.push_back(l >= 0 ? std::sqrt(l) : -std::sqrt(-l));
    out.max_residual = std::max(out.max_residual, (d * e - l * e).norm() / std::abs(l));
}

// The per_side eigenpairs of d nearest `shift` through Op ((d - shift I)^-1, Spectra's
// interface) to Spectra's relative tolerance; appends their frequencies and residuals to out.
// False when Spectra did not converge.
template <class Op>
bool collect_modes_near(Op& op, const Eigen::SparseMatrix<double>& d, double shift, long per_side,
                        double tolerance, PartialSpectrum& out) {
    const long n = d.rows();
    const long ncv = std::min<long>(n, std::max<long>(2 * per_side + 1, 20));
    Spectra::SymEigsShiftSolver<Op> eigs(op, per_side, ncv, shift);
    eigs.init();
    eigs.compute(Spectra::SortRule::LargestMagn, 1000, tolerance);
    out.iterations += static_cast<int>(eigs.num_iterations());
    const Eigen::VectorXd lam = eigs.eigenvalues();
    const Eigen::MatrixXd vec = eigs.eigenvectors();
    for (long q = 0; q < lam.size(); ++q)
        append_mode(d, lam(q), vec.col(q), out);
    return eigs.info() == Spectra::CompInfo::Successful;
}

// Sorts and merges out.omega (repeated modes once) and sets the gap around the target from the
// modes; lam_lo / lam_hi (the edges' eigenvalues, lam_lo unused when k = 0) stand in only where
// the modes show no gap.
void finish_partial_spectrum(PartialSpectrum& out, double omega_target, long k, double lam_lo,
                             double lam_hi);

} // namespace grains
