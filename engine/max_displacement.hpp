#pragma once
// The largest squared displacement of a pass, kept as the largest bit pattern: for d2 >= 0
// the order of the bits is the order of the values, and every infinity or NaN (either sign)
// lies above every finite value, so one unsigned max both finds the largest and flags anything
// non-finite, and vectorises where a running floating-point sum could not.
#include <bit>
#include <cstdint>
#include <limits>

namespace grains {

class MaxDisplacement2 {
  public:
    void add(double d2) {
        const std::uint64_t b = std::bit_cast<std::uint64_t>(d2);
        bits_ = b > bits_ ? b : bits_;
    }
    // Merges another pass's maximum (its bits()).
    void add_bits(std::uint64_t b) { bits_ = b > bits_ ? b : bits_; }
    std::uint64_t bits() const { return bits_; }
    // +inf when any value was infinite or NaN.
    double value() const {
        return bits_ >= finite_limit ? std::numeric_limits<double>::infinity()
                                     : std::bit_cast<double>(bits_);
    }

  private:
    static constexpr std::uint64_t finite_limit = 0x7FF0000000000000ull; // +inf
    std::uint64_t bits_ = 0;
};

} // namespace grains
