#pragma once
// A fixed contact network: where the contacts cannot change (small-amplitude
// drive of a relaxed packing), the force loop runs over the contacting pairs and wall contacts
// only, each pair once (Newton's third law), with the pair's reference separation stored once,
// so no neighbour search, no contact test and no minimum image per step. The network stays
// valid while no grain has moved more than half the smallest margin (the smallest overlap of a
// contact, or gap of a near pair, at build time); beyond it the simulation falls back to the
// Verlet list.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "aligned_vector.hpp"
#include "model/pair_law.hpp"
#include "state.hpp"
#include "timings.hpp"
#include "verlet_list.hpp"

namespace grains {

class FixedNetwork {
  public:
    // Contacts of the current state, and the margin to the nearest change of contact state
    // among all pairs of the Verlet list and all grain-wall distances. The list must be fresh
    // (built at the current positions): pairs outside it are then at least a skin apart.
    void build(const State& st, const VerletList& list);

    // Every touching pair and wall contact of st is in the network (brute force over a cell
    // grid); returns the first one missed as {i, j} (j = -1 for a wall), or {-1, -1}.
    std::pair<long, long> find_missed_contact(const State& st) const;

    bool valid_for(double max_d2_since_build) const {
        return max_d2_since_build < 0.25 * margin_ * margin_;
    }
    double margin() const { return margin_; }
    std::size_t pairs() const { return pi_.size(); }
    std::size_t wall_contacts() const { return wall_grain_.size(); }
    const double* ux_at_build() const { return ux_build_.data(); }
    const double* uy_at_build() const { return uy_build_.data(); }

    // Forces of the network into st.fx, st.fy (serial; fixed order: thread-count independent).
    // The sums are those of adding each pair's +f to i and -f to j in pair order, then the wall
    // forces in contact order.
    template <class Law, bool Walls> void forces(State& st, const Law& law);

    // Pair p: grains i < j, the separation of i from j at zero displacement, contact distance.
    struct Pair {
        std::uint32_t i, j;
        double dxr, dyr, s;
    };
    Pair pair(std::size_t p) const { return {pi_[p], pj_[p], dxr_[p], dyr_[p], s_[p]}; }
    // Whether the forces take the SIMD pass for small networks (registers, no gathers).
    bool simd_pass() const { return !slot_partner_.empty(); }

    // The kernel (with or without walls) chosen once for the box; compute() runs it.
    void select(const Box& box, const PairLaw& law);
    void compute(State& st) { (this->*kernel_)(st, law_); }
    // The passes the calls so far ran.
    const KernelCounts& counts() const { return counts_; }

  private:
    template <class Law, bool Walls> void law_forces(State& st, const PairLaw& law);
    using Kernel = void (FixedNetwork::*)(State&, const PairLaw&);
    Kernel kernel_ = &FixedNetwork::law_forces<LinearSpring, false>;
    PairLaw law_;
    KernelCounts counts_;
    std::vector<std::uint32_t> pi_, pj_;
    std::vector<double> dxr_, dyr_, s_; // reference separation (image included), contact distance
    std::vector<double> pfx_, pfy_;     // per-pair force scratch
    // Each grain's pairs in pair order with the sign of their force on it, every row padded to
    // the largest degree with a pair whose force is zero, stored column by column (slot e of
    // grains 0..n_pad-1 together): the sums run across grains, eight at a time, with no scatter
    // whose stores the next loads wait for and no mispredicted row ends.
    std::size_t degree_ = 0, n_pad_ = 0;
    std::vector<std::uint32_t> slot_pair_;
    std::vector<double> slot_sign_;
    std::vector<double> sum_x_, sum_y_; // per-grain sums, n_pad_ long
    // Each slot seen from its grain, for the SIMD pass of small networks (empty otherwise).
    AlignedVector<std::uint64_t> slot_partner_;
    AlignedVector<double> slot_dxr_, slot_dyr_, slot_s_;
    std::vector<std::uint32_t> wall_grain_;
    std::vector<double> wall_normal_;
    std::vector<double> wall_s_;     // the grain's diameter at the build
    std::vector<double> wall_force_; // each wall contact's force, before it is added
    AlignedVector<double> ux_build_, uy_build_;
    double margin_ = 0.0;
};

} // namespace grains
