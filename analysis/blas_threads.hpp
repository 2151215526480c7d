#pragma once
// OpenBLAS's thread count is one setting for the whole process, and a BLAS call's split over its
// threads fixes the last bits of its result. A BlasThreads lease sets the count a piece of work
// needs for as long as the lease lives: leases of the same count run at once (a sweep's small
// spectra, side by side), one of another count waits until they end, so no call ever runs while
// the count changes under it; one taken inside another of the same thread joins it. Without
// OpenBLAS (no symbol) a lease does nothing.
#include <cstddef>

namespace grains {

class BlasThreads {
  public:
    explicit BlasThreads(int count);
    BlasThreads(const BlasThreads&) = delete;
    BlasThreads& operator=(const BlasThreads&) = delete;
    ~BlasThreads();
};

// The count a dense symmetric eigensolve of an n x n matrix runs with: one thread below n = 1024
// (OpenBLAS 0.3.21's dsyevd is no faster on two there, 1.6x slower at n = 200 and 2.7x at 60, and
// its idle workers spin on a core between calls), every core of the machine from there on. It
// depends on n and the machine alone, so the result is the same for any --threads.
int dense_eigen_blas_threads(std::size_t n);

} // namespace grains
