#pragma once
// A configuration as the analysis layer sees it: positions, diameters, masses,
// box and walls, plus the named ports. Positions are reference + displacement so that tiny
// displacements keep full precision.
#include <cstddef>
#include <vector>

#include "box.hpp"

namespace grains {

struct Ports {
    int output = -1;  // port 1, top row
    int control = -1; // port 2, central grain
    int input = -1;   // port 3, bottom row
};

struct Snapshot {
    Box box;
    double eps = 1.0;
    std::vector<double> x, y;   // reference positions
    std::vector<double> ux, uy; // displacements from the reference (empty means zero)
    std::vector<double> diameter, mass;
    Ports ports;

    std::size_t size() const { return x.size(); }
    double px(std::size_t i) const { return ux.empty() ? x[i] : x[i] + ux[i]; }
    double py(std::size_t i) const { return uy.empty() ? y[i] : y[i] + uy[i]; }
    // Separation r_i - r_j with the minimum image, reference and displacement parts kept apart.
    double dx(std::size_t i, std::size_t j) const {
        double d = x[i] - x[j];
        if (!ux.empty())
            d += ux[i] - ux[j];
        return box.image_dx(d);
    }
    double dy(std::size_t i, std::size_t j) const {
        double d = y[i] - y[j];
        if (!uy.empty())
            d += uy[i] - uy[j];
        return box.image_dy(d);
    }
};

} // namespace grains
