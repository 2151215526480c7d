#pragma once
// Full Verlet neighbour list with skin, built from a cell grid (SPEC section 4). Each grain owns
// one row of fixed stride, filled in a fixed order, so builds and the force loop are the same for
// any thread count. Rebuilt when the largest displacement since the last build exceeds skin/2.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "model/cell_grid.hpp"
#include "parallel.hpp"
#include "state.hpp"

namespace grains {

class VerletList {
  public:
    explicit VerletList(double skin = 0.3) : skin_(skin) {}

    double skin() const { return skin_; }
    void set_skin(double skin) { skin_ = skin; invalidate(); }
    void invalidate() { valid_ = false; }
    bool valid() const { return valid_; }

    // Wraps reference positions that left the cell, then rebuilds. Throws NonFiniteState on a
    // non-finite position.
    void build(State& st, const Exec& ex);

    // Largest squared displacement since the last build, or +inf if anything is non-finite.
    double max_displacement2(const State& st, const Exec& ex) const;
    bool needs_rebuild(const State& st, const Exec& ex) const {
        return !valid_ || !(max_displacement2(st, ex) <= 0.25 * skin_ * skin_);
    }

    // Every touching pair is in the list (brute force over a fresh cell grid). Run after each
    // step in debug builds; returns the first missed pair as {i, j}, or {-1, -1}.
    std::pair<long, long> find_missed_contact(const State& st) const;

    const std::uint32_t* row(std::size_t i) const { return &nbr_[i * stride_]; }
    std::uint32_t count(std::size_t i) const { return count_[i]; }
    std::size_t stride() const { return stride_; }
    std::size_t builds() const { return builds_; }
    std::size_t bytes() const;
    double build_seconds() const { return build_seconds_; }

  private:
    double skin_;
    bool valid_ = false;
    std::size_t stride_ = 0;
    std::size_t builds_ = 0;
    double build_seconds_ = 0.0;
    CellGrid grid_;
    std::vector<std::uint32_t> nbr_, count_;
    std::vector<double> ux_build_, uy_build_;
    std::vector<double> chunk_max_;
    std::vector<std::size_t> chunk_need_;
};

} // namespace grains
