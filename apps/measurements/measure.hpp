#pragma once
// Measurements on a prepared scene, each returning its summary as JSON (with its error estimate
// and wall time); the registry's entries (measurements.hpp) are built from them.
#include <vector>

#include <nlohmann/json.hpp>

#include "protocols/prepare_scene.hpp"
#include "spectrum.hpp"

namespace grains {

struct SpectrumData {
    std::vector<double> omega;
};

// Eigenfrequencies of the relaxed packing: dense up to 3000 grains (or as the scene asks),
// otherwise Spectra around analysis.target_omega. Fills `data` when given.
// A dense eigensolve has no progress of its own: before a long one, say on stderr how long it
// will take (O(N^3), timed in bench/README.md) and what is faster.
void announce_dense_spectrum(std::size_t n_grains, bool vectors = false);
// Wall seconds of one dense spectrum of n_grains here, eigenvalues only or with eigenvectors.
double dense_spectrum_seconds(std::size_t n_grains, bool vectors);

nlohmann::json measure_spectrum(const Scene& sc, PreparedScene& p, SpectrumData* data = nullptr);

struct VacfData {
    std::vector<double> omega, d;
};

// Excites every mode of the relaxed packing with equipartition of K0 = N k0_per_n, runs
// constant-energy MD for vacf.duration and returns D(omega) with the contact changes counted.
nlohmann::json measure_vacf(const Scene& sc, const Snapshot& relaxed, const Spectrum& modes,
                            double dt, double k0_per_n, VacfData* data = nullptr);

struct GainData {
    std::vector<double> u1, u3; // x-displacements of ports 1 and 3 (when gain.record)
    double delta = 0.0;
};

// Gain G(omega0) = |F1(omega0)| / |F3(omega0)| of the relaxed scene (MD or linear response, as
// gain.method says), with error estimate, wall time and contact-breaking amplitude. With
// progress, a bar of its own; with `report`, its MD steps (done, total) go there instead (one
// bar for the on and off states).
nlohmann::json measure_gain(const Scene& sc, PreparedScene& p, GainData* data = nullptr,
                            bool progress = false,
                            const std::function<void(double, double)>& report = {});

} // namespace grains
