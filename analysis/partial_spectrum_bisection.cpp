// The earlier partial spectrum, kept as the reference the faster path is tested and timed against:
// both edges by ~50 inertia bisection steps, then Spectra (sparse LU) at each edge.
#include <chrono>
#include <stdexcept>

#include <Eigen/SparseCholesky>
#include <Spectra/MatOp/SparseSymShiftSolve.h>

#include "partial_spectrum_modes.hpp"

namespace grains {

PartialSpectrum partial_spectrum_by_bisection(const Snapshot& s, const PairLaw& law,
                                              double omega_target, int n_modes) {
    const auto t0 = std::chrono::steady_clock::now();
    const long n = 2 * static_cast<long>(s.size());
    if (n_modes < 1 || n_modes >= n)
        throw std::invalid_argument("partial_spectrum: n_modes must lie in [1, 2N)");
    const Eigen::SparseMatrix<double> d = sparse_dynamical_matrix(s, law);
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
    using Op = Spectra::SparseSymShiftSolve<double>;
    out.converged = true;
    if (k > 0) {
        Op op(d);
        out.converged = collect_modes_near(op, d, lam_lo, per_side, 1e-10, out) && out.converged;
    }
    Op op(d);
    out.converged = collect_modes_near(op, d, lam_hi, per_side, 1e-10, out) && out.converged;
    // Edges are the refined modes; the inertia values stand in only where none was found.
    finish_partial_spectrum(out, omega_target, k, lam_lo, lam_hi);
    out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

} // namespace grains
