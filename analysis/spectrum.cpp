#include "spectrum.hpp"

#include <chrono>
#include <cmath>

#include <Eigen/SparseCholesky>

#include "hessian.hpp"

namespace grains {

long count_unstable_modes(const Snapshot& s, const LinearSpring& law, double rel_tol) {
    const Eigen::SparseMatrix<double> h = sparse_hessian(s, law);
    double scale = 0.0; // largest diagonal entry: the stiffness scale of H
    for (long k = 0; k < h.outerSize(); ++k)
        scale = std::max(scale, std::abs(h.coeff(k, k)));
    Eigen::SparseMatrix<double> eye(h.rows(), h.cols());
    eye.setIdentity();
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(h + rel_tol * scale * eye);
    return static_cast<long>((ldlt.vectorD().array() < 0.0).count());
}

Spectrum dense_spectrum(const Snapshot& s, const LinearSpring& law, bool keep_vectors) {
    const auto t0 = std::chrono::steady_clock::now();
    const long n = 2 * static_cast<long>(s.size());
    const Eigen::MatrixXd h = dense_hessian(s, law);
    Eigen::VectorXd minv_sqrt(n);
    for (long i = 0; i < n; ++i)
        minv_sqrt(i) = 1.0 / std::sqrt(s.mass[static_cast<std::size_t>(i / 2)]);
    const Eigen::MatrixXd d = minv_sqrt.asDiagonal() * h * minv_sqrt.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(d);
    Spectrum sp;
    const Eigen::VectorXd& ev = es.eigenvalues();
    const double lmax = std::max(std::abs(ev(0)), std::abs(ev(n - 1)));
    sp.zero_tol = kZeroModeTol * lmax;
    for (long k = 0; k < n; ++k) {
        const double l = ev(k);
        sp.lambda.push_back(l);
        sp.omega.push_back(l >= 0 ? std::sqrt(l) : -std::sqrt(-l));
        if (std::abs(l) <= sp.zero_tol)
            ++sp.n_zero;
        else if (l < 0)
            ++sp.n_negative;
    }
    // Residuals in the original problem H v = lambda M v with v = M^-1/2 e, all modes at once
    // (one matrix product): ||H v - l M v|| / ||l M v||.
    const Eigen::MatrixXd v = minv_sqrt.asDiagonal() * es.eigenvectors();
    const Eigen::VectorXd m = minv_sqrt.cwiseProduct(minv_sqrt).cwiseInverse();
    Eigen::MatrixXd r = h * v;
    r -= m.asDiagonal() * v * ev.asDiagonal();
    for (long k = 0; k < n; ++k)
        if (std::abs(ev(k)) > sp.zero_tol)
            sp.max_residual =
                std::max(sp.max_residual,
                         r.col(k).norm() / (std::abs(ev(k)) * m.cwiseProduct(v.col(k)).norm()));
    if (keep_vectors)
        sp.vectors = es.eigenvectors();
    sp.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return sp;
}

} // namespace grains
