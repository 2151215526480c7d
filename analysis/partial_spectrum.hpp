#pragma once
// Modes around a target frequency for large systems: the band edges around a
// chosen frequency (inertia counts of a sparse LDL^T, bisection) refined and completed by Spectra
// shift-and-invert on the sparse mass-weighted dynamical matrix, for N up to 1e5.
#include <vector>

#include "band_gap.hpp"
#include "model/linear_spring.hpp"
#include "model/snapshot.hpp"

namespace grains {

struct PartialSpectrum {
    std::vector<double> omega; // the n_modes eigenfrequencies nearest the target, ascending
    Gap gap_at_target;         // edges: nearest modes below and above the target
    double max_residual = 0.0; // max ||D e - lambda e|| / |lambda|
    double wall_seconds = 0.0;
    int iterations = 0;
    long modes_below_target = 0; // from the inertia of D - omega_target^2 I
    bool converged = false;
};

PartialSpectrum partial_spectrum(const Snapshot& s, const LinearSpring& law, double omega_target,
                                 int n_modes = 20);

} // namespace grains
