#pragma once
// Switching times (paper Fig. AllPart_switch): |F1(omega0)| over sliding windows
// of the output signal, and the time at which it crosses the geometric mean of its on and off
// values after the switch at t*.
#include <cstddef>
#include <functional>
#include <vector>

namespace grains {

struct WindowedAmplitude {
    std::vector<double> t_end; // each window's end time (a causal estimate of the state then)
    std::vector<double> f;     // |F(omega0)| of the window, normalised to the window length
};

// Windows of `window` samples, advanced by `hop` samples; samples spaced delta from t = t0.
// `progress`, where given, is told the windows done of all about a hundred times (a short hop
// makes this the longer part of a switch).
WindowedAmplitude sliding_window_amplitude(
    const std::vector<double>& x, double delta, double t0, double omega0, std::size_t window,
    std::size_t hop, const std::function<void(std::size_t done, std::size_t all)>& progress = {});

// First time after t_star at which f crosses sqrt(f_on f_off) (interpolated in log f); < 0 if
// it never does. Works for either direction of switching.
double switching_time(const WindowedAmplitude& a, double t_star, double f_on, double f_off);

} // namespace grains
