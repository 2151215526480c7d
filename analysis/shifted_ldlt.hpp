#pragma once
// Sparse LDL^T of D - x I for a symmetric D, refactored at each shift x on one symbolic analysis
// (ordering and pattern computed once per matrix). It reports the inertia (Sylvester: as many
// negative pivots as eigenvalues of D below x) and applies (D - x I)^-1 as a Spectra operator.
// MUMPS (multifrontal, with pivoting) does the work from 50000 rows when the build has it,
// Eigen's simplicial LDL^T otherwise (as fast below, and it spares starting MPI).
#include <memory>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace grains {

enum class LdltBackend { automatic, eigen, mumps };
bool mumps_built(); // whether LdltBackend::mumps is there

class ShiftedLdlt {
  public:
    using Scalar = double; // what Spectra's operators declare

    explicit ShiftedLdlt(const Eigen::SparseMatrix<double>& d,
                         LdltBackend backend = LdltBackend::automatic);
    ~ShiftedLdlt();
    ShiftedLdlt(const ShiftedLdlt&) = delete;
    ShiftedLdlt& operator=(const ShiftedLdlt&) = delete;

    // Factorises D - x I; returns the number of eigenvalues of D below x.
    long factorize(double x);
    double shift() const { return shift_; }

    // Spectra's operator interface: y = (D - shift I)^-1 x. set_shift refactorises when needed.
    Eigen::Index rows() const { return d_.rows(); }
    Eigen::Index cols() const { return d_.cols(); }
    void set_shift(double x);
    void perform_op(const double* x_in, double* y_out) const;

  private:
    struct Mumps; // defined only in builds with MUMPS
    const Eigen::SparseMatrix<double>& d_;
    Eigen::SparseMatrix<double> eye_;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt_;
    std::unique_ptr<Mumps> mumps_;
    double shift_ = 0.0;
    bool factored_ = false;
};

} // namespace grains
