#pragma once
// Where a run's time goes, as LAMMPS reports it. Clock reads cost ~20 ns, a tenth of a small
// device's step, so the per-step parts are timed on every 64th step (and every 64th call of a
// sampler or force evaluation) and scaled by the count; list builds are rare and timed exactly.
#include <atomic>
#include <chrono>

namespace grains {

struct Timings {
    double forces = 0.0;          // force evaluations (their list builds excluded)
    double neighbour_lists = 0.0; // Verlet list builds
    double integration = 0.0;     // the integration methods' passes and the minimiser's moves
    double sampling = 0.0;        // samplers run inside the step loop
    double loop = 0.0;            // measured wall time of the step loops and minimisations
    long steps = 0;

    Timings& operator+=(const Timings& o) {
        forces += o.forces;
        neighbour_lists += o.neighbour_lists;
        integration += o.integration;
        sampling += o.sampling;
        loop += o.loop;
        steps += o.steps;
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

// The process's total over every simulation (they add what they ran when a loop ends, so
// parallel jobs add up: their sum can exceed the wall time).
class TimingLedger {
  public:
    void add(const Timings& t) {
        forces_.fetch_add(t.forces);
        lists_.fetch_add(t.neighbour_lists);
        integration_.fetch_add(t.integration);
        sampling_.fetch_add(t.sampling);
        loop_.fetch_add(t.loop);
        steps_.fetch_add(t.steps);
    }
    Timings total() const {
        Timings t;
        t.forces = forces_.load();
        t.neighbour_lists = lists_.load();
        t.integration = integration_.load();
        t.sampling = sampling_.load();
        t.loop = loop_.load();
        t.steps = steps_.load();
        return t;
    }

  private:
    std::atomic<double> forces_{0.0}, lists_{0.0}, integration_{0.0}, sampling_{0.0}, loop_{0.0};
    std::atomic<long> steps_{0};
};

TimingLedger& timing_ledger();

} // namespace grains
