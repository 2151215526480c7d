#pragma once
// The pair force over a Verlet neighbour list, with the wall force fused into the same pass over
// grains. Its kernel (walls, periodic directions) is chosen once per box from one table, in two
// flavours: forces only, and forces with energy, virial and contact counts (sampled steps).
#include <cstddef>

#include "exec.hpp"
#include "force_kernel.hpp"
#include "model/linear_spring.hpp"
#include "state.hpp"
#include "verlet_list.hpp"

namespace grains {

class PairForce {
  public:
    PairForce(const LinearSpring& law, double skin) : law_(law), list_(skin) {}

    // Picks the kernels for this box; throws std::logic_error for a box no kernel serves.
    void select(const Box& box);
    const char* kernel_name() const { return name_; }
    bool walls() const { return walls_; }

    // Forces into st.fx, st.fy over the current list (the caller keeps the list fresh).
    void compute(State& st, const Exec& ex) { forces_(st, list_, law_, ex, scratch_, nullptr); }
    void compute_with_totals(State& st, const Exec& ex, ForceTotals& t) {
        totals_(st, list_, law_, ex, scratch_, &t);
    }

    const LinearSpring& law() const { return law_; }
    VerletList& list() { return list_; }
    const VerletList& list() const { return list_; }

  private:
    using Kernel = void (*)(State&, const VerletList&, const LinearSpring&, const Exec&,
                            KernelScratch&, ForceTotals*);
    LinearSpring law_;
    VerletList list_;
    KernelScratch scratch_;
    Kernel forces_ = nullptr, totals_ = nullptr;
    const char* name_ = "";
    bool walls_ = false;
};

} // namespace grains
