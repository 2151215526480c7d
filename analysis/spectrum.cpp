#include "spectrum.hpp"

#include <chrono>
#include <cmath>

#include <Eigen/SparseCholesky>

#include "dense_eigensolver.hpp"
#include "hessian.hpp"

namespace grains {

long count_unstable_modes(const Snapshot& s, const PairLaw& law, double rel_tol) {
    const Eigen::SparseMatrix<double> h = sparse_hessian(s, law);
    double scale = 0.0; // largest diagonal entry: the stiffness scale of H
    for (long k = 0; k < h.outerSize(); ++k)
        scale = std::max(scale, std::abs(h.coeff(k, k)));
    Eigen::SparseMatrix<double> eye(h.rows(), h.cols());
    eye.setIdentity();
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(h + rel_tol * scale * eye);
    return static_cast<long>((ldlt.vectorD().array() < 0.0).count());
}

namespace {

// Largest ||H v - l M v|| / ||l M v|| over the non-zero modes, v = M^-1/2 e, all modes at once
// (one sparse-times-dense product; the sparse H costs O(contacts) per mode).
double eigen_residual(const Eigen::SparseMatrix<double>& h, const Eigen::VectorXd& minv_sqrt,
                      const SymmetricEigen& es, double zero_tol) {
    const Eigen::MatrixXd v = minv_sqrt.asDiagonal() * es.vectors;
    const Eigen::VectorXd m = minv_sqrt.cwiseProduct(minv_sqrt).cwiseInverse();
    Eigen::MatrixXd r = h * v;
    r -= m.asDiagonal() * v * es.values.asDiagonal();
    double worst = 0.0;
    for (long k = 0; k < es.values.size(); ++k) {
        const double l = es.values(k);
        if (std::abs(l) > zero_tol)
            worst =
                std::max(worst, r.col(k).norm() / (std::abs(l) * m.cwiseProduct(v.col(k)).norm()));
    }
    return worst;
}

// Without eigenvectors, what eigenvalues alone must satisfy: sum l = tr D and sum l^2 = ||D||_F^2
// (D's invariants, taken before the solve), the larger relative misfit of the two.
double invariant_residual(const Eigen::VectorXd& lambda, double trace, double frobenius2) {
    const double trace_err =
        std::abs(lambda.sum() - trace) / std::max(lambda.cwiseAbs().sum(), 1e-300);
    const double frob_err =
        std::abs(lambda.squaredNorm() - frobenius2) / std::max(frobenius2, 1e-300);
    return std::max(trace_err, frob_err);
}

} // namespace

Spectrum dense_spectrum(const Snapshot& s, const PairLaw& law, bool keep_vectors) {
    const auto t0 = std::chrono::steady_clock::now();
    const long n = 2 * static_cast<long>(s.size());
    Eigen::VectorXd minv_sqrt(n);
    for (long i = 0; i < n; ++i)
        minv_sqrt(i) = 1.0 / std::sqrt(s.mass[static_cast<std::size_t>(i / 2)]);
    // D = M^-1/2 H M^-1/2, scaled in place: one dense n x n matrix, handed to the solver.
    Eigen::MatrixXd d = dense_hessian(s, law);
    d.array().colwise() *= minv_sqrt.array();
    d.array().rowwise() *= minv_sqrt.transpose().array();
    const double trace = d.trace(), frobenius2 = d.squaredNorm();
    SymmetricEigen es = symmetric_eigen(std::move(d), keep_vectors);
    Spectrum sp;
    const Eigen::VectorXd& ev = es.values;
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
    if (keep_vectors) {
        sp.max_residual = eigen_residual(sparse_hessian(s, law), minv_sqrt, es, sp.zero_tol);
        sp.vectors = std::move(es.vectors);
    } else {
        sp.max_residual = invariant_residual(ev, trace, frobenius2);
        sp.residual_kind = "trace and norm";
    }
    sp.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return sp;
}

} // namespace grains
