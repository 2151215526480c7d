#include "hessian.hpp"

#include <vector>

namespace grains {

Eigen::MatrixXd dense_hessian(const Snapshot& s, const PairLaw& law) {
    const long n = 2 * static_cast<long>(s.size());
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, n);
    assemble_hessian(s, law, [&](long r, long c, double v) { h(r, c) += v; });
    return h;
}

Eigen::SparseMatrix<double> sparse_hessian(const Snapshot& s, const PairLaw& law) {
    const long n = 2 * static_cast<long>(s.size());
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<std::size_t>(n) * 14);
    assemble_hessian(s, law, [&](long r, long c, double v) { t.emplace_back(r, c, v); });
    Eigen::SparseMatrix<double> h(n, n);
    h.setFromTriplets(t.begin(), t.end()); // sums duplicates
    return h;
}

} // namespace grains
