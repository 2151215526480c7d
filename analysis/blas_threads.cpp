#include "blas_threads.hpp"

#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <thread>

extern "C" __attribute__((weak)) void openblas_set_num_threads(int);

namespace grains {

namespace {

std::mutex lease_mutex;
std::condition_variable lease_ended;
int lease_count = 0; // the count the live leases hold
int live_leases = 0;
// A lease taken while this thread holds one (a solve inside MUMPS's lifetime) joins the outer
// one as it is: waiting for the outer to end would wait forever.
thread_local int held_here = 0;

} // namespace

BlasThreads::BlasThreads(int count) {
    if (held_here++ > 0)
        return;
    count = std::max(1, count);
    std::unique_lock<std::mutex> lock(lease_mutex);
    lease_ended.wait(lock, [&] { return live_leases == 0 || lease_count == count; });
    if (live_leases == 0 && lease_count != count) {
        if (openblas_set_num_threads)
            openblas_set_num_threads(count);
        lease_count = count;
    }
    ++live_leases;
}

BlasThreads::~BlasThreads() {
    if (--held_here > 0)
        return;
    {
        std::lock_guard<std::mutex> lock(lease_mutex);
        --live_leases;
    }
    lease_ended.notify_all();
}

int dense_eigen_blas_threads(std::size_t n) {
    return n < 1024 ? 1 : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

} // namespace grains
