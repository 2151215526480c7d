#include "shifted_ldlt.hpp"

#include <stdexcept>

namespace grains {

ShiftedLdlt::ShiftedLdlt(const Eigen::SparseMatrix<double>& d) : d_(d), eye_(d.rows(), d.cols()) {
    eye_.setIdentity();
    ldlt_.analyzePattern(d_ + eye_); // the pattern of every shift, even where D's diagonal is empty
}

long ShiftedLdlt::factorize(double x) {
    ldlt_.factorize(d_ - x * eye_);
    if (ldlt_.info() != Eigen::Success)
        throw std::runtime_error("partial_spectrum: LDL^T of D - x I failed (zero pivot)");
    shift_ = x;
    factored_ = true;
    return static_cast<long>((ldlt_.vectorD().array() < 0.0).count());
}

void ShiftedLdlt::set_shift(double x) {
    if (!factored_ || x != shift_)
        factorize(x);
}

void ShiftedLdlt::perform_op(const double* x_in, double* y_out) const {
    const long n = d_.rows();
    Eigen::Map<Eigen::VectorXd>(y_out, n) = ldlt_.solve(Eigen::Map<const Eigen::VectorXd>(x_in, n));
}

} // namespace grains
