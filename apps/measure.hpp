#pragma once
// Measurements an app runs on a prepared scene, each returning its summary as JSON (with its
// error estimate and wall time) so that single runs and sweeps share one code path.
#include <vector>

#include <nlohmann/json.hpp>

#include "device_setup.hpp"
#include "spectrum.hpp"

namespace grains {

struct SpectrumData {
    std::vector<double> omega;
};

// Eigenfrequencies of the relaxed packing: dense up to 3000 grains (or as the scene asks),
// otherwise Spectra around analysis.target_omega. Fills `data` when given.
nlohmann::json measure_spectrum(const Scene& sc, PreparedScene& p, SpectrumData* data = nullptr);

struct VacfData {
    std::vector<double> omega, d;
};

// Excites every mode of the relaxed packing with equipartition of K0 = N k0_per_n, runs
// constant-energy MD for vacf.duration and returns D(omega) with the contact changes counted.
nlohmann::json measure_vacf(const Scene& sc, const Snapshot& relaxed, const Spectrum& modes,
                            double dt, double k0_per_n, VacfData* data = nullptr);

} // namespace grains
