#pragma once
// A progress bar with elapsed time and ETA on stderr: redrawn in place on a terminal, one line
// per tenth otherwise; only rank 0 of an MPI run draws it.
#include <chrono>
#include <string>

namespace grains {

class Progress {
  public:
    Progress(std::string label, double total, bool enabled = true);
    void update(double done);
    void finish();
    void abandon(); // ends the line without claiming 100% (an interrupted run)

  private:
    std::string label_;
    double total_;
    bool enabled_, tty_;
    std::chrono::steady_clock::time_point start_, last_;
    int last_decile_ = -1;
};

} // namespace grains
