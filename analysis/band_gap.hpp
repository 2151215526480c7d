#pragma once
// Band gaps of a sorted spectrum: w = max_k (omega_{k+1} - omega_k) over the
// non-zero modes, its edges, and every gap wider than a threshold.
#include <cstddef>
#include <vector>

namespace grains {

struct Gap {
    double low = 0.0, high = 0.0; // edges: the modes on either side
    std::size_t k_low = 0;        // index of the mode at the lower edge in the input
    double width() const { return high - low; }
};

struct BandGaps {
    Gap widest;
    std::vector<Gap> above_threshold; // ascending in frequency
    std::size_t n_skipped = 0;        // zero (or negative) modes left out
};

// omega ascending; modes with omega <= zero_omega are zero modes and skipped.
BandGaps band_gaps(const std::vector<double>& omega, double threshold = 0.0,
                   double zero_omega = 1e-6);

// The gap that contains frequency w (edges the nearest modes below and above); width 0 if w
// lies outside the spectrum's range or exactly on a mode.
Gap gap_containing(const std::vector<double>& omega, double w);

} // namespace grains
