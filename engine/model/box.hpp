#pragma once
// The simulation cell: a rectangle, each direction periodic or bounded by flat walls at 0 and L.
#include <cmath>

namespace grains {

struct Box {
    double Lx = 1.0;
    double Ly = 1.0;
    bool periodic_x = true;
    bool periodic_y = false; // false: flat walls at y = 0 and y = Ly

    double area() const { return Lx * Ly; }
    bool has_walls() const { return !periodic_y; }

    // Minimum-image separation component (not for the hot loop: see force_kernel.hpp).
    double image_dx(double dx) const { return periodic_x ? dx - Lx * std::nearbyint(dx / Lx) : dx; }
    double image_dy(double dy) const { return periodic_y ? dy - Ly * std::nearbyint(dy / Ly) : dy; }

    double wrap_x(double x) const { return periodic_x ? x - Lx * std::floor(x / Lx) : x; }
    double wrap_y(double y) const { return periodic_y ? y - Ly * std::floor(y / Ly) : y; }
};

} // namespace grains
