#include "partial_spectrum.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <Eigen/SparseCholesky>
#include <Spectra/MatOp/SparseSymShiftSolve.h>
#include <Spectra/SymEigsShiftSolver.h>

#include "hessian.hpp"

namespace grains {

PartialSpectrum partial_spectrum(const Snapshot& s, const LinearSpring& law, double omega_target,
                                 int n_modes) {
    const auto t0 = std::chrono::steady_clock::now();
    const long n = 2 * static_cast<long>(s.size());
    if (n_modes < 1 || n_modes >= n)
        throw std::invalid_argument("partial_spectrum: n_modes must lie in [1, 2N)");
    Eigen::SparseMatrix<double> h = sparse_hessian(s, law);
    Eigen::VectorXd w(n);
    for (long i = 0; i < n; ++i)
        w(i) = 1.0 / std::sqrt(s.mass[static_cast<std::size_t>(i / 2)]);
    const Eigen::SparseMatrix<double> d = w.asDiagonal() * h * w.asDiagonal();
    PartialSpectrum out;
    const double sigma = omega_target * omega_target;
    // Band edges by inertia: the LDL^T factorisation of D - x I has as many negative pivots as D
    // has eigenvalues below x (Sylvester), so bisection on x brackets the modes just below and
    // just above the target, however dense the bands beyond them are.
    Eigen::SparseMatrix<double> eye(n, n);
    eye.setIdentity();
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
    ldlt.analyzePattern(d);
    auto count_below = [&](double x) {
        ldlt.factorize(d - x * eye);
        const Eigen::VectorXd piv = ldlt.vectorD();
        return static_cast<long>((piv.array() < 0.0).count());
    };
    const long k = count_below(sigma);
    auto bisect = [&](double lo, double hi,
                      long target_count) { // smallest x with count(x) > target
        for (int it = 0; it < 60 && hi - lo > 1e-7 * hi; ++it) { // Spectra refines
            const double mid = 0.5 * (lo + hi);
            (count_below(mid) > target_count ? hi : lo) = mid;
        }
        return 0.5 * (lo + hi);
    };
    double lam_lo = k > 0 ? bisect(-1e-12 * sigma - 1e-300, sigma, k - 1) : 0.0;
    double top = 2.0 * sigma + 1.0;
    while (count_below(top) == k && top < 1e12)
        top *= 2.0;
    double lam_hi = bisect(sigma, top, k);
    // Refine each edge with Spectra shift-and-invert right at it (converges in a few steps), and
    // take the modes nearest the target from there as well.
    const long per_side = std::max(1, n_modes / 2);
    auto solve_near = [&](double shift) {
        using Op = Spectra::SparseSymShiftSolve<double>;
        Op op(d);
        const long ncv = std::min<long>(n, std::max<long>(2 * per_side + 1, 20));
        Spectra::SymEigsShiftSolver<Op> eigs(op, per_side, ncv, shift);
        eigs.init();
        eigs.compute(Spectra::SortRule::LargestMagn, 1000, 1e-10);
        out.iterations += static_cast<int>(eigs.num_iterations());
        const Eigen::VectorXd lam = eigs.eigenvalues();
        const Eigen::MatrixXd vec = eigs.eigenvectors();
        for (long q = 0; q < lam.size(); ++q) {
            const double l = lam(q);
            out.omega.push_back(l >= 0 ? std::sqrt(l) : -std::sqrt(-l));
            const Eigen::VectorXd e = vec.col(q);
            out.max_residual = std::max(out.max_residual, (d * e - l * e).norm() / std::abs(l));
        }
        return eigs.info() == Spectra::CompInfo::Successful;
    };
    out.converged = true;
    if (k > 0)
        out.converged = solve_near(lam_lo) && out.converged;
    out.converged = solve_near(lam_hi) && out.converged;
    std::sort(out.omega.begin(), out.omega.end());
    out.omega.erase(
        std::unique(out.omega.begin(), out.omega.end(),
                    [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::abs(b); }),
        out.omega.end());
    out.gap_at_target = gap_containing(out.omega, omega_target);
    // Edges are the refined modes; the inertia values stand in only where none was found.
    if (out.gap_at_target.width() == 0.0) {
        out.gap_at_target.low = k > 0 ? std::sqrt(std::max(0.0, lam_lo)) : 0.0;
        out.gap_at_target.high = std::sqrt(lam_hi);
    }
    out.modes_below_target = k;
    out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

} // namespace grains
