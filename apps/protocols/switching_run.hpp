#pragma once
// The switching run (paper Figs. AllPart_switch, AllPart_switch_CB_1): port 3 driven while the
// pressure is switched by resizing the grains at fixed box, F1(omega0) over sliding windows;
// the steady state before the switch, and the switching time with its error (docs/model.md,
// "Switching times").
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "protocols/prepare_scene.hpp"
#include "switching.hpp"

namespace grains {

struct SwitchRun {
    WindowedAmplitude f1;
    std::vector<std::pair<double, int>> state_changes; // (time, 1 = on, 0 = off)
    double wall_seconds = 0.0;
    double window_time = 0.0;       // the sliding window's length (whole samples), time units
    double hop_time = 0.0;          // the windows' spacing, time units
    bool network_fell_back = false; // the fixed contact network gave way to the Verlet list
};

// Drives the prepared scene `from` and resizes its grains to the other state's sizes at the
// switch times (a resize protocol on the event queue).
// progress(done, total) is called with steps about a hundred times.
SwitchRun run_switching(const Scene& sc, PreparedScene& from,
                        const std::vector<double>& sizes_other, bool starts_on,
                        const std::vector<double>& switch_periods, double total_periods,
                        const std::function<void(double, double)>& progress = {});

// The run before a switch must last at least this many m_max / b: the slowest free transient
// (the heaviest grains', amplitude ~ exp(-b t / 2 m_max)) has then fallen below exp(-5) ~ 0.7%
// of its start (docs/model.md: measured at b = 1e-4, where 0.84 m_max / b gave a ratio of 54
// against 200).
inline constexpr double kSteadyDampingTimes = 10.0;

// The switch extends a run by itself up to this many periods (a steady state at b = 1e-5 on the
// device needs 237142, about 80 s); beyond it the run is refused, naming the keys.
inline constexpr double kMaxSteadyExtensionPeriods = 1e6;

// Drive periods the run before a switch needs: kSteadyDampingTimes m_max / b, rounded up to a
// whole period; 0 when b <= 0 (no damping time: nothing can be asked).
double steady_periods_needed(double m_max, double damping, double omega0);

// A switching time whose upper error is over this many times itself is loose: F1 crossed the
// threshold again long after, so the time is in effect a lower bound (the printed "^").
inline constexpr double kLooseUpperError = 5.0;
inline bool loose_time(double t, double upper_error) {
    return t > 0.0 && upper_error > kLooseUpperError * t;
}

// Why a switch of this scene (its heaviest grain's mass m_max) cannot reach a steady state
// within kMaxSteadyExtensionPeriods where its runs are shorter than that needs: the text of a
// refusal of dynamics.damping ("= 1e-07 gives ..."), or "" when it can.
std::string steady_extension_refusal(const Scene& sc, double m_max);

// The periods a switch runs, extended to `needed` (steady_periods_needed) where asked for less:
// before the first switch, after it (a step's; a square wave keeps switch.after_periods), and
// in all (a square wave's cycles after `before`).
struct SwitchPeriods {
    double before = 0.0, after = 0.0, total = 0.0;
};
SwitchPeriods switch_periods(const Scene::SwitchSpec& sw, double needed);

// Geometric mean of the windows whose end time lies in (t_lo, t_hi]; 0 if there is none.
double windowed_mean(const WindowedAmplitude& a, double t_lo, double t_hi);

// F1's steady value before the switch at t_star and its relative error. The last quarter, not
// everything after a settling time: the windows of the off state beat by a factor 100 early on
// (heavy-grain transients leaking into the omega0 bin), and a geometric mean that includes them
// missed the off level by 2% at b = 1e-3 and 5% at 1e-4 even with 10 m_max / b before t*.
struct SteadyLevel {
    double f = 0.0;         // geometric mean over the windows ending in (3 t_star / 4, t_star]
    double previous = 0.0;  // the same over the quarter before, (t_star / 2, 3 t_star / 4]
    double drift = 0.0;     // |ln(f / previous)|: what is still moving
    double rel_error = 0.0; // f's relative (log) error: the drift
    double scatter = 0.0;   // the standard deviation of ln F1 over f's windows: a level that
                            // jumps about (contacts opening) rather than drifts
};
SteadyLevel steady_level(const WindowedAmplitude& a, double t_star);

// The switching time (first crossing of sqrt(f_on f_off) after t_star, `switching_time`) with
// its error, the sum of four parts: window (the window's end time lags the amplitude it
// averages: a monotone amplitude crosses between t - window and t), hop (the crossing is
// interpolated between two windows a hop apart), threshold (t moved by the threshold's own
// relative error, (on.rel_error + off.rel_error) / 2, up and down, through the same extraction)
// and band (last - t: after a switch the windowed F1 of the device beats around the threshold,
// from the first crossing to the last, and which window crosses first depends on the window's
// length; 0 for a monotone F1). t < 0: never crossed, and then the error is 0.
struct SwitchingTime {
    double t = -1.0;
    double last = -1.0; // the last crossing after t_star
    double error = 0.0;
    double window_part = 0.0, hop_part = 0.0, threshold_part = 0.0, band_part = 0.0;
};
// The last time after t_star at which f crosses sqrt(f_on f_off), interpolated in log f as
// `switching_time` interpolates the first; < 0 if it never does.
double last_crossing(const WindowedAmplitude& a, double t_star, double f_on, double f_off);

SwitchingTime switching_time_with_error(const WindowedAmplitude& a, double t_star,
                                        const SteadyLevel& on, const SteadyLevel& off,
                                        double window_time, double hop_time);

} // namespace grains
