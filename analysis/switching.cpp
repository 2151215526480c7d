#include "switching.hpp"

#include <algorithm>
#include <cmath>

#include "dft.hpp"

namespace grains {

WindowedAmplitude
sliding_window_amplitude(const std::vector<double>& x, double delta, double t0, double omega0,
                         std::size_t window, std::size_t hop,
                         const std::function<void(std::size_t done, std::size_t all)>& progress) {
    WindowedAmplitude out;
    if (window == 0 || hop == 0)
        return out;
    const std::size_t all = x.size() >= window ? (x.size() - window) / hop + 1 : 0;
    const std::size_t every = std::max<std::size_t>(1, all / 100);
    for (std::size_t start = 0; start + window <= x.size(); start += hop) {
        if (progress && out.f.size() % every == 0)
            progress(out.f.size(), all);
        StreamingDft d(omega0, delta);
        for (std::size_t k = 0; k < window; ++k)
            d.add(x[start + k]);
        out.t_end.push_back(t0 + static_cast<double>(start + window) * delta);
        out.f.push_back(std::abs(d.value()) / static_cast<double>(window));
    }
    return out;
}

double switching_time(const WindowedAmplitude& a, double t_star, double f_on, double f_off) {
    const double mean = std::sqrt(f_on * f_off);
    for (std::size_t k = 1; k < a.f.size(); ++k) {
        if (a.t_end[k] <= t_star)
            continue;
        const double f0 = a.f[k - 1], f1 = a.f[k];
        if ((f0 - mean) * (f1 - mean) <= 0.0 && f0 != f1) {
            const double l0 = std::log(f0), l1 = std::log(f1), lm = std::log(mean);
            const double s = (lm - l0) / (l1 - l0);
            const double t = a.t_end[k - 1] + s * (a.t_end[k] - a.t_end[k - 1]);
            return t - t_star;
        }
    }
    return -1.0;
}

} // namespace grains
