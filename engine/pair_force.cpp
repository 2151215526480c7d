#include "pair_force.hpp"

#include <stdexcept>
#include <type_traits>

namespace grains {

namespace {

template <bool W, bool X, bool Y> PairKernels kernels_for(const char* name) {
    PairKernels k;
    k.name = name;
    auto fill = [&](auto absolute, auto uniform) {
        constexpr bool A = decltype(absolute)::value, U = decltype(uniform)::value;
        k.forces[A][U] = &evaluate_forces<LinearSpring, W, X, Y, false, A, U>;
        k.totals[A][U] = &evaluate_forces<LinearSpring, W, X, Y, true, A, U>;
    };
    fill(std::false_type{}, std::false_type{});
    fill(std::false_type{}, std::true_type{});
    fill(std::true_type{}, std::false_type{});
    fill(std::true_type{}, std::true_type{});
    return k;
}

} // namespace

void PairForce::select(const Box& box) {
    const bool walls = box.has_walls(), px = box.periodic_x, py = box.periodic_y;
    walls_ = walls;
    // The boxes a scene can have; each entry is a separately compiled set of loops.
    if (walls && px && !py)
        k_ = kernels_for<true, true, false>("pair<walls=true,px=true,py=false>");
    else if (!walls && px && py)
        k_ = kernels_for<false, true, true>("pair<walls=false,px=true,py=true>");
    else if (walls && !px && !py)
        k_ = kernels_for<true, false, false>("pair<walls=true,px=false,py=false>");
    else if (!walls && !px && py)
        k_ = kernels_for<false, false, true>("pair<walls=false,px=false,py=true>");
    else
        throw std::logic_error("no pair kernel for this combination of boundaries");
}

} // namespace grains
