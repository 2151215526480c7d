#pragma once
// The body layer over the State's sites: which sites form one rigid composite body (a core and
// its knobs), the body's orientation, spin and moment of inertia, and each site's body-frame
// offset. The body's position, velocity and mass are its core site's (x, y, vx, vy, inverse
// mass), so translation reuses the State's precise reference + displacement split; the knob
// sites are massless (inverse mass +inf) and placed from the pose. Plain disks are not bodies
// here: they stay ordinary grains with no angle and no per-site body work.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace grains {

struct RigidBodies {
    // Per composite body: sites [first, first + count), the core first.
    std::vector<std::uint32_t> first, count;
    std::vector<double> theta, omega, inertia; // theta changes only with place_body_sites
    std::vector<double> cos_theta, sin_theta;  // of theta at the last placement of the sites
    std::vector<double> fx, fy, torque;        // summed from the site forces (sum_body_forces)
    // Per site; empty when there are no composite bodies.
    std::vector<std::uint32_t> body_of; // equal ids: same body (plain disks: their own id)
    std::vector<double> ox, oy;         // body-frame offset from the core (zero for cores)

    std::size_t size() const { return first.size(); }
    bool empty() const { return first.empty(); }
    // Sites that belong to composite bodies (cores and knobs).
    std::size_t sites() const {
        std::size_t s = 0;
        for (std::uint32_t c : count)
            s += c;
        return s;
    }
    std::size_t bytes() const {
        return sizeof(std::uint32_t) * (first.capacity() + count.capacity() + body_of.capacity()) +
               sizeof(double) * (theta.capacity() + omega.capacity() + inertia.capacity() +
                                 fx.capacity() + fy.capacity() + torque.capacity() + ox.capacity() +
                                 oy.capacity() + cos_theta.capacity() + sin_theta.capacity());
    }
};

} // namespace grains
