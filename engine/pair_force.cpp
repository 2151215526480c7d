#include "pair_force.hpp"

#include <stdexcept>

namespace grains {

void PairForce::select(const Box& box) {
    const bool walls = box.has_walls(), px = box.periodic_x, py = box.periodic_y;
    walls_ = walls;
    // The boxes a scene can have; each entry is a separately compiled loop.
#define GRAINS_PAIR_KERNEL(W, X, Y)                                                                \
    if (walls == W && px == X && py == Y) {                                                        \
        forces_ = &evaluate_forces<LinearSpring, W, X, Y, false>;                                  \
        totals_ = &evaluate_forces<LinearSpring, W, X, Y, true>;                                   \
        name_ = "pair<walls=" #W ",px=" #X ",py=" #Y ">";                                          \
        return;                                                                                    \
    }
    GRAINS_PAIR_KERNEL(true, true, false)
    GRAINS_PAIR_KERNEL(false, true, true)
    GRAINS_PAIR_KERNEL(true, false, false)
    GRAINS_PAIR_KERNEL(false, false, true)
#undef GRAINS_PAIR_KERNEL
    throw std::logic_error("no pair kernel for this combination of boundaries");
}

} // namespace grains
