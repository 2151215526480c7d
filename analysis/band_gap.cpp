#include "band_gap.hpp"

#include <algorithm>

namespace grains {

BandGaps band_gaps(const std::vector<double>& omega, double threshold, double zero_omega) {
    BandGaps out;
    std::size_t k0 = 0;
    while (k0 < omega.size() && omega[k0] <= zero_omega)
        ++k0;
    out.n_skipped = k0;
    for (std::size_t k = k0; k + 1 < omega.size(); ++k) {
        const Gap g{omega[k], omega[k + 1], k};
        if (g.width() > out.widest.width())
            out.widest = g;
        if (g.width() > threshold)
            out.above_threshold.push_back(g);
    }
    return out;
}

Gap gap_containing(const std::vector<double>& omega, double w) {
    const auto it = std::upper_bound(omega.begin(), omega.end(), w);
    if (it == omega.begin() || it == omega.end())
        return Gap{w, w, 0};
    const std::size_t k = static_cast<std::size_t>(it - omega.begin()) - 1;
    if (omega[k] == w)
        return Gap{w, w, k};
    return Gap{omega[k], omega[k + 1], k};
}

} // namespace grains
