#include "dense_eigensolver.hpp"

#include <algorithm>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#ifdef GRAINS_HAVE_LAPACK
#define LAPACK_COMPLEX_CPP // LAPACKE's complex types as std::complex, not C99 complex.h
#include "blas_threads.hpp"
#include <lapacke.h>
#endif

namespace grains {

SymmetricEigen symmetric_eigen_reference(const Eigen::MatrixXd& a, bool want_vectors) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(a, want_vectors ? Eigen::ComputeEigenvectors
                                                                      : Eigen::EigenvaluesOnly);
    if (es.info() != Eigen::Success)
        throw std::runtime_error("dense eigensolver: Eigen's solver did not converge");
    SymmetricEigen out;
    out.values = es.eigenvalues();
    if (want_vectors)
        out.vectors = es.eigenvectors();
    return out;
}

#ifdef GRAINS_HAVE_LAPACK

SymmetricEigen symmetric_eigen(Eigen::MatrixXd a, bool want_vectors) {
    if (a.rows() != a.cols())
        throw std::invalid_argument("dense eigensolver: the matrix is not square");
    // OpenBLAS's thread count set by the matrix's size alone, whatever grains' --threads (or
    // the OPENBLAS_NUM_THREADS environment) says: the split of every BLAS call, hence every
    // bit of the result, is fixed too.
    const BlasThreads lease(dense_eigen_blas_threads(static_cast<std::size_t>(a.rows())));
    const lapack_int n = static_cast<lapack_int>(a.rows());
    SymmetricEigen out;
    out.values.resize(n);
    if (n == 0)
        return out;
    // Column-major like Eigen's default; divide and conquer (dsyevd), as numpy's eigh uses.
    const lapack_int info = LAPACKE_dsyevd(LAPACK_COL_MAJOR, want_vectors ? 'V' : 'N', 'L', n,
                                           a.data(), n, out.values.data());
    if (info != 0)
        throw std::runtime_error(
            "dense eigensolver: LAPACK dsyevd failed (info = " + std::to_string(info) + ")");
    if (want_vectors)
        out.vectors = std::move(a);
    return out;
}

bool symmetric_eigen_uses_lapack() {
    return true;
}

#else

SymmetricEigen symmetric_eigen(Eigen::MatrixXd a, bool want_vectors) {
    return symmetric_eigen_reference(a, want_vectors);
}

bool symmetric_eigen_uses_lapack() {
    return false;
}

#endif

} // namespace grains
