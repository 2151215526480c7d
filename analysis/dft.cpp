#include "dft.hpp"

#include <cmath>
#include <mutex>

#include <fftw3.h>

namespace grains {

std::mutex& fftw_planner_mutex(); // vacf.cpp: FFTW's planner is not thread-safe

FourierSpectrum fourier_spectrum(const std::vector<double>& x, double delta) {
    const std::size_t m = x.size();
    std::vector<double> in = x;
    FourierSpectrum out;
    out.f.resize(m / 2 + 1);
    fftw_plan p;
    {
        std::lock_guard<std::mutex> lk(fftw_planner_mutex());
        p = fftw_plan_dft_r2c_1d(static_cast<int>(m), in.data(),
                                 reinterpret_cast<fftw_complex*>(out.f.data()), FFTW_ESTIMATE);
    }
    fftw_execute(p);
    {
        std::lock_guard<std::mutex> lk(fftw_planner_mutex());
        fftw_destroy_plan(p);
    }
    const double t = static_cast<double>(m) * delta;
    for (std::size_t l = 0; l < out.f.size(); ++l)
        out.omega.push_back(2.0 * M_PI * static_cast<double>(l) / t);
    return out;
}

} // namespace grains
