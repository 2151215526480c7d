#pragma once
// What computes the forces: the pair force over the Verlet list, or the same law over the fixed
// contact network while no contact can change (a small-amplitude drive), falling back to the
// list for good once one could. Both fuse the wall force into their pass over grains.
#include <cstddef>

#include "exec.hpp"
#include "fixed_network.hpp"
#include "force_kernel.hpp"
#include "pair_force.hpp"
#include "state.hpp"

namespace grains {

class ForceField {
  public:
    ForceField(const PairLaw& law, double skin) : pair_(law, skin) {}

    // Chooses the kernels for this box (once per box, not per step).
    void select(const Box& box);

    void use_fixed_network(bool on);
    bool fixed_network_requested() const { return fixed_requested_; }
    bool fixed_network_active() const { return fixed_active_; }
    long fixed_network_fallback_step() const { return fallback_step_; }
    long fixed_network_fallbacks() const { return fallbacks_; }
    const FixedNetwork& fixed_network() const { return net_; }
    // Diameters or reference positions changed: lists, network and forces are stale.
    void invalidate();
    bool forces_current() const { return forces_current_; }

    // Forces at the current positions, the list rebuilt where needed.
    void compute(State& st, const Exec& ex);
    ForceTotals compute_with_totals(State& st, const Exec& ex);

    // Before a run of steps: forces current and, if requested, the network built.
    void prepare_run(State& st, const Exec& ex);
    // The displacements the drift measures from (the active structure's build positions).
    const double* ux_ref() const {
        return fixed_active_ ? net_.ux_at_build() : pair_.list().ux_at_build();
    }
    const double* uy_ref() const {
        return fixed_active_ ? net_.uy_at_build() : pair_.list().uy_at_build();
    }
    // The forces of step `step`, given the largest squared displacement since the last build.
    // `kick` (may be nullptr) is applied when the pair loop runs without step totals; returns
    // whether it was (else the caller kicks).
    bool compute_step(State& st, const Exec& ex, double max_d2, long step,
                      const StepKick* kick = nullptr);
    // A barostat needs the virial of every step: compute_step then also fills step_totals()
    // (the list's totals kernel; scenes without a barostat keep the forces-only kernel).
    void set_step_totals(bool on) { step_totals_on_ = on; }
    const ForceTotals& step_totals() const { return step_totals_; }

    const PairLaw& law() const { return pair_.law(); }
    VerletList& list() { return pair_.list(); }
    const VerletList& list() const { return pair_.list(); }
    const char* kernel_name() const { return pair_.kernel_name(); }
    // The force passes run so far, list and network together.
    KernelCounts kernel_counts() const {
        KernelCounts c = pair_.counts();
        c += net_.counts();
        return c;
    }

  private:
    void ensure_list(State& st, const Exec& ex);

    PairForce pair_;
    FixedNetwork net_;
    bool fixed_requested_ = false, fixed_active_ = false;
    long fallback_step_ = -1;
    long fallbacks_ = 0;
    bool forces_current_ = false;
    bool step_totals_on_ = false;
    ForceTotals step_totals_;
};

} // namespace grains
