#include "partial_spectrum_modes.hpp"

#include "band_gap.hpp"
#include "hessian.hpp"

namespace grains {

Eigen::SparseMatrix<double> sparse_dynamical_matrix(const Snapshot& s, const PairLaw& law) {
    const long n = 2 * static_cast<long>(s.size());
    const Eigen::SparseMatrix<double> h = sparse_hessian(s, law);
    Eigen::VectorXd w(n);
    for (long i = 0; i < n; ++i)
        w(i) = 1.0 / std::sqrt(s.mass[static_cast<std::size_t>(i / 2)]);
    return w.asDiagonal() * h * w.asDiagonal();
}

void finish_partial_spectrum(PartialSpectrum& out, double omega_target, long k, double lam_lo,
                             double lam_hi) {
    std::sort(out.omega.begin(), out.omega.end());
    out.omega.erase(
        std::unique(out.omega.begin(), out.omega.end(),
                    [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::abs(b); }),
        out.omega.end());
    out.gap_at_target = gap_containing(out.omega, omega_target);
    if (out.gap_at_target.width() == 0.0) {
        out.gap_at_target.low = k > 0 ? std::sqrt(std::max(0.0, lam_lo)) : 0.0;
        out.gap_at_target.high = std::sqrt(lam_hi);
    }
    out.modes_below_target = k;
}

} // namespace grains
