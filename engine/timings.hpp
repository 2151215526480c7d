#pragma once
// Where a run's time goes, as LAMMPS reports it. Clock reads cost ~20 ns, a tenth of a small
// device's step, so the per-step parts are timed on every 64th step (and every 64th call of a
// sampler or force evaluation) and scaled by the count; list builds are rare and timed exactly.
#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>

#include "model/pair_law.hpp"

namespace grains {

// The force passes a law can run: the Verlet list's scalar or AVX-512 neighbour pass, the fixed
// network's scalar or AVX-512 pass.
enum class ForcePass : std::size_t { pair_scalar, pair_avx512, network_scalar, network_avx512 };
inline constexpr std::size_t kForcePassCount = 4;
inline constexpr const char* kForcePassNames[kForcePassCount] = {
    "pair_scalar", "pair_avx512", "network_scalar", "network_avx512"};

// How many force evaluations ran each law's each pass (summary.json's "kernels"): a law without
// a SIMD pass must never count one.
struct KernelCounts {
    std::array<std::array<long, kForcePassCount>, kPairLawCount> n{};
    long& at(std::size_t law, ForcePass p) { return n[law][static_cast<std::size_t>(p)]; }
    long at(std::size_t law, ForcePass p) const { return n[law][static_cast<std::size_t>(p)]; }
    KernelCounts& operator+=(const KernelCounts& o) {
        for (std::size_t l = 0; l < kPairLawCount; ++l)
            for (std::size_t p = 0; p < kForcePassCount; ++p)
                n[l][p] += o.n[l][p];
        return *this;
    }
    KernelCounts operator-(const KernelCounts& o) const {
        KernelCounts d = *this;
        for (std::size_t l = 0; l < kPairLawCount; ++l)
            for (std::size_t p = 0; p < kForcePassCount; ++p)
                d.n[l][p] -= o.n[l][p];
        return d;
    }
};

struct Timings {
    double forces = 0.0;          // force evaluations (their list builds excluded)
    double neighbour_lists = 0.0; // Verlet list builds
    double integration = 0.0;     // the integration methods' passes and the minimiser's moves
    double sampling = 0.0;        // samplers run inside the step loop
    double loop = 0.0;            // measured wall time of the step loops and minimisations
    long steps = 0;
    KernelCounts kernels;

    Timings& operator+=(const Timings& o) {
        forces += o.forces;
        neighbour_lists += o.neighbour_lists;
        integration += o.integration;
        sampling += o.sampling;
        loop += o.loop;
        steps += o.steps;
        kernels += o.kernels;
        return *this;
    }
    Timings operator-(const Timings& o) const {
        Timings t = *this;
        t.forces -= o.forces;
        t.neighbour_lists -= o.neighbour_lists;
        t.integration -= o.integration;
        t.sampling -= o.sampling;
        t.loop -= o.loop;
        t.steps -= o.steps;
        t.kernels = kernels - o.kernels;
        return t;
    }
};

// A total over count events of which every 64th was timed.
class SampledClock {
  public:
    static constexpr long every = 64;
    bool due() const { return (count_ & (every - 1)) == 0; }
    void add(double seconds) {
        sum_ += seconds;
        ++timed_;
    }
    void count(long n = 1) { count_ += n; }
    double estimate() const {
        return timed_ > 0 ? sum_ * static_cast<double>(count_) / static_cast<double>(timed_) : 0.0;
    }

  private:
    long count_ = 0, timed_ = 0;
    double sum_ = 0.0;
};

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A total over the simulations given it (Simulation's ledger argument: they add what they ran
// when a loop ends, so parallel jobs add up and their sum can exceed the wall time). Its owner
// decides its scope: the command line keeps one per command; the engine keeps none.
class TimingLedger {
  public:
    void add(const Timings& t) {
        forces_.fetch_add(t.forces);
        lists_.fetch_add(t.neighbour_lists);
        integration_.fetch_add(t.integration);
        sampling_.fetch_add(t.sampling);
        loop_.fetch_add(t.loop);
        steps_.fetch_add(t.steps);
        for (std::size_t l = 0; l < kPairLawCount; ++l)
            for (std::size_t p = 0; p < kForcePassCount; ++p)
                kernels_[l][p].fetch_add(t.kernels.n[l][p]);
    }
    Timings total() const {
        Timings t;
        t.forces = forces_.load();
        t.neighbour_lists = lists_.load();
        t.integration = integration_.load();
        t.sampling = sampling_.load();
        t.loop = loop_.load();
        t.steps = steps_.load();
        for (std::size_t l = 0; l < kPairLawCount; ++l)
            for (std::size_t p = 0; p < kForcePassCount; ++p)
                t.kernels.n[l][p] = kernels_[l][p].load();
        return t;
    }

  private:
    std::atomic<double> forces_{0.0}, lists_{0.0}, integration_{0.0}, sampling_{0.0}, loop_{0.0};
    std::atomic<long> steps_{0};
    std::array<std::array<std::atomic<long>, kForcePassCount>, kPairLawCount> kernels_{};
};

} // namespace grains
