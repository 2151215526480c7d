#pragma once
// Velocity-autocorrelation spectra (paper Eq. vCorr_equ):
// D(omega) = int_0^inf dt <v(t0 + t) . v(t0)> / <v(t0) . v(t0)> e^{i omega t}, the average over
// grains and time origins. Autocorrelations by Wiener-Khinchin with zero padding (FFTW), so every
// time origin is used; the one-sided transform is taken with a Hann window on the lags.
#include <cstdint>
#include <vector>

#include <Eigen/Dense>

namespace grains {

struct VacfSpectrum {
    std::vector<double> omega;       // omega(l) = 2 pi l / (max_lag * dt_sample)
    std::vector<double> d;           // Re D(omega)
    std::vector<double> correlation; // normalised C(t) at lags 0 .. max_lag-1
    double dt_sample = 0.0;
    double wall_seconds = 0.0;
};

// samples[t] holds the 2N velocity components at time t * dt_sample. max_lag <= samples/2.
VacfSpectrum vacf_spectrum(const std::vector<std::vector<double>>& samples, double dt_sample,
                           std::size_t max_lag);

// Velocities exciting every non-zero mode with kinetic energy K0 / n_modes each (equipartition
// of K0): v = M^-1/2 sum_k a_k e_k, a_k = +-sqrt(2 K0 / n_modes), signs from the seed.
// vectors: unit eigenvectors of the mass-weighted dynamical matrix (columns); lambda their
// eigenvalues; modes with |lambda| <= zero_tol are left out.
std::vector<double> equipartition_velocities(const Eigen::MatrixXd& vectors,
                                             const std::vector<double>& lambda, double zero_tol,
                                             const std::vector<double>& mass, double k0,
                                             std::uint64_t seed);

} // namespace grains
