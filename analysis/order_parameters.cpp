#include "order_parameters.hpp"

#include <cmath>
#include <complex>
#include <vector>

namespace grains {

double mean_local_psi6(const VoronoiGraph& g, std::span<const double> x, std::span<const double> y,
                       const Box& box) {
    const std::size_t n = x.size();
    std::vector<std::complex<double>> sum(n);
    std::vector<int> count(n, 0);
    for (const auto& [i, j] : g.edges) {
        double dx = x[j] - x[i], dy = y[j] - y[i];
        if (box.periodic_x)
            dx -= box.Lx * std::round(dx / box.Lx);
        if (box.periodic_y)
            dy -= box.Ly * std::round(dy / box.Ly);
        const std::complex<double> e = std::polar(1.0, 6.0 * std::atan2(dy, dx)); // same from j
        sum[i] += e;
        sum[j] += e;
        ++count[i];
        ++count[j];
    }
    double total = 0.0;
    for (std::size_t i = 0; i < n; ++i)
        total += count[i] > 0 ? std::abs(sum[i]) / count[i] : 0.0;
    return total / static_cast<double>(n);
}

} // namespace grains
