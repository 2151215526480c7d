#pragma once
// The pair force over a Verlet neighbour list, with the wall force fused into the same pass over
// grains. Its kernels (walls, periodic directions) are chosen once per box from one table, in two
// flavours: forces only, and forces with energy, virial and contact counts (sampled steps), for
// the scene's pair law; each call then picks the variant that leaves out reference positions or
// diameters the scene lacks, and counts which pass ran.
#include <cstddef>

#include "exec.hpp"
#include "force_kernel.hpp"
#include "model/pair_law.hpp"
#include "state.hpp"
#include "timings.hpp"
#include "verlet_list.hpp"

namespace grains {

using PairKernel = void (*)(State&, const VerletList&, const PairLaw&, const Exec&, KernelScratch&,
                            ForceTotals*, const StepKick*);

// One box's loops, indexed [absolute positions][uniform diameter].
struct PairKernels {
    PairKernel forces[2][2] = {}, totals[2][2] = {};
    const char* name = "";
};

class PairForce {
  public:
    PairForce(const PairLaw& law, double skin) : law_(law), list_(skin) {}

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
        scratch_.simd_ran = false;
        k_.forces[v.absolute][v.uniform](st, list_, law_, ex, scratch_, nullptr, kick);
        count_pass();
    }
    void compute_with_totals(State& st, const Exec& ex, ForceTotals& t) {
        const KernelVariant v = variant(st);
        scratch_.simd_ran = false;
        k_.totals[v.absolute][v.uniform](st, list_, law_, ex, scratch_, &t, nullptr);
        count_pass();
    }
    // The passes the calls so far ran (the kernel sets scratch.simd_ran when it takes SIMD).
    const KernelCounts& counts() const { return counts_; }

    const PairLaw& law() const { return law_; }
    VerletList& list() { return list_; }
    const VerletList& list() const { return list_; }

  private:
    void count_pass() {
        ++counts_.at(law_.kind,
                     scratch_.simd_ran ? ForcePass::pair_avx512 : ForcePass::pair_scalar);
    }

    PairLaw law_;
    VerletList list_;
    KernelScratch scratch_;
    PairKernels k_;
    KernelCounts counts_;
    bool walls_ = false;
};

} // namespace grains
