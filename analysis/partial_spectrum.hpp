#pragma once
// Modes around a target frequency for large systems, for N up to 1e5: the band edges around a
// chosen frequency on the sparse mass-weighted dynamical matrix D, found by shift-and-invert
// Lanczos (Spectra) and confirmed by inertia counts of sparse LDL^T factorisations of D - x I,
// and the modes nearest each edge.
#include <vector>

#include "band_gap.hpp"
#include "model/pair_law.hpp"
#include "model/snapshot.hpp"
#include "shifted_ldlt.hpp"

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

// backend: which sparse LDL^T factorises (automatic: MUMPS for large systems when built with it).
PartialSpectrum partial_spectrum(const Snapshot& s, const PairLaw& law, double omega_target,
                                 int n_modes = 20, LdltBackend backend = LdltBackend::automatic);

// The same by bisection on inertia alone (about 50 factorisations) and Spectra's sparse-LU
// shift-and-invert: the earlier path, kept as the reference the faster one is checked against.
PartialSpectrum partial_spectrum_by_bisection(const Snapshot& s, const PairLaw& law,
                                              double omega_target, int n_modes = 20);

} // namespace grains
