// Velocity-autocorrelation spectra: synthetic signals, equipartition, and a harmonic device
// whose D(omega) must peak at its eigenfrequencies.
#include <gtest/gtest.h>

#include <cmath>

#include "io/scene_file.hpp"
#include "measurements/measure.hpp"
#include "protocols/prepare_scene.hpp"
#include "spectrum.hpp"
#include "vacf.hpp"

using namespace grains;

TEST(Vacf, SyntheticTwoToneSignal) {
    const double dt = 0.05, bin = 2 * M_PI / (4000 * dt), w1 = 96 * bin, w2 = 240 * bin; // on bins
    std::vector<std::vector<double>> s;
    for (int t = 0; t < 8000; ++t)
        s.push_back({std::cos(w1 * t * dt), 0.5 * std::sin(w2 * t * dt + 0.3)});
    const VacfSpectrum v = vacf_spectrum(s, dt, 4000);
    EXPECT_DOUBLE_EQ(v.correlation[0], 1.0);
    const double res = v.omega[1];
    // Largest peak near w1 (four times the power of w2), next near w2.
    std::size_t imax = 0;
    for (std::size_t l = 1; l < v.d.size(); ++l)
        if (v.d[l] > v.d[imax])
            imax = l;
    EXPECT_NEAR(v.omega[imax], w1, res);
    std::size_t i2 = 0;
    for (std::size_t l = 1; l < v.d.size(); ++l)
        if (std::abs(v.omega[l] - w1) > 1.0 && v.d[l] > v.d[i2])
            i2 = l;
    EXPECT_NEAR(v.omega[i2], w2, res);
    EXPECT_NEAR(v.d[i2] / v.d[imax], 0.25, 0.05);
}

TEST(Vacf, EquipartitionGivesK0) {
    const Scene sc = parse_scene(builtin_device_scene(), "dev", {});
    PreparedScene p = prepare_scene(sc, 1);
    const Snapshot s = p.sim->state().snapshot();
    const Spectrum sp = dense_spectrum(s, sc.law, true);
    const double k0 = 3e-10;
    const std::vector<double> v =
        equipartition_velocities(sp.vectors, sp.lambda, sp.zero_tol, s.mass, k0, 5);
    double k = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
        k += 0.5 * s.mass[i] * (v[2 * i] * v[2 * i] + v[2 * i + 1] * v[2 * i + 1]);
    EXPECT_NEAR(k / k0, 1.0, 1e-12);
    // Each non-zero mode carries K0 / 59: project sqrt(M) v on the eigenvectors.
    Eigen::VectorXd e(2 * s.size());
    for (std::size_t i = 0; i < 2 * s.size(); ++i)
        e(static_cast<long>(i)) = std::sqrt(s.mass[i / 2]) * v[i];
    for (long c = 1; c < sp.vectors.cols(); ++c)
        EXPECT_NEAR(0.5 * std::pow(sp.vectors.col(c).dot(e), 2), k0 / 59.0, 1e-12 * k0);
}

TEST(Vacf, HarmonicDevicePeaksAtEigenfrequencies) {
    const Scene sc = parse_scene(builtin_device_scene(), "dev", {"vacf.duration=300"});
    PreparedScene p = prepare_scene(sc, 1);
    const Snapshot s = p.sim->state().snapshot();
    const Spectrum sp = dense_spectrum(s, sc.law, true);
    VacfData d;
    const nlohmann::json j = measure_vacf(sc, s, sp, 0.1 * p.time_step.dt_limit, 1e-14, &d);
    EXPECT_EQ(j["contact_changes"], 0);
    const double res = j["frequency_resolution"].get<double>();
    double dmax = 0.0;
    for (double x : d.d)
        dmax = std::max(dmax, x);
    int peaks = 0;
    for (std::size_t l = 1; l + 1 < d.d.size(); ++l) {
        if (d.d[l] > 0.05 * dmax && d.d[l] >= d.d[l - 1] && d.d[l] >= d.d[l + 1]) {
            ++peaks;
            double best = 1e9;
            for (double w : sp.omega)
                best = std::min(best, std::abs(w - d.omega[l]));
            EXPECT_LT(best, 2.0 * res) << "peak at " << d.omega[l];
        }
    }
    EXPECT_GE(peaks, 5);
}
