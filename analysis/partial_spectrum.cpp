#include "partial_spectrum.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <vector>

#include <Spectra/SymEigsSolver.h>

#include "partial_spectrum_modes.hpp"
#include "shifted_ldlt.hpp"

namespace grains {
namespace {

// Lanczos accuracy for the first look at the edges: the far edge's bound then lands some hundred
// modes out at N = 1e5, which two inertia counts close in on; a tighter one costs more solves
// than the factorisations it saves.
constexpr double kBoundTolerance = 1e-2;
// At most this many modes between a shift and an edge are resolved by one Lanczos solve there;
// with more, inertia counts move the shift in first, aiming at kAim.
constexpr long kMaxBetween = 24;
constexpr long kAim = 12;
constexpr double kEdgeOffset = 1e-7;
// Spectra's tolerance for the modes: tight enough that repeated modes come out equal to 1e-12
// and merge, which costs a few Lanczos steps against the factorisations.
constexpr double kModeTolerance = 1e-12;

// Which edge: the largest eigenvalue below sigma, or the smallest at or above it.
enum class Side { below, above };

// An edge's eigenvalue, and the eigenpairs of D found on the way (when Lanczos found them):
// every mode of D within reach of the edge is among them.
struct Edge {
    double lam = 0.0;
    Eigen::ArrayXd modes_lam;
    Eigen::MatrixXd modes_vec;
    double reach = 0.0;

    // Appends the per_side modes nearest the edge when they all lie within reach.
    bool append_nearest(const Eigen::SparseMatrix<double>& d, long per_side,
                        PartialSpectrum& out) const {
        if (modes_lam.size() < per_side)
            return false;
        std::vector<long> order(static_cast<std::size_t>(modes_lam.size()));
        std::iota(order.begin(), order.end(), 0L);
        const auto dist = [&](long q) { return std::abs(modes_lam(q) - lam); };
        std::stable_sort(order.begin(), order.end(),
                         [&](long a, long b) { return dist(a) < dist(b); });
        if (!(dist(order[static_cast<std::size_t>(per_side - 1)]) < reach))
            return false;
        for (long q = 0; q < per_side; ++q) {
            const long c = order[static_cast<std::size_t>(q)];
            append_mode(d, modes_lam(c), modes_vec.col(c), out);
        }
        return true;
    }
};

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

    // The edge, from an outer bound when there is one.
    Edge edge(Side side, std::optional<double> bound) {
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
        // Too many modes between outer and the edge: move outer in. Near an edge their count
        // falls about linearly (a band edge in 2D is a step in the density of states), so two
        // counts aim the next shift at kAim modes from the edge; the first step is a fraction of
        // the bound's own accuracy, and an aim outside the bracket halves it instead.
        double prev_x = outer;
        long prev_m = 0;
        for (int it = 0; m > kMaxBetween && it < 60; ++it) {
            double x = prev_m > m ? outer + (outer - prev_x) * static_cast<double>(m - kAim) /
                                                static_cast<double>(prev_m - m)
                                  : outer + 0.1 * kBoundTolerance * (sigma_ - outer);
            if (!((x - outer) * (inner - x) > 0.0))
                x = 0.5 * (outer + inner);
            const long mm = between(side, x);
            if (mm > 0) {
                prev_x = outer;
                prev_m = m;
                outer = x;
                m = mm;
            } else {
                inner = x;
            }
        }
        if (m <= kMaxBetween)
            if (std::optional<Edge> e = resolve(side, outer, m))
                return *e;
        // Lanczos missed a mode between outer and the edge (it cannot tell repeated ones apart
        // everywhere): bisect on inertia alone, as the reference does; Spectra refines.
        for (int it = 0; it < 60 && std::abs(outer - inner) > 1e-7 * std::abs(outer); ++it) {
            const double mid = 0.5 * (outer + inner);
            (between(side, mid) > 0 ? outer : inner) = mid;
        }
        Edge e;
        e.lam = 0.5 * (outer + inner);
        return e;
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
    std::optional<Edge> resolve(Side side, double outer, long m) {
        if (op_.shift() != outer)
            op_.factorize(outer);
        const long n = op_.rows();
        Spectra::SymEigsSolver<ShiftedLdlt> eigs(op_, m,
                                                 std::min<long>(n, std::max<long>(2 * m + 1, 20)));
        eigs.init();
        eigs.compute(side == Side::below ? Spectra::SortRule::LargestAlge
                                         : Spectra::SortRule::SmallestAlge,
                     1000, kModeTolerance);
        iterations += static_cast<int>(eigs.num_iterations());
        const Eigen::VectorXd theta = eigs.eigenvalues();
        if (theta.size() != m)
            return std::nullopt;
        Edge e;
        e.modes_lam = outer + theta.array().inverse();
        if (side == Side::below ? (e.modes_lam >= sigma_).any() : (e.modes_lam < sigma_).any())
            return std::nullopt;
        e.lam = side == Side::below ? e.modes_lam.maxCoeff() : e.modes_lam.minCoeff();
        e.modes_vec = eigs.eigenvectors();
        // Nothing unfound lies between outer and sigma: the next unfound modes are past outer or
        // across the gap.
        e.reach = std::min(std::abs(e.lam - outer), std::abs(e.lam - sigma_));
        return e;
    }
};

} // namespace

PartialSpectrum partial_spectrum(const Snapshot& s, const PairLaw& law, double omega_target,
                                 int n_modes, LdltBackend backend) {
    const auto t0 = std::chrono::steady_clock::now();
    const long n = 2 * static_cast<long>(s.size());
    if (n_modes < 1 || n_modes >= n)
        throw std::invalid_argument("partial_spectrum: n_modes must lie in [1, 2N)");
    const Eigen::SparseMatrix<double> d = sparse_dynamical_matrix(s, law);
    const double sigma = omega_target * omega_target;
    ShiftedLdlt op(d, backend);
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
        const Edge edge = search.edge(side, bound);
        const double lam = edge.lam;
        if (edge.append_nearest(d, per_side, out))
            return lam;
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
