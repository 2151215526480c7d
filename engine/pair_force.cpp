#include "pair_force.hpp"

#include <array>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace grains {

namespace {

// The kernel for one law: the law is resolved here, once per box, not per call.
template <class Law, bool W, bool X, bool Y, bool E, bool A, bool U>
void law_kernel(State& st, const VerletList& list, const PairLaw& law, const Exec& ex,
                KernelScratch& scratch, ForceTotals* totals, const StepKick* kick) {
    evaluate_forces<Law, W, X, Y, E, A, U>(st, list, Law{law.eps}, ex, scratch, totals, kick);
}

template <class Law, bool W, bool X, bool Y> PairKernels kernels_for(const char* name) {
    PairKernels k;
    k.name = name;
    auto fill = [&](auto absolute, auto uniform) {
        constexpr bool A = decltype(absolute)::value, U = decltype(uniform)::value;
        k.forces[A][U] = &law_kernel<Law, W, X, Y, false, A, U>;
        k.totals[A][U] = &law_kernel<Law, W, X, Y, true, A, U>;
    };
    fill(std::false_type{}, std::false_type{});
    fill(std::false_type{}, std::true_type{});
    fill(std::true_type{}, std::false_type{});
    fill(std::true_type{}, std::true_type{});
    return k;
}

// "pair<LAW,walls=..,px=..,py=..>" for the four boxes, built once per law.
template <class Law>
const std::array<std::string, 4> kernel_names = {
    std::string("pair<") + Law::name + ",walls=true,px=true,py=false>",
    std::string("pair<") + Law::name + ",walls=false,px=true,py=true>",
    std::string("pair<") + Law::name + ",walls=true,px=false,py=false>",
    std::string("pair<") + Law::name + ",walls=false,px=false,py=true>"};

} // namespace

void PairForce::select(const Box& box) {
    const bool walls = box.has_walls(), px = box.periodic_x, py = box.periodic_y;
    walls_ = walls;
    // The boxes a scene can have, for each law; each entry is a separately compiled set of loops.
    law_.visit([&]<class Law>(const Law&) {
        if (walls && px && !py)
            k_ = kernels_for<Law, true, true, false>(kernel_names<Law>[0].c_str());
        else if (!walls && px && py)
            k_ = kernels_for<Law, false, true, true>(kernel_names<Law>[1].c_str());
        else if (walls && !px && !py)
            k_ = kernels_for<Law, true, false, false>(kernel_names<Law>[2].c_str());
        else if (!walls && !px && py)
            k_ = kernels_for<Law, false, false, true>(kernel_names<Law>[3].c_str());
        else
            throw std::logic_error("no pair kernel for this combination of boundaries");
    });
}

} // namespace grains
