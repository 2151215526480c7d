#include "fixed_network.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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
    // Pairs farther than the list's skin cannot come into contact before the list itself
    // would be rebuilt; the Verlet criterion (skin/2) bounds the margin too.
    margin_ = std::min(margin_, list.skin());
    pfx_.assign(pi_.size(), 0.0);
    pfy_.assign(pi_.size(), 0.0);
    ux_build_ = st.ux;
    uy_build_ = st.uy;
}

} // namespace grains
