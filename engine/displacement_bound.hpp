#pragma once
// An upper bound on every grain's displacement since the list's last build, carried from step to
// step while only the drift moves grains: |u_n - u_b| <= |u_{n-1} - u_b| + dt max|v|. A step it
// proves inside half the skin need not read the build positions (16 bytes a grain); any other
// step measures exactly, so the list is rebuilt at the steps measuring every step gives.
#include <cmath>
#include <cstddef>

namespace grains {

class DisplacementBound {
  public:
    // Nothing known: a run starts, or something other than the drift may have moved grains.
    void forget() { known_ = false; }
    // The list was built (build number `build`): every grain is at its build position.
    void start_at_build(std::size_t build) {
        known_ = true;
        build_ = build;
        bound_ = 0.0;
    }
    // The bound applies to the list's current build.
    bool known_for(std::size_t build) const { return known_ && build_ == build; }
    // The largest squared displacement was just measured (as the drift computes it: fl(dx^2 +
    // dy^2) >= (1 - 2 eps) |d|^2). Non-finite: nothing is known.
    void set_measured(double max_d2, std::size_t build) {
        known_ = std::isfinite(max_d2);
        build_ = build;
        bound_ = std::sqrt(max_d2) * (1.0 + relative_slack);
    }
    // The bound after one more drift by at most `step` (dt max|v|) at coordinates of magnitude
    // up to `scale`: the slack covers the drift's rounding (eps |dt v| + eps |u| a step) and the
    // bound's own, many times over. Non-finite steps give a non-finite bound.
    double after(double step, double scale) const {
        return (bound_ + step) * (1.0 + relative_slack) + absolute_slack * scale;
    }
    void add(double step, double scale) { bound_ = after(step, scale); }
    // Proves that a measurement would find the largest displacement below `half_skin` (strictly
    // inside it by more than the measurement's rounding): no rebuild.
    bool proves_below(double half_skin) const {
        return known_ && bound_ < half_skin * (1.0 - relative_slack);
    }
    double value() const { return bound_; }

  private:
    static constexpr double relative_slack = 1e-12; // eps = 2.2e-16
    static constexpr double absolute_slack = 1e-14;
    bool known_ = false;
    std::size_t build_ = 0;
    double bound_ = 0.0;
};

} // namespace grains
