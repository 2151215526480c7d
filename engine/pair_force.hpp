#pragma once
// The pair force over a Verlet neighbour list, with the wall force fused into the same pass over
// grains. Its kernels (walls, periodic directions) are chosen once per box from one table, in two
// flavours: forces only, and forces with energy, virial and contact counts (sampled steps); each
// call then picks the variant that leaves out reference positions or diameters the scene lacks.
#include <cstddef>

#include "exec.hpp"
#include "force_kernel.hpp"
#include "model/linear_spring.hpp"
#include "state.hpp"
#include "verlet_list.hpp"

namespace grains {

using PairKernel = void (*)(State&, const VerletList&, const LinearSpring&, const Exec&,
                            KernelScratch&, ForceTotals*, const StepKick*);

// One box's loops, indexed [absolute positions][uniform diameter].
struct PairKernels {
    PairKernel forces[2][2] = {}, totals[2][2] = {};
    const char* name = "";
};

class PairForce {
  public:
    PairForce(const LinearSpring& law, double skin) : law_(law), list_(skin) {}

    // Picks the kernels for this box; throws std::logic_error for a box no kernel serves.
    void select(const Box& box);
    const char* kernel_name() const { return k_.name; }
    // The variant the next call runs (the list must be current).
    KernelVariant variant(const State& st) const {
        return {st.absolute_positions, list_.uniform_diameter() > 0.0};
    }
    bool walls() const { return walls_; }

    // Forces into st.fx, st.fy over the current list (the caller keeps the list fresh).
    // With `kick`, each block's velocities also get the step's kicks (see StepKick).
    void compute(State& st, const Exec& ex, const StepKick* kick = nullptr) {
        const KernelVariant v = variant(st);
        k_.forces[v.absolute][v.uniform](st, list_, law_, ex, scratch_, nullptr, kick);
    }
    void compute_with_totals(State& st, const Exec& ex, ForceTotals& t) {
        const KernelVariant v = variant(st);
        k_.totals[v.absolute][v.uniform](st, list_, law_, ex, scratch_, &t, nullptr);
    }

    const LinearSpring& law() const { return law_; }
    VerletList& list() { return list_; }
    const VerletList& list() const { return list_; }

  private:
    LinearSpring law_;
    VerletList list_;
    KernelScratch scratch_;
    PairKernels k_;
    bool walls_ = false;
};

} // namespace grains
