#include "fixed_network.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "model/contacts.hpp"
#include "model/walls.hpp"
#include "network_pass_avx512.hpp"

namespace grains {

namespace {

// Pair forces of a list of pairs (no scatter, so the loop vectorises); a free function on raw
// pointers because GCC does not vectorise the gathers through member data.
template <class Law>
void network_pair_forces(const Law law, std::size_t np, const std::uint32_t* __restrict pi,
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

// Each grain's sum over its slots, in slot order, for all grains at once (vectorised across
// grains: the sums of one grain keep their order, so the bits are those of a sum per grain).
void network_grain_sums(std::size_t deg, std::size_t n_pad, const std::uint32_t* __restrict pair,
                        const double* __restrict sign, const double* __restrict pfx,
                        const double* __restrict pfy, double* __restrict ax,
                        double* __restrict ay) {
    for (std::size_t i = 0; i < n_pad; ++i)
        ax[i] = ay[i] = 0.0;
    for (std::size_t e = 0; e < deg; ++e) {
        const std::uint32_t* __restrict pe = pair + e * n_pad;
        const double* __restrict se = sign + e * n_pad;
        for (std::size_t i = 0; i < n_pad; ++i) {
            ax[i] += se[i] * pfx[pe[i]];
            ay[i] += se[i] * pfy[pe[i]];
        }
    }
}

// Each wall contact's force, before it is added (vectorised: no store to fy here).
template <class Law>
void network_wall_forces(const Law law, std::size_t nw, const double Ly,
                         const std::uint32_t* __restrict g, const double* __restrict normal,
                         const double* __restrict s, const double* __restrict yr,
                         const double* __restrict uy, double* __restrict wf) {
    for (std::size_t w = 0; w < nw; ++w) {
        // 2 (0 + y) = 2 y at the bottom, 2 (Ly + -y) = 2 (Ly - y) at the top, exactly
        // ((1 - normal) / 2 is exactly 0 at the bottom and 1 at the top).
        const double top = 0.5 * (1.0 - normal[w]);
        const double gap = 2.0 * (top * Ly + normal[w] * (yr[g[w]] + uy[g[w]]));
        wf[w] = normal[w] * law.force(gap, s[w]);
    }
}

} // namespace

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
    double* __restrict fx = st.fx.data();
    double* __restrict fy = st.fy.data();
    bool simd = false;
#if GRAINS_NETWORK_PASS_AVX512
    if constexpr (Law::has_simd_pass) {
        simd = !slot_partner_.empty();
        if (simd)
            network_slot_forces_avx512(law, n, n_pad_, degree_, slot_partner_.data(),
                                       slot_dxr_.data(), slot_dyr_.data(), slot_s_.data(), ux, uy,
                                       fx, fy);
    }
#endif
    ++counts_.at(law_index_v<Law>, simd ? ForcePass::network_avx512 : ForcePass::network_scalar);
    if (!simd) {
        // Pair forces, then the same additions in the same (pair) order as scattering +f to i
        // and -f to j; the padding adds +0, which leaves every sum's bits alone (a sum from +0
        // is never -0).
        network_pair_forces(law, np, pi, pj, dxr, dyr, s, ux, uy, pfx, pfy);
        network_grain_sums(degree_, n_pad_, slot_pair_.data(), slot_sign_.data(), pfx, pfy,
                           sum_x_.data(), sum_y_.data());
        for (std::size_t i = 0; i < n; ++i) {
            fx[i] = sum_x_[i];
            fy[i] = sum_y_[i];
        }
    }
    if constexpr (Walls) {
        const std::size_t nw = wall_grain_.size();
        const std::uint32_t* g = wall_grain_.data();
        double* wf = wall_force_.data();
        network_wall_forces(law, nw, st.box.Ly, g, wall_normal_.data(), wall_s_.data(),
                            st.yr.data(), uy, wf);
        for (std::size_t w = 0; w < nw; ++w)
            fy[g[w]] += wf[w];
    }
}

template <class Law, bool Walls> void FixedNetwork::law_forces(State& st, const PairLaw& law) {
    forces<Law, Walls>(st, Law{law.eps});
}

void FixedNetwork::build(const State& st, const VerletList& list) {
    pi_.clear();
    pj_.clear();
    dxr_.clear();
    dyr_.clear();
    s_.clear();
    wall_grain_.clear();
    wall_normal_.clear();
    wall_s_.clear();
    margin_ = std::numeric_limits<double>::infinity();
    const Box& box = st.box;
    for (std::size_t i = 0; i < st.size(); ++i) {
        for (std::size_t k = 0; k < list.count(i); ++k) {
            const std::size_t j = list.neighbour(i, k);
            if (j <= i)
                continue;
            // Reference separation with its image, kept apart from the displacements.
            const double dxr =
                box.image_dx((st.xr[i] + st.ux[i]) - (st.xr[j] + st.ux[j])) - (st.ux[i] - st.ux[j]);
            const double dyr =
                box.image_dy((st.yr[i] + st.uy[i]) - (st.yr[j] + st.uy[j])) - (st.uy[i] - st.uy[j]);
            const double dx = dxr + (st.ux[i] - st.ux[j]), dy = dyr + (st.uy[i] - st.uy[j]);
            const double r = std::sqrt(dx * dx + dy * dy);
            const double s = 0.5 * (st.diameter[i] + st.diameter[j]);
            margin_ = std::min(margin_, std::abs(s - r)); // overlap of a contact or gap of a pair
            if (r < s) {
                pi_.push_back(static_cast<std::uint32_t>(i));
                pj_.push_back(static_cast<std::uint32_t>(j));
                dxr_.push_back(dxr);
                dyr_.push_back(dyr);
                s_.push_back(s);
            }
        }
        if (box.has_walls()) {
            const double y = st.yr[i] + st.uy[i], d = st.diameter[i];
            for (const double gap : {2.0 * y, 2.0 * (box.Ly - y)})
                margin_ = std::min(margin_, std::abs(d - gap)); // the ghost gap moves 2:1 too
            for_each_wall_contact(box, y, d, [&](const WallContact& w) {
                wall_grain_.push_back(static_cast<std::uint32_t>(i));
                wall_normal_.push_back(w.normal);
                wall_s_.push_back(d);
            });
        }
    }
    // Pairs outside the fresh list are more than a skin apart: no more than the skin of margin.
    margin_ = std::min(margin_, list.skin());
    const std::size_t np = pi_.size(), n = st.size();
    wall_force_.assign(wall_grain_.size(), 0.0);
    pfx_.assign(np + 1, 0.0); // the last is the padding pair: zero force
    pfy_.assign(np + 1, 0.0);
    std::vector<std::uint32_t> deg(n, 0);
    for (std::size_t p = 0; p < np; ++p) {
        ++deg[pi_[p]];
        ++deg[pj_[p]];
    }
    degree_ = n > 0 ? *std::max_element(deg.begin(), deg.end()) : 0;
    n_pad_ = (n + 7) / 8 * 8;
    slot_pair_.assign(n_pad_ * degree_, static_cast<std::uint32_t>(np));
    slot_sign_.assign(n_pad_ * degree_, 1.0);
    sum_x_.assign(n_pad_, 0.0);
    sum_y_.assign(n_pad_, 0.0);
    std::fill(deg.begin(), deg.end(), 0);
    for (std::size_t p = 0; p < np; ++p) { // pair order within each grain's slots
        for (const auto& [g, sgn] : {std::pair{pi_[p], 1.0}, std::pair{pj_[p], -1.0}}) {
            const std::size_t e = deg[g]++ * n_pad_ + g;
            slot_pair_[e] = static_cast<std::uint32_t>(p);
            slot_sign_[e] = sgn;
        }
    }
    slot_partner_.clear();
    slot_dxr_.clear();
    slot_dyr_.clear();
    slot_s_.clear();
#if GRAINS_NETWORK_PASS_AVX512
    if (n <= RegisterTable32::capacity) {
        const std::size_t m = n_pad_ * degree_;
        slot_partner_.resize(m);
        slot_dxr_.assign(m, 1.0); // padding: the grain itself at (1, 0), contact distance 1
        slot_dyr_.assign(m, 0.0);
        slot_s_.assign(m, 1.0);
        for (std::size_t e = 0; e < m; ++e) {
            const std::size_t g = e % n_pad_, p = slot_pair_[e];
            slot_partner_[e] = g;
            if (p == np)
                continue;
            const bool from_i = slot_sign_[e] > 0.0; // seen from j: the negated separation
            slot_partner_[e] = from_i ? pj_[p] : pi_[p];
            slot_dxr_[e] = from_i ? dxr_[p] : -dxr_[p];
            slot_dyr_[e] = from_i ? dyr_[p] : -dyr_[p];
            slot_s_[e] = s_[p];
        }
    }
#endif
    ux_build_ = st.ux;
    uy_build_ = st.uy;
}

std::pair<long, long> FixedNetwork::find_missed_contact(const State& st) const {
    const Snapshot s = st.snapshot();
    std::pair<long, long> missed =
        first_unlisted_pair_contact(s, [&](std::size_t i, std::size_t j) {
            if (!st.bodies.body_of.empty() && st.bodies.body_of[i] == st.bodies.body_of[j])
                return true; // sites of one body: excluded, not missed
            for (std::size_t p = 0; p < pi_.size(); ++p)
                if ((pi_[p] == i && pj_[p] == j) || (pi_[p] == j && pj_[p] == i))
                    return true;
            return false;
        });
    for_each_wall_contact(s, [&](std::size_t i, const WallContact& w) {
        if (missed.first >= 0)
            return;
        bool found = false;
        for (std::size_t k = 0; k < wall_grain_.size() && !found; ++k)
            found = wall_grain_[k] == i && wall_normal_[k] == w.normal;
        if (!found)
            missed = {static_cast<long>(i), -1};
    });
    return missed;
}

void FixedNetwork::select(const Box& box, const PairLaw& law) {
    law_ = law;
    law.visit([&]<class Law>(const Law&) {
        kernel_ = box.has_walls() ? &FixedNetwork::law_forces<Law, true>
                                  : &FixedNetwork::law_forces<Law, false>;
    });
}

} // namespace grains
