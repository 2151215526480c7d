#include "shifted_ldlt.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#ifdef GRAINS_HAVE_MUMPS
#include <algorithm>
#include <cstdlib>
#include <mutex>

#include <dmumps_c.h>

#include "blas_threads.hpp"
// The C API only: without these, mpi.h from C++ also pulls in the deprecated C++ bindings.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

// MUMPS's dense kernels run on one OpenBLAS thread (when OpenBLAS is the BLAS): the same factors
// for any machine and thread count, and no BLAS threads competing with the caller's.
#endif

namespace grains {

namespace {
// From here MUMPS's factorisations are several times faster than Eigen's (at 2e5 rows 1.2-1.6 s
// against 5.2 s); below, Eigen's are as fast and spare starting MPI (~0.5 s).
[[maybe_unused]] constexpr long kMumpsFromRows = 50000;
} // namespace

bool mumps_built() {
#ifdef GRAINS_HAVE_MUMPS
    return true;
#else
    return false;
#endif
}

#ifdef GRAINS_HAVE_MUMPS
namespace {

// One MUMPS instance at a time in the process: partial spectra on several threads take turns, so
// MPI sees serialised calls.
std::mutex mumps_turn;

// MUMPS needs MPI started; a process that did not start it gets it here, ended at exit.
void ensure_mpi() {
    int started = 0;
    MPI_Initialized(&started);
    if (started)
        return;
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
    std::atexit([] {
        int ended = 0;
        MPI_Finalized(&ended);
        if (!ended)
            MPI_Finalize();
    });
}

} // namespace

// MUMPS on this process alone (MPI_COMM_SELF): symmetric indefinite (SYM = 2) with pivoting, the
// lower triangle of D + I's pattern in coordinates, analysed once; values refilled at each shift.
struct ShiftedLdlt::Mumps {
    std::unique_lock<std::mutex> turn{mumps_turn}; // first in, last out: held while MUMPS lives
    BlasThreads blas{1}; // MUMPS's dense fronts on one BLAS thread, while it lives
    DMUMPS_STRUC_C id{};
    std::vector<MUMPS_INT> irn, jcn;
    std::vector<double> a, rhs;

    explicit Mumps(const Eigen::SparseMatrix<double>& pattern) {
        ensure_mpi();
        id.comm_fortran = static_cast<MUMPS_INT>(MPI_Comm_c2f(MPI_COMM_SELF));
        id.par = 1;
        id.sym = 2;
        run(-1, "start");
        id.icntl[0] = id.icntl[1] = id.icntl[2] = -1; // no output
        id.icntl[3] = 0;
        id.icntl[5] = 0;  // ICNTL(6): no value-based column permutation: the analysis is structural
        id.icntl[7] = 0;  // ICNTL(8): no scaling (it would come from the analysis's values)
        id.icntl[12] = 1; // ICNTL(13): no ScaLAPACK on the root front, so INFOG(12) is the inertia
        id.icntl[13] = 50; // ICNTL(14): room for the extra fill of pivoting
        for (int c = 0; c < pattern.outerSize(); ++c)
            for (Eigen::SparseMatrix<double>::InnerIterator it(pattern, c); it; ++it)
                if (it.row() >= c) {
                    irn.push_back(static_cast<MUMPS_INT>(it.row() + 1));
                    jcn.push_back(static_cast<MUMPS_INT>(c + 1));
                }
        a.assign(irn.size(), 0.0);
        rhs.assign(static_cast<std::size_t>(pattern.rows()), 0.0);
        id.n = static_cast<MUMPS_INT>(pattern.rows());
        id.nnz = static_cast<MUMPS_INT8>(irn.size());
        id.irn = irn.data();
        id.jcn = jcn.data();
        id.a = a.data();
        run(1, "analysis");
    }
    ~Mumps() {
        id.job = -2;
        dmumps_c(&id);
    }

    void run(int job, const char* what) {
        id.job = job;
        dmumps_c(&id);
        if (id.infog[0] < 0)
            throw std::runtime_error(std::string("partial_spectrum: MUMPS ") + what +
                                     " failed (INFOG(1) = " + std::to_string(id.infog[0]) +
                                     ", INFOG(2) = " + std::to_string(id.infog[1]) + ")");
    }

    // Same pattern and order as the analysis: D - x I holds D + I's entries.
    long factorize(const Eigen::SparseMatrix<double>& shifted) {
        std::size_t q = 0;
        for (int c = 0; c < shifted.outerSize(); ++c)
            for (Eigen::SparseMatrix<double>::InnerIterator it(shifted, c); it; ++it)
                if (it.row() >= c)
                    a[q++] = it.value();
        run(2, "factorisation");
        return id.infog[11]; // INFOG(12): negative pivots
    }

    void solve(const double* x_in, double* y_out) {
        std::copy(x_in, x_in + rhs.size(), rhs.begin());
        id.rhs = rhs.data();
        id.nrhs = 1;
        id.lrhs = static_cast<MUMPS_INT>(rhs.size());
        run(3, "solve");
        std::copy(rhs.begin(), rhs.end(), y_out);
    }
};
#else
struct ShiftedLdlt::Mumps {};
#endif

ShiftedLdlt::ShiftedLdlt(const Eigen::SparseMatrix<double>& d, LdltBackend backend)
    : d_(d), eye_(d.rows(), d.cols()) {
    if (backend == LdltBackend::mumps && !mumps_built())
        throw std::invalid_argument("partial_spectrum: this build has no MUMPS (GRAINS_MUMPS)");
    eye_.setIdentity();
    const Eigen::SparseMatrix<double> pattern = d_ + eye_; // every shift's, even off D's diagonal
#ifdef GRAINS_HAVE_MUMPS
    if (backend == LdltBackend::mumps ||
        (backend == LdltBackend::automatic && d_.rows() >= kMumpsFromRows)) {
        mumps_ = std::make_unique<Mumps>(pattern);
        return;
    }
#endif
    ldlt_.analyzePattern(pattern);
}

ShiftedLdlt::~ShiftedLdlt() = default;

long ShiftedLdlt::factorize(double x) {
    const Eigen::SparseMatrix<double> shifted = d_ - x * eye_;
    shift_ = x;
    factored_ = true;
#ifdef GRAINS_HAVE_MUMPS
    if (mumps_)
        return mumps_->factorize(shifted);
#endif
    ldlt_.factorize(shifted);
    if (ldlt_.info() != Eigen::Success)
        throw std::runtime_error("partial_spectrum: LDL^T of D - x I failed (zero pivot)");
    return static_cast<long>((ldlt_.vectorD().array() < 0.0).count());
}

void ShiftedLdlt::set_shift(double x) {
    if (!factored_ || x != shift_)
        factorize(x);
}

void ShiftedLdlt::perform_op(const double* x_in, double* y_out) const {
#ifdef GRAINS_HAVE_MUMPS
    if (mumps_)
        return mumps_->solve(x_in, y_out);
#endif
    const long n = d_.rows();
    Eigen::Map<Eigen::VectorXd>(y_out, n) = ldlt_.solve(Eigen::Map<const Eigen::VectorXd>(x_in, n));
}

} // namespace grains
