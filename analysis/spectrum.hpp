#pragma once
// Normal modes of the mass-weighted dynamical matrix M^-1/2 H M^-1/2 (paper
// Methods): sorted frequencies omega_k = sqrt(lambda_k), unit eigenvectors (lambda^k . lambda^k
// = 1), the largest eigen-residual and the wall time of the solve. A negative eigenvalue is kept
// as a negative omega (omega = -sqrt(-lambda)) so instability is visible, never hidden.
#include <Eigen/Dense>
#include <vector>

#include "model/pair_law.hpp"
#include "model/snapshot.hpp"

namespace grains {

struct Spectrum {
    std::vector<double> lambda; // ascending eigenvalues of the dynamical matrix
    std::vector<double> omega;  // signed square roots
    Eigen::MatrixXd vectors;    // columns: unit eigenvectors of M^-1/2 H M^-1/2 (if kept)
    // With vectors: max_k ||H v - lambda M v|| / ||lambda M v||, v = M^-1/2 e. Eigenvalues only:
    // the relative misfit of sum lambda = tr D and sum lambda^2 = ||D||_F^2.
    double max_residual = 0.0;
    const char* residual_kind = "eigen-residual"; // or "trace and norm" (eigenvalues only)
    double wall_seconds = 0.0;
    int n_zero = 0;     // |lambda| below the zero tolerance
    int n_negative = 0; // lambda below minus the tolerance: mechanically unstable
    double zero_tol = 0.0;
    bool stable() const { return n_negative == 0; }
};

// Dense solver (LAPACK dsyevd through OpenBLAS, or Eigen's when the build has no LAPACK), for up
// to a few thousand grains. Eigenvectors are computed only when kept: eigenvalues alone are
// several times faster.
Spectrum dense_spectrum(const Snapshot& s, const PairLaw& law, bool keep_vectors = false);

// Number of eigenvalues of the dynamical matrix below -rel_tol * lambda_scale, by the inertia of
// a sparse LDL^T of H + tol I (Sylvester: M^-1/2 H M^-1/2 has the inertia of H). For any N.
long count_unstable_modes(const Snapshot& s, const PairLaw& law, double rel_tol = 1e-9);

// Relative tolerance on |lambda| / lambda_max below which a mode counts as zero.
inline constexpr double kZeroModeTol = 1e-9;

} // namespace grains
