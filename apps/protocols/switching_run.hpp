#pragma once
// The switching run (paper Figs. AllPart_switch, AllPart_switch_CB_1): port 3 driven while the
// pressure is switched by resizing the grains at fixed box, F1(omega0) over sliding windows.
#include <utility>
#include <vector>

#include "protocols/prepare_scene.hpp"
#include "switching.hpp"

namespace grains {

struct SwitchRun {
    WindowedAmplitude f1;
    std::vector<std::pair<double, int>> state_changes; // (time, 1 = on, 0 = off)
    double wall_seconds = 0.0;
    bool network_fell_back = false; // the fixed contact network gave way to the Verlet list
};

// Drives the prepared scene `from` and resizes its grains to the other state's sizes at the
// switch times (a resize protocol on the event queue).
SwitchRun run_switching(const Scene& sc, PreparedScene& from,
                        const std::vector<double>& sizes_other, bool starts_on,
                        const std::vector<double>& switch_periods, double total_periods);

} // namespace grains
