#pragma once
// The friction and noise of a Langevin piston (Feller, Zhang, Pastor and Brooks, J. Chem. Phys.
// 103, 4613 (1995)) on one rate of mass W over a half step h: rate *= exp(-gamma h / W), then
// + sqrt(k_B T / W (1 - exp(-2 gamma h / W))) xi, the exact Ornstein-Uhlenbeck update, so the
// rate's variance relaxes to k_B T / W for any h. xi comes from a Philox stream keyed on
// (seed, stream, step, half, lane): the same bits for any thread count.
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "random_stream.hpp"

namespace grains {

class PistonNoise {
  public:
    PistonNoise() = default;
    PistonNoise(double mass, double damping, double temperature, double hdt, std::uint64_t seed,
                std::uint64_t stream)
        : damp_(std::exp(-damping * hdt / mass)), seed_(seed), stream_(stream) {
        if (!(temperature >= 0.0) || !std::isfinite(temperature))
            throw std::invalid_argument("a piston's temperature must be >= 0 and finite");
        sd_ = temperature > 0.0 ? std::sqrt(temperature / mass * (1.0 - damp_ * damp_)) : 0.0;
    }
    double damp() const { return damp_; }
    // The rate after the friction (and the noise, at a temperature) of one half step.
    double apply(double rate, long step, std::uint64_t half, std::uint64_t lane = 0) const {
        rate *= damp_;
        if (sd_ > 0.0) {
            RandomStream rng(StreamKey{seed_, stream_, static_cast<std::uint64_t>(step),
                                       2 * lane + half, kPurpose});
            rate += sd_ * rng.normal();
        }
        return rate;
    }

  private:
    static constexpr std::uint64_t kPurpose = 0x50495354; // "PIST": apart from other streams
    double damp_ = 1.0, sd_ = 0.0;
    std::uint64_t seed_ = 0, stream_ = 0;
};

} // namespace grains
