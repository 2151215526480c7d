#pragma once
// A command's clock: its wall time from its start, the engine's parts (the ledger every
// Simulation the command makes reports to) and the apps' share, analysis and output, added by
// scoped timers. The command owns it (CommandLocal<AppClock>, command_local.hpp); outside a
// command nothing is timed.
#include <atomic>
#include <chrono>

#include "protocols/command_local.hpp"
#include "timings.hpp"

namespace grains {

enum class AppPhase { analysis, output };

class AppClock {
  public:
    double wall_seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    }
    void add(AppPhase p, double seconds) {
        (p == AppPhase::analysis ? analysis_ : output_).fetch_add(seconds);
    }
    double seconds(AppPhase p) const {
        return (p == AppPhase::analysis ? analysis_ : output_).load();
    }
    // What every Simulation of the command ran (pass it to their constructors).
    TimingLedger& engine() { return engine_; }
    const TimingLedger& engine() const { return engine_; }

  private:
    std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
    std::atomic<double> analysis_{0.0}, output_{0.0};
    TimingLedger engine_;
};

// The live command's clock (nullptr outside a command).
inline AppClock* command_clock() {
    return CommandLocal<AppClock>::current();
}
// The ledger a Simulation of the live command reports to (nullptr outside a command: none).
inline TimingLedger* command_ledger() {
    AppClock* c = command_clock();
    return c ? &c->engine() : nullptr;
}

// Adds the time of its scope to one phase. Nested scopes of the same phase are not used.
class PhaseTimer {
  public:
    explicit PhaseTimer(AppPhase p) : p_(p), t0_(std::chrono::steady_clock::now()) {}
    ~PhaseTimer() {
        if (AppClock* c = command_clock())
            c->add(p_,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count());
    }
    PhaseTimer(const PhaseTimer&) = delete;
    PhaseTimer& operator=(const PhaseTimer&) = delete;

  private:
    AppPhase p_;
    std::chrono::steady_clock::time_point t0_;
};

} // namespace grains
