#pragma once
// Counter-based random streams (Random123 Philox4x64-10): the numbers a trajectory draws depend
// only on its key (seed, initial condition, round, copy), never on the thread or MPI rank that
// runs it or on what other trajectories drew. Everything below is integer arithmetic plus
// std::log, std::sqrt, std::cos, std::sin (no std:: distributions, whose output is
// implementation-defined), so a stream gives the same bits on every run of a build.
#include <Random123/philox.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace grains {

struct StreamKey {
    std::uint64_t seed = 0;
    std::uint64_t initial_condition = 0;
    std::uint64_t round = 0;
    std::uint64_t copy = 0;
    // Separates independent uses within one trajectory (velocities, positions, ...).
    std::uint64_t purpose = 0;
};

// Philox key = (seed, initial_condition); counter = (n, purpose, round, copy), n counting the
// 4-word blocks drawn. Distinct keys or counters give unrelated blocks (Philox is a keyed
// bijection of the counter), so streams with different keys never overlap.
class RandomStream {
  public:
    using Philox = r123::Philox4x64;

    explicit RandomStream(const StreamKey& k) {
        key_ = {{k.seed, k.initial_condition}};
        ctr_ = {{0, k.purpose, k.round, k.copy}};
    }

    // The next 64 random bits.
    std::uint64_t bits() {
        if (used_ == 4) {
            block_ = Philox{}(ctr_, key_);
            ++ctr_[0];
            used_ = 0;
        }
        return block_[used_++];
    }

    // Uniform in the open interval (0, 1): (2k + 1) / 2^53 for k the top 52 bits, exact in
    // double, never 0 (log is finite) and never 1.
    double uniform() {
        const std::uint64_t k = bits() >> 12;
        return static_cast<double>(2 * k + 1) * 0x1p-53;
    }

    // Standard normal by Box-Muller: two uniforms give two normals; the second is kept for
    // the next call.
    double normal() {
        if (has_spare_) {
            has_spare_ = false;
            return spare_;
        }
        const double r = std::sqrt(-2.0 * std::log(uniform()));
        const double phi = 2.0 * std::numbers::pi * uniform();
        spare_ = r * std::sin(phi);
        has_spare_ = true;
        return r * std::cos(phi);
    }

  private:
    Philox::key_type key_;
    Philox::ctr_type ctr_;
    Philox::ctr_type block_{};
    int used_ = 4;
    bool has_spare_ = false;
    double spare_ = 0.0;
};

struct ThermalVelocities {
    std::vector<double> vx, vy;
    std::vector<double> omega; // empty when no inertia was given
};

// Degrees of freedom of thermal_velocities' output: 2 (N - 1) translational (total momentum is
// removed) plus one per body with inertia > 0.
inline std::size_t thermal_dof(std::size_t n, std::span<const double> inertia) {
    std::size_t rot = 0;
    for (double I : inertia)
        rot += I > 0.0 ? 1 : 0;
    return (n > 0 ? 2 * (n - 1) : 0) + rot;
}

// Kinetic temperature sum(m v^2 + I omega^2) / dof (k_B = 1) with dof = thermal_dof.
inline double kinetic_temperature(std::span<const double> mass, std::span<const double> vx,
                                  std::span<const double> vy, std::span<const double> inertia = {},
                                  std::span<const double> omega = {}) {
    double twice_k = 0.0;
    for (std::size_t i = 0; i < mass.size(); ++i)
        twice_k += mass[i] * (vx[i] * vx[i] + vy[i] * vy[i]);
    for (std::size_t i = 0; i < inertia.size() && i < omega.size(); ++i)
        twice_k += inertia[i] * omega[i] * omega[i];
    const std::size_t dof = thermal_dof(mass.size(), inertia);
    return dof > 0 ? twice_k / static_cast<double>(dof) : 0.0;
}

// Maxwell-Boltzmann velocities at temperature T (k_B = 1): v ~ N(0, T/m) per component, then the
// centre-of-mass velocity is removed so the total momentum is zero; omega ~ N(0, T/I) for every
// body with I > 0 (I = 0: no rotation, omega = 0; empty inertia: no omega at all).
// Not rescaled by default: the kinetic temperature then fluctuates about T with relative standard
// deviation sqrt(2 / dof). rescale = true scales translation and rotation separately so each
// part's temperature is exactly T (for a round that must start at a measured temperature).
// Draw order (part of the result): per body vx, vy, then omega, in index order.
// zero_momentum = false (walls take momentum: nothing to remove) keeps the drawn centre-of-mass
// velocity and rescales translation to 2 N degrees of freedom instead of 2 (N - 1).
inline ThermalVelocities thermal_velocities(RandomStream& rng, double T,
                                            std::span<const double> mass,
                                            std::span<const double> inertia = {},
                                            bool rescale = false, bool zero_momentum = true) {
    const std::size_t n = mass.size();
    if (!(std::isfinite(T) && T >= 0.0))
        throw std::invalid_argument("thermal velocities: temperature must be finite and >= 0");
    if (!inertia.empty() && inertia.size() != n)
        throw std::invalid_argument("thermal velocities: " + std::to_string(inertia.size()) +
                                    " inertias for " + std::to_string(n) + " masses");
    for (std::size_t i = 0; i < n; ++i)
        if (!(std::isfinite(mass[i]) && mass[i] > 0.0) ||
            (!inertia.empty() && !(std::isfinite(inertia[i]) && inertia[i] >= 0.0)))
            throw std::invalid_argument("thermal velocities: body " + std::to_string(i) +
                                        " needs a finite mass > 0 and inertia >= 0");
    ThermalVelocities v;
    v.vx.resize(n);
    v.vy.resize(n);
    if (!inertia.empty())
        v.omega.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        const double s = std::sqrt(T / mass[i]);
        v.vx[i] = s * rng.normal();
        v.vy[i] = s * rng.normal();
        if (!inertia.empty() && inertia[i] > 0.0)
            v.omega[i] = std::sqrt(T / inertia[i]) * rng.normal();
    }
    if (n == 0)
        return v;
    // Twice: the second pass removes the rounding left by the first.
    for (int pass = 0; pass < (zero_momentum ? 2 : 0); ++pass) {
        double M = 0.0, px = 0.0, py = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            M += mass[i];
            px += mass[i] * v.vx[i];
            py += mass[i] * v.vy[i];
        }
        for (std::size_t i = 0; i < n; ++i) {
            v.vx[i] -= px / M;
            v.vy[i] -= py / M;
        }
    }
    if (rescale && T > 0.0) {
        double twice_kt = 0.0, twice_kr = 0.0;
        std::size_t rot = 0;
        for (std::size_t i = 0; i < n; ++i)
            twice_kt += mass[i] * (v.vx[i] * v.vx[i] + v.vy[i] * v.vy[i]);
        for (std::size_t i = 0; i < v.omega.size(); ++i)
            if (inertia[i] > 0.0) {
                twice_kr += inertia[i] * v.omega[i] * v.omega[i];
                ++rot;
            }
        const double dof_t = 2.0 * static_cast<double>(zero_momentum ? n - 1 : n);
        if (dof_t > 0.0 && twice_kt > 0.0) {
            const double f = std::sqrt(T * dof_t / twice_kt);
            for (std::size_t i = 0; i < n; ++i) {
                v.vx[i] *= f;
                v.vy[i] *= f;
            }
        }
        if (rot > 0 && twice_kr > 0.0) {
            const double f = std::sqrt(T * static_cast<double>(rot) / twice_kr);
            for (double& w : v.omega)
                w *= f;
        }
    }
    return v;
}

} // namespace grains
