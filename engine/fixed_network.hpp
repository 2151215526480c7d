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

#include "model/linear_spring.hpp"
#include "state.hpp"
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
    template <class Law, bool Walls> void forces(State& st, const Law& law);

    // The kernel (with or without walls) chosen once for the box; compute() runs it.
    void select(const Box& box, const LinearSpring& law);
    void compute(State& st) { (this->*kernel_)(st, law_); }

  private:
    using Kernel = void (FixedNetwork::*)(State&, const LinearSpring&);
    Kernel kernel_ = &FixedNetwork::forces<LinearSpring, false>;
    LinearSpring law_;
    std::vector<std::uint32_t> pi_, pj_;
    std::vector<double> dxr_, dyr_, s_; // reference separation (image included), contact distance
    std::vector<double> pfx_, pfy_;     // per-pair force scratch
    // Each grain's pairs in pair order with the sign of their force on it, every row padded to
    // the largest degree with a pair whose force is zero: the sum per grain is a gather of fixed
    // length (no scatter whose stores the next loads wait for, no mispredicted row ends).
    std::size_t degree_ = 0;
    std::vector<std::uint32_t> row_pair_;
    std::vector<double> row_sign_;
    std::vector<std::uint32_t> wall_grain_;
    std::vector<double> wall_normal_;
    std::vector<double> ux_build_, uy_build_;
    double margin_ = 0.0;
};

// Pair forces of a list of pairs (no scatter, so the loop vectorises); a free function on raw
// pointers because GCC does not vectorise the gathers through member data.
template <class Law>
inline void network_pair_forces(const Law law, std::size_t np, const std::uint32_t* __restrict pi,
                                const std::uint32_t* __restrict pj, const double* __restrict dxr,
                                const double* __restrict dyr, const double* __restrict s,
                                const double* __restrict ux, const double* __restrict uy,
                                double* __restrict pfx, double* __restrict pfy) {
    for (std::size_t p = 0; p < np; ++p) {
        const std::uint32_t i = pi[p], j = pj[p];
        const double dx = dxr[p] + (ux[i] - ux[j]);
        const double dy = dyr[p] + (uy[i] - uy[j]);
        const double r = std::sqrt(dx * dx + dy * dy);
        const double f = law.force_divr(r, s[p]);
        pfx[p] = f * dx;
        pfy[p] = f * dy;
    }
}

template <class Law, bool Walls> void FixedNetwork::forces(State& st, const Law& law_ref) {
    const Law law = law_ref; // a local copy: stores cannot alias its parameters
    const std::size_t np = pi_.size(), n = st.size();
    const double* __restrict ux = st.ux.data();
    const double* __restrict uy = st.uy.data();
    const std::uint32_t* __restrict pi = pi_.data();
    const std::uint32_t* __restrict pj = pj_.data();
    const double* __restrict dxr = dxr_.data();
    const double* __restrict dyr = dyr_.data();
    const double* __restrict s = s_.data();
    double* __restrict pfx = pfx_.data();
    double* __restrict pfy = pfy_.data();
    // Pair forces, then accumulation in pair order.
    network_pair_forces(law, np, pi, pj, dxr, dyr, s, ux, uy, pfx, pfy);
    double* __restrict fx = st.fx.data();
    double* __restrict fy = st.fy.data();
    // The same additions in the same (pair) order as scattering +f to i and -f to j; the
    // padding adds +0, which leaves every sum's bits alone (a sum from +0 is never -0).
    const std::uint32_t* __restrict pair = row_pair_.data();
    const double* __restrict sign = row_sign_.data();
    const std::size_t deg = degree_;
    for (std::size_t i = 0; i < n; ++i) {
        double ax = 0.0, ay = 0.0;
        for (std::size_t e = i * deg; e < (i + 1) * deg; ++e) {
            ax += sign[e] * pfx[pair[e]];
            ay += sign[e] * pfy[pair[e]];
        }
        fx[i] = ax;
        fy[i] = ay;
    }
    if constexpr (Walls) {
        for (std::size_t w = 0; w < wall_grain_.size(); ++w) {
            const std::uint32_t g = wall_grain_[w];
            const double y = st.yr[g] + st.uy[g];
            const double gap = wall_normal_[w] > 0 ? 2.0 * y : 2.0 * (st.box.Ly - y);
            fy[g] += wall_normal_[w] * law.force(gap, st.diameter[g]);
        }
    }
}

} // namespace grains
