#pragma once
// The pair law: U(r) = (eps/2)(1 - r/s)^2 for r < s, s = (sigma_i + sigma_j)/2.
// One definition shared by the force loop, the wall ghosts, the Hessian and the tests
// (HOOMD-style evaluator: built from r^2 and the contact distance).
#include <cmath>

namespace grains {

struct LinearSpring {
    double eps = 1.0;

    static constexpr const char* name = "linear_spring";
    // The AVX-512 neighbour pass (neighbour_pass_avx512.hpp) evaluates exactly this law; a law
    // without this trait always takes the scalar pass.
    static constexpr bool has_simd_pass = true;

    bool in_contact(double r2, double s) const { return r2 < s * s; }

    // U(r) for r < s (caller checks contact).
    double energy(double r, double s) const {
        const double d = 1.0 - r / s;
        return 0.5 * eps * d * d;
    }
    // Magnitude of the repulsive force, -dU/dr >= 0. T is double, or a vector of doubles for
    // the SIMD passes, which so evaluate the same expression with the same roundings.
    template <class T> T force(T r, T s) const { return eps / s * (1.0 - r / s); }
    // -dU/dr / r: multiply by the separation vector to get the force on i.
    // One division: the force loop is bound by divisions and square roots.
    template <class T> T force_divr(T r, T s) const { return eps * (s - r) / (s * s * r); }
    // d2U/dr2: the radial stiffness k = eps / s^2 (constant for this law).
    double stiffness(double /*r*/, double s) const { return eps / (s * s); }

    // Traits. The stiffness a stability bound assumes for a contact it has not seen yet: this
    // law's only one.
    double stability_stiffness(double s) const { return stiffness(s, s); }
    // A contact's share of the bulk modulus, k s^2 (the barostat's and piston's defaults):
    // eps for every contact, so the sum is the contact count times eps.
    static constexpr bool uniform_contact_modulus = true;
    double contact_modulus(double /*r*/, double /*s*/) const { return eps; }
    // The overlap 1 - r/s at which the force is f eps/s (the scene's estimate of how far the
    // grains inflate to reach a pressure): f itself.
    static double overlap_at_force(double f) { return f; }
};

} // namespace grains
