#pragma once
// Eigenvalues (and, when asked, eigenvectors) of a dense symmetric matrix: LAPACK's dsyevd from
// OpenBLAS when the build found it, Eigen's SelfAdjointEigenSolver otherwise.
#include <Eigen/Dense>

namespace grains {

struct SymmetricEigen {
    Eigen::VectorXd values;  // ascending
    Eigen::MatrixXd vectors; // orthonormal columns, in the order of values; empty unless asked
};

// Reads only the lower triangle. Takes the matrix by value: LAPACK overwrites it in place, so a
// caller that is done with it moves it in and no copy is made.
SymmetricEigen symmetric_eigen(Eigen::MatrixXd a, bool want_vectors);

// Eigen's own solver, whatever the build: the reference the LAPACK path is tested against.
SymmetricEigen symmetric_eigen_reference(const Eigen::MatrixXd& a, bool want_vectors);

// True when symmetric_eigen goes through LAPACK.
bool symmetric_eigen_uses_lapack();

} // namespace grains
