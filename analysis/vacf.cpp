#include "vacf.hpp"

#include <chrono>
#include <cmath>
#include <complex>
#include <random>
#include <stdexcept>

#include <fftw3.h>
#include <mutex>

namespace grains {

std::mutex& fftw_planner_mutex() { // FFTW's planner is not thread-safe: one lock for all plans
    static std::mutex m;
    return m;
}

VacfSpectrum vacf_spectrum(const std::vector<std::vector<double>>& samples, double dt_sample,
                           std::size_t max_lag) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t m = samples.size();
    if (m < 4 || max_lag < 2 || max_lag > m / 2)
        throw std::invalid_argument("vacf_spectrum: need max_lag in [2, samples/2]");
    const std::size_t dof = samples[0].size(), np = 2 * m; // zero padding: no wrap-around
    std::vector<double> in(np), acc(max_lag, 0.0);
    std::vector<std::complex<double>> spec(np / 2 + 1);
    std::unique_lock<std::mutex> lock(fftw_planner_mutex());
    fftw_plan fwd =
        fftw_plan_dft_r2c_1d(static_cast<int>(np), in.data(),
                             reinterpret_cast<fftw_complex*>(spec.data()), FFTW_ESTIMATE);
    fftw_plan back =
        fftw_plan_dft_c2r_1d(static_cast<int>(np), reinterpret_cast<fftw_complex*>(spec.data()),
                             in.data(), FFTW_ESTIMATE);
    lock.unlock();
    for (std::size_t c = 0; c < dof; ++c) {
        for (std::size_t t = 0; t < m; ++t)
            in[t] = samples[t][c];
        std::fill(in.begin() + static_cast<long>(m), in.end(), 0.0);
        fftw_execute(fwd);
        for (auto& z : spec)
            z = std::norm(z);
        fftw_execute(back); // in[tau] = np * sum_t0 v(t0 + tau) v(t0)
        for (std::size_t tau = 0; tau < max_lag; ++tau)
            acc[tau] += in[tau] / static_cast<double>(np * (m - tau)); // mean over time origins
    }
    lock.lock();
    fftw_destroy_plan(fwd);
    fftw_destroy_plan(back);
    lock.unlock();
    VacfSpectrum out;
    out.dt_sample = dt_sample;
    for (std::size_t tau = 0; tau < max_lag; ++tau)
        out.correlation.push_back(acc[tau] / acc[0]);
    // One-sided transform of the windowed correlation: D(omega_l) = dt sum_tau w C e^{i omega t}.
    std::vector<double> w(max_lag);
    std::vector<std::complex<double>> cs(max_lag / 2 + 1);
    for (std::size_t tau = 0; tau < max_lag; ++tau) {
        const double hann = 0.5 * (1.0 + std::cos(M_PI * static_cast<double>(tau) / max_lag));
        w[tau] = out.correlation[tau] * hann * (tau == 0 ? 0.5 : 1.0); // trapezoid at t = 0
    }
    lock.lock();
    fftw_plan p = fftw_plan_dft_r2c_1d(static_cast<int>(max_lag), w.data(),
                                       reinterpret_cast<fftw_complex*>(cs.data()), FFTW_ESTIMATE);
    lock.unlock();
    fftw_execute(p);
    lock.lock();
    fftw_destroy_plan(p);
    lock.unlock();
    const double tspan = static_cast<double>(max_lag) * dt_sample;
    for (std::size_t l = 0; l < cs.size(); ++l) {
        out.omega.push_back(2.0 * M_PI * static_cast<double>(l) / tspan);
        out.d.push_back(dt_sample * cs[l].real()); // FFTW's sign: e^{-i}; the real part is even
    }
    out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

std::vector<double> equipartition_velocities(const Eigen::MatrixXd& vectors,
                                             const std::vector<double>& lambda, double zero_tol,
                                             const std::vector<double>& mass, double k0,
                                             std::uint64_t seed) {
    const long n = vectors.rows();
    std::vector<long> modes;
    for (long k = 0; k < vectors.cols(); ++k)
        if (std::abs(lambda[static_cast<std::size_t>(k)]) > zero_tol)
            modes.push_back(k);
    if (modes.empty())
        throw std::invalid_argument("equipartition_velocities: no non-zero modes");
    const double a = std::sqrt(2.0 * k0 / static_cast<double>(modes.size()));
    std::mt19937_64 rng(seed);
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    for (long k : modes)
        e += ((rng() & 1u) ? a : -a) * vectors.col(k);
    std::vector<double> v(static_cast<std::size_t>(n));
    for (long i = 0; i < n; ++i)
        v[static_cast<std::size_t>(i)] = e(i) / std::sqrt(mass[static_cast<std::size_t>(i / 2)]);
    return v;
}

} // namespace grains
