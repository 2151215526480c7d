#include "fixed_network.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "model/contacts.hpp"
#include "model/walls.hpp"

namespace grains {

void FixedNetwork::build(const State& st, const VerletList& list) {
    pi_.clear();
    pj_.clear();
    dxr_.clear();
    dyr_.clear();
    s_.clear();
    wall_grain_.clear();
    wall_normal_.clear();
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
            });
        }
    }
    // Pairs outside the fresh list are more than a skin apart: no more than the skin of margin.
    margin_ = std::min(margin_, list.skin());
    const std::size_t np = pi_.size(), n = st.size();
    pfx_.assign(np + 1, 0.0); // the last is the padding pair: zero force
    pfy_.assign(np + 1, 0.0);
    std::vector<std::uint32_t> deg(n, 0);
    for (std::size_t p = 0; p < np; ++p) {
        ++deg[pi_[p]];
        ++deg[pj_[p]];
    }
    degree_ = n > 0 ? *std::max_element(deg.begin(), deg.end()) : 0;
    row_pair_.assign(n * degree_, static_cast<std::uint32_t>(np));
    row_sign_.assign(n * degree_, 1.0);
    std::fill(deg.begin(), deg.end(), 0);
    for (std::size_t p = 0; p < np; ++p) { // pair order within each row
        for (const auto& [g, sgn] : {std::pair{pi_[p], 1.0}, std::pair{pj_[p], -1.0}}) {
            const std::size_t e = g * degree_ + deg[g]++;
            row_pair_[e] = static_cast<std::uint32_t>(p);
            row_sign_[e] = sgn;
        }
    }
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

void FixedNetwork::select(const Box& box, const LinearSpring& law) {
    law_ = law;
    kernel_ = box.has_walls() ? &FixedNetwork::forces<LinearSpring, true>
                              : &FixedNetwork::forces<LinearSpring, false>;
}

} // namespace grains
