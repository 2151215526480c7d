#pragma once
// N_kk of knobs placed at random: K of a graph's N grains chosen uniformly (every K-subset
// equally likely). An edge has both ends knobbed with probability K (K - 1) / (N (N - 1)), so
// over the E edges the mean number of knobbed-knobbed edges is exactly E K (K - 1) / (N (N - 1)),
// whatever the graph's shape (linearity of expectation; tests/test_voronoi_nkk.cpp checks it
// against enumeration of every placement).
#include <cstddef>

namespace grains {

inline double random_placement_nkk(std::size_t edges, std::size_t n, std::size_t k) {
    if (n < 2 || k < 2)
        return 0.0;
    const double e = static_cast<double>(edges), nn = static_cast<double>(n),
                 kk = static_cast<double>(k);
    return e * kk * (kk - 1.0) / (nn * (nn - 1.0));
}

} // namespace grains
