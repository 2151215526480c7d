#include "partial_spectrum.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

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
    // Eigenvalues of d nearest the shift sigma (lambda = omega^2), appended to out.
    auto solve_near = [&](double sigma) {
        using Op = Spectra::SparseSymShiftSolve<double>;
        Op op(d);
        const long ncv = std::min<long>(n, std::max<long>(2 * n_modes + 1, 20));
        Spectra::SymEigsShiftSolver<Op> eigs(op, n_modes, ncv, sigma);
        eigs.init();
        eigs.compute(Spectra::SortRule::LargestMagn, 1000, 1e-12);
        if (eigs.info() != Spectra::CompInfo::Successful)
            throw std::runtime_error("partial_spectrum: Spectra did not converge");
        out.iterations += static_cast<int>(eigs.num_iterations());
        const Eigen::VectorXd lam = eigs.eigenvalues();
        const Eigen::MatrixXd vec = eigs.eigenvectors();
        double reach = 0.0;
        for (long k = 0; k < lam.size(); ++k) {
            const double l = lam(k);
            out.omega.push_back(l >= 0 ? std::sqrt(l) : -std::sqrt(-l));
            const Eigen::VectorXd e = vec.col(k);
            out.max_residual = std::max(out.max_residual, (d * e - l * e).norm() / std::abs(l));
            reach = std::max(reach, std::abs(l - sigma));
        }
        return reach; // no eigenvalue lies within reach of sigma that was not returned
    };
    const double s0 = omega_target * omega_target;
    const double reach = solve_near(s0);
    // Shift-invert returns the modes nearest in omega^2: in a wide gap they may all lie on one
    // side. Then shift past what is known until the other edge is found.
    auto has = [&](bool below) {
        for (double w : out.omega)
            if (below ? w < omega_target : w > omega_target)
                return true;
        return false;
    };
    double lo = s0 - reach, hi = s0 + reach;
    for (int it = 0; it < 20 && !has(true) && lo > 0.0; ++it)
        lo -= solve_near(lo);
    for (int it = 0; it < 20 && !has(false); ++it)
        hi += solve_near(hi);
    std::sort(out.omega.begin(), out.omega.end());
    out.omega.erase(std::unique(out.omega.begin(), out.omega.end(),
                                [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::abs(b); }),
                    out.omega.end());
    out.converged = true;
    out.gap_at_target = gap_containing(out.omega, omega_target);
    out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

} // namespace grains
