#pragma once
// Full Verlet neighbour list with skin, built from a cell grid. Each grain's
// neighbours are filled in a fixed order, so builds and the force loop are the same for any
// thread count. Stored column-major (entry k of grain i at k * N + i, padded with i itself) so
// the force loop runs over grains in SIMD lanes. Rebuilt when the largest displacement since the
// last build exceeds skin/2.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "exec.hpp"
#include "model/cell_grid.hpp"
#include "state.hpp"

namespace grains {

class VerletList {
  public:
    explicit VerletList(double skin = 0.3) : skin_(skin) {}

    double skin() const { return skin_; }
    void set_skin(double skin) {
        skin_ = skin;
        invalidate();
    }
    void invalidate() { valid_ = false; }
    bool valid() const { return valid_; }

    // Wraps reference positions that left the cell, then rebuilds. Throws NonFiniteState on a
    // non-finite position.
    void build(State& st, const Exec& ex);

    // Largest squared displacement since the last build, or +inf if anything is non-finite.
    double max_displacement2(const State& st, const Exec& ex) const;
    bool needs_rebuild(const State& st, const Exec& ex) const {
        return !valid_ || needs_rebuild_given(max_displacement2(st, ex));
    }
    // With the largest squared displacement already known (the integrator measures it while
    // it drifts; non-finite counts as too large).
    bool needs_rebuild_given(double max_d2) const {
        return !valid_ || !(max_d2 <= 0.25 * skin_ * skin_);
    }
    const double* ux_at_build() const { return ux_build_.data(); }
    const double* uy_at_build() const { return uy_build_.data(); }
    // The largest |ux|, |uy| at the last build (finite: the build refuses non-finite positions).
    double build_scale() const { return build_scale_; }

    // Every touching pair is in the list (brute force over a fresh cell grid). Run after each
    // step in debug builds; returns the first missed pair as {i, j}, or {-1, -1}.
    std::pair<long, long> find_missed_contact(const State& st) const;

    // Column k: the k-th neighbour of every grain (the grain itself where it has fewer).
    const std::uint32_t* column(std::size_t k) const { return &nbr_[k * n_]; }
    std::uint32_t neighbour(std::size_t i, std::size_t k) const { return nbr_[k * n_ + i]; }
    std::uint32_t count(std::size_t i) const { return count_[i]; }
    // Largest neighbour count among grains [b, b + block) of block number b / block.
    static constexpr std::size_t block = 64;
    std::uint32_t block_max(std::size_t blk) const { return block_max_[blk]; }
    std::size_t stride() const { return stride_; }
    // Where the k-th neighbours of the eight grains [8g, 8g + 8) are eight consecutive grains
    // j0 .. j0 + 7, run_starts(k)[g] is j0, else no_run: the SIMD loop then loads them without
    // reading the column or gathering. Kept for lists in index order (absolute positions) only.
    static constexpr std::uint32_t no_run = 0xFFFFFFFFu;
    bool has_runs() const { return !runs_.empty(); }
    // Marks every group no_run, so the SIMD loop gathers everywhere (until the next build): the
    // tests compare the two paths bit for bit.
    void gather_every_group() { std::fill(runs_.begin(), runs_.end(), no_run); }
    const std::uint32_t* run_starts(std::size_t k) const { return &runs_[k * ((n_ + 7) / 8)]; }
    // The diameter every grain had at the last build (0 when they differ): a force loop for
    // one size need not read diameters. Diameters change only with a rebuild.
    double uniform_diameter() const { return uniform_diameter_; }
    std::size_t builds() const { return builds_; }
    // For a box with walls as at the last build: whether some grain of block blk may touch a
    // wall before the next build (nullptr where that is not known: no walls, or Ly changed).
    const std::uint8_t* wall_blocks(const Box& box) const {
        return wall_blocks_.empty() || box.periodic_y || box.Ly != walls_Ly_ ? nullptr
                                                                             : wall_blocks_.data();
    }
    std::size_t bytes() const;
    double build_seconds() const { return build_seconds_; }

  private:
    double skin_;
    bool valid_ = false;
    double uniform_diameter_ = 0.0;
    std::size_t stride_ = 0;
    std::size_t builds_ = 0;
    double build_seconds_ = 0.0;
    CellGrid grid_;
    std::size_t n_ = 0;
    std::vector<std::uint32_t> nbr_, count_, block_max_, runs_;
    AlignedVector<double> ux_build_, uy_build_;
    double build_scale_ = 0.0;
    std::vector<std::uint8_t> wall_blocks_;
    double walls_Ly_ = 0.0;
    mutable std::vector<double> chunk_max_; // scratch of max_displacement2
    std::vector<std::size_t> chunk_need_;
};

} // namespace grains
