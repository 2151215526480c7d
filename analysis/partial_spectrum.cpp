#include "partial_spectrum.hpp"

#include <chrono>
#include <optional>
#include <stdexcept>

#include <Spectra/SymEigsSolver.h>

#include "partial_spectrum_modes.hpp"
#include "shifted_ldlt.hpp"

namespace grains {
namespace {

// Lanczos accuracy for the first look at the edges: enough to land a few modes past each edge.
constexpr double kBoundTolerance = 1e-3;
// At most this many modes between a shift and an edge are resolved by one Lanczos solve there;
// more, and the bracket is halved by inertia first.
constexpr long kMaxBetween = 24;
constexpr double kEdgeOffset = 1e-7;
// Spectra's tolerance for the modes: tight enough that repeated modes come out equal to 1e-12
// and merge, which costs a few Lanczos steps against the factorisations.
constexpr double kModeTolerance = 1e-12;

// Which edge: the largest eigenvalue below sigma, or the smallest at or above it.
enum class Side { below, above };

// One factorisation per shift; eigenvalues are those of the dynamical matrix D.
class EdgeSearch {
  public:
    EdgeSearch(ShiftedLdlt& op, double sigma, long k) : op_(op), sigma_(sigma), k_(k) {}
    int iterations = 0;

    // How far off an edge a shift-and-invert for its modes sits: far enough that D - x I is well
    // conditioned (the reference's bisection ends this close), near enough for the same modes.
    double edge_offset(double lam) const { return kEdgeOffset * std::max(sigma_, std::abs(lam)); }

    // Outer bounds on both edges from one Lanczos solve on (D - sigma I)^-1 (factored at sigma):
    // its extreme Ritz values lie inside its spectrum, so sigma + 1/theta is at or below the
    // edge under sigma and at or above the edge over it. Empty where Lanczos did not converge.
    std::pair<std::optional<double>, std::optional<double>> outer_bounds() {
        const long n = op_.rows();
        Spectra::SymEigsSolver<ShiftedLdlt> eigs(op_, k_ > 0 ? 2 : 1, std::min<long>(n, 20));
        eigs.init();
        eigs.compute(k_ > 0 ? Spectra::SortRule::BothEnds : Spectra::SortRule::LargestAlge, 1000,
                     kBoundTolerance);
        iterations += static_cast<int>(eigs.num_iterations());
        std::optional<double> below, above;
        for (double theta : eigs.eigenvalues()) {
            // A hair further out, so rounding cannot put the bound inside the gap, and a
            // factorisation there is as well conditioned as one a hair off the edge.
            const double x = sigma_ + 1.0 / theta;
            const double off = edge_offset(x);
            (theta < 0 ? below : above) = theta < 0 ? x - off : x + off;
        }
        return {below, above};
    }

    // The edge's eigenvalue, from an outer bound when there is one.
    double edge(Side side, std::optional<double> bound) {
        double inner = sigma_; // no eigenvalue between sigma and inner
        double outer = bound                 ? *bound
                       : side == Side::below ? -1e-12 * sigma_ - 1e-300
                                             : 2 * sigma_ + 1;
        long m = between(side, outer);
        for (int it = 0; m == 0 && it < 60; ++it) { // the bound fell inside the gap: widen
            inner = outer;
            outer = sigma_ + 2 * (outer - sigma_);
            m = between(side, outer);
        }
        if (m == 0)
            throw std::runtime_error("partial_spectrum: no mode found on one side of the target");
        for (int it = 0; m > kMaxBetween && it < 60; ++it) {
            const double mid = 0.5 * (outer + inner);
            const long mm = between(side, mid);
            (mm > 0 ? outer : inner) = mid;
            if (mm > 0)
                m = mm;
        }
        if (m <= kMaxBetween)
            if (const std::optional<double> e = resolve(side, outer, m))
                return *e;
        // Lanczos missed a mode between outer and the edge (it cannot tell repeated ones apart
        // everywhere): bisect on inertia alone, as the reference does; Spectra refines.
        for (int it = 0; it < 60 && std::abs(outer - inner) > 1e-7 * std::abs(outer); ++it) {
            const double mid = 0.5 * (outer + inner);
            (between(side, mid) > 0 ? outer : inner) = mid;
        }
        return 0.5 * (outer + inner);
    }

  private:
    ShiftedLdlt& op_;
    double sigma_;
    long k_;

    // Eigenvalues between x and sigma on the side's part of the spectrum.
    long between(Side side, double x) {
        const long c = op_.factorize(x);
        return side == Side::below ? k_ - c : c - k_;
    }

    // The m eigenvalues between outer and sigma are the m largest (below) or most negative
    // (above) of (D - outer I)^-1; the edge is the one nearest sigma, when all m are found there.
    std::optional<double> resolve(Side side, double outer, long m) {
        if (op_.shift() != outer)
            op_.factorize(outer);
        const long n = op_.rows();
        Spectra::SymEigsSolver<ShiftedLdlt> eigs(op_, m,
                                                 std::min<long>(n, std::max<long>(2 * m + 1, 20)));
        eigs.init();
        eigs.compute(side == Side::below ? Spectra::SortRule::LargestAlge
                                         : Spectra::SortRule::SmallestAlge,
                     1000, 1e-10);
        iterations += static_cast<int>(eigs.num_iterations());
        const Eigen::VectorXd theta = eigs.eigenvalues();
        if (theta.size() != m)
            return std::nullopt;
        const Eigen::ArrayXd lam = outer + theta.array().inverse();
        if (side == Side::below ? (lam >= sigma_).any() : (lam < sigma_).any())
            return std::nullopt;
        return side == Side::below ? lam.maxCoeff() : lam.minCoeff();
    }
};

} // namespace

PartialSpectrum partial_spectrum(const Snapshot& s, const LinearSpring& law, double omega_target,
                                 int n_modes) {
    const auto t0 = std::chrono::steady_clock::now();
    const long n = 2 * static_cast<long>(s.size());
    if (n_modes < 1 || n_modes >= n)
        throw std::invalid_argument("partial_spectrum: n_modes must lie in [1, 2N)");
    const Eigen::SparseMatrix<double> d = sparse_dynamical_matrix(s, law);
    const double sigma = omega_target * omega_target;
    ShiftedLdlt op(d);
    const long k = op.factorize(sigma);
    if (k == n) // every mode below the target: no edge above it to find
        return partial_spectrum_by_bisection(s, law, omega_target, n_modes);
    PartialSpectrum out;
    EdgeSearch search(op, sigma, k);
    const auto [below, above] = search.outer_bounds();
    // The modes nearest each edge, as the reference takes them: shift-and-invert a hair off the
    // edge, on the factorisation the search ended on when that is about as close already.
    const long per_side = std::max(1, n_modes / 2);
    out.converged = true;
    auto modes_at_edge = [&](Side side, std::optional<double> bound) {
        const double lam = search.edge(side, bound);
        const double offset = search.edge_offset(lam);
        const double shift = std::abs(op.shift() - lam) <= 2 * offset ? op.shift()
                             : side == Side::below                    ? lam + offset
                                                                      : lam - offset;
        out.converged =
            collect_modes_near(op, d, shift, per_side, kModeTolerance, out) && out.converged;
        return lam;
    };
    const double lam_lo = k > 0 ? modes_at_edge(Side::below, below) : 0.0;
    const double lam_hi = modes_at_edge(Side::above, above);
    out.iterations += search.iterations;
    finish_partial_spectrum(out, omega_target, k, lam_lo, lam_hi);
    out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

} // namespace grains
