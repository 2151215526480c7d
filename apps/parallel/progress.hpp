#pragma once
// A progress bar with elapsed time and ETA on stderr: redrawn in place on a terminal, one line
// per tenth otherwise; only rank 0 of an MPI run draws it. Work restored from a checkpoint
// (`restored`, counted done at once) is left out of the rate, so a resume's ETA is the run's.
#include <chrono>
#include <string>

#include "protocols/progress_shown.hpp"

namespace grains {

// Seconds left when `done` of `total` are done after `elapsed` seconds, `restored` of them at
// once from a checkpoint: the rate is this run's own work; negative (unknown) before any.
double eta_seconds(double elapsed, double done, double total, double restored);

class Progress {
  public:
    // `start`: when the work began. A bar made at the work's first report (its total known only
    // then) gives the time it began, or its first ETA would be 0.
    Progress(std::string label, double total, bool enabled = true, double restored = 0.0,
             std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now());
    void update(double done);
    void finish();
    void abandon(); // ends the line without claiming 100% (an interrupted run)

  private:
    std::string label_;
    double total_, restored_;
    bool enabled_, tty_;
    std::chrono::steady_clock::time_point start_, last_;
    int last_decile_ = -1;
};

} // namespace grains
