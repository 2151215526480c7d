#pragma once
// Geometry of a knobbed grain: a rigid body (x, y, theta) carrying a core disk of diameter sigma
// and n = 0, 3 or 6 knobs of diameter sigma_k = (2 sqrt(3)/3 - 1) sigma, centred at distance
// offset from the body centre (default sigma/2, on the core's perimeter) at angles
// theta + 2 pi k / n. sigma_k is the disk that fits the hole between three touching cores: the
// hole's centre is sigma/sqrt(3) from each core centre = sigma/2 + sigma_k/2.
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <stdexcept>
#include <string>

namespace grains {

inline double knob_diameter(double sigma) {
    return (2.0 * std::numbers::sqrt3 / 3.0 - 1.0) * sigma;
}

// Uniform core disk, knobs massless: I = m (sigma/2)^2 / 2.
inline double default_moment_of_inertia(double mass, double sigma) {
    return mass * sigma * sigma / 8.0;
}

struct KnobGeometry {
    int n_knobs = 0;     // 0, 3 or 6
    double sigma = 1.0;  // core diameter
    double offset = 0.5; // knob centre to body centre, in units of sigma

    double knob_diameter() const { return grains::knob_diameter(sigma); }
    double offset_length() const { return offset * sigma; }
    std::size_t n_sites() const { return 1 + static_cast<std::size_t>(n_knobs); }
};

inline void validate(const KnobGeometry& g) {
    if (g.n_knobs != 0 && g.n_knobs != 3 && g.n_knobs != 6)
        throw std::invalid_argument("a knobbed grain has 0, 3 or 6 knobs, got " +
                                    std::to_string(g.n_knobs));
    if (!(std::isfinite(g.sigma) && g.sigma > 0.0))
        throw std::invalid_argument("knobbed grain: sigma must be finite and positive");
    if (!(std::isfinite(g.offset) && g.offset >= 0.0))
        throw std::invalid_argument("knobbed grain: knob offset must be finite and >= 0");
}

struct Site {
    double x = 0.0, y = 0.0, diameter = 0.0;
};

// Site 0 is the core, sites 1..n the knobs in order of angle from theta.
struct BodySites {
    std::array<Site, 7> site{};
    std::size_t count = 0;
    const Site* begin() const { return site.data(); }
    const Site* end() const { return site.data() + count; }
};

inline BodySites body_sites(const KnobGeometry& g, double x, double y, double theta) {
    BodySites b;
    b.site[0] = {x, y, g.sigma};
    b.count = g.n_sites();
    const double r = g.offset_length(), dk = g.knob_diameter();
    for (int k = 0; k < g.n_knobs; ++k) {
        const double a = theta + 2.0 * std::numbers::pi * k / g.n_knobs;
        b.site[1 + k] = {x + r * std::cos(a), y + r * std::sin(a), dk};
    }
    return b;
}

} // namespace grains
