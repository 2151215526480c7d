#pragma once
// The Hertzian contact law of granular crystals: U(r) = (2 eps / 5)(1 - r/s)^(5/2) for r < s,
// s = (sigma_i + sigma_j)/2, so the force eps/s (1 - r/s)^(3/2) stiffens with the overlap
// (d2U/dr2 = (3/2) eps/s^2 (1 - r/s)^(1/2), zero at first touch). Same evaluator interface as
// LinearSpring (model/pair_law.hpp lists both). Its force_divr is a template, evaluated on
// vectors by the fixed network's pass; the neighbour pass has its own form through 1/r.
#include <cmath>

#include "simd_math.hpp"

namespace grains {

struct HertzianSpring {
    double eps = 1.0;

    static constexpr const char* name = "hertzian";
    static constexpr bool has_simd_pass = true;

    bool in_contact(double r2, double s) const { return r2 < s * s; }

    // U(r) for r < s (caller checks contact).
    double energy(double r, double s) const {
        const double d = 1.0 - r / s;
        return 0.4 * eps * d * d * std::sqrt(d);
    }
    // Magnitude of the repulsive force, -dU/dr >= 0.
    double force(double r, double s) const {
        const double d = 1.0 - r / s;
        return eps / s * d * std::sqrt(d);
    }
    // -dU/dr / r: multiply by the separation vector to get the force on i. At r = s (the masked
    // padding of the force loop) d = 0 and the value is 0, never NaN.
    template <class T> T force_divr(T r, T s) const {
        const T d = (s - r) / s;
        return eps * d * sqrt_nonneg(d) / (s * r);
    }
    // d2U/dr2: the radial stiffness, which depends on the overlap.
    double stiffness(double r, double s) const {
        const double d = 1.0 - r / s;
        return 1.5 * eps / (s * s) * std::sqrt(d > 0.0 ? d : 0.0);
    }

    // Traits. The stiffness vanishes at first touch, so a stability bound assumes a contact it
    // has not seen yet is compressed by kStabilityOverlap of its contact distance (a liquid
    // squeezed to 10% overlap; the device at p = 0.1 sits at about 15%, its own contacts then
    // set the bound).
    static constexpr double kStabilityOverlap = 0.1;
    double stability_stiffness(double s) const {
        return stiffness(s * (1.0 - kStabilityOverlap), s);
    }
    // A contact's share of the bulk modulus, k s^2 at its own overlap.
    static constexpr bool uniform_contact_modulus = false;
    double contact_modulus(double r, double s) const { return stiffness(r, s) * s * s; }
    // The overlap 1 - r/s at which the force is f eps/s: f^(2/3).
    static double overlap_at_force(double f) { return std::cbrt(f * f); }
};

} // namespace grains
