#include "force_field.hpp"

#include <stdexcept>
#include <string>

namespace grains {

void ForceField::select(const Box& box) {
    pair_.select(box);
    net_.select(box, pair_.law());
}

void ForceField::use_fixed_network(bool on) {
    fixed_requested_ = on;
    fixed_active_ = false;
    fallback_step_ = -1;
}

void ForceField::invalidate() {
    pair_.list().invalidate();
    forces_current_ = false;
    fixed_active_ = false; // rebuilt at the next run if requested
    fallback_step_ = -1;
}

void ForceField::ensure_list(State& st, const Exec& ex) {
    VerletList& list = pair_.list();
    if (list.needs_rebuild(st, ex))
        list.build(st, ex);
#ifndef NDEBUG
    const auto missed = list.find_missed_contact(st);
    if (missed.first >= 0)
        throw std::logic_error("Verlet list missed the contact " + std::to_string(missed.first) +
                               "-" + std::to_string(missed.second));
#endif
}

void ForceField::compute(State& st, const Exec& ex) {
    ensure_list(st, ex);
    pair_.compute(st, ex);
    forces_current_ = true;
}

ForceTotals ForceField::compute_with_totals(State& st, const Exec& ex) {
    ForceTotals t;
    ensure_list(st, ex);
    pair_.compute_with_totals(st, ex, t);
    forces_current_ = true;
    return t;
}

void ForceField::prepare_run(State& st, const Exec& ex) {
    if (!forces_current_)
        compute(st, ex);
    if (fixed_requested_ && !fixed_active_ && fallback_step_ < 0) {
        // A fresh list: up to skin/2 of motion since an older build would eat into the margin.
        pair_.list().build(st, ex);
        net_.build(st, pair_.list());
        fixed_active_ = true;
    }
}

bool ForceField::compute_step(State& st, const Exec& ex, double max_d2, long step,
                              const StepKick* kick) {
    if (fixed_active_ && !net_.valid_for(max_d2)) { // a contact may change: Verlet list
        fixed_active_ = false;
        fallback_step_ = step;
        ++fallbacks_;
        pair_.list().invalidate();
    }
    if (fixed_active_) {
        net_.compute(st);
#ifndef NDEBUG
        const auto missed = net_.find_missed_contact(st);
        if (missed.first >= 0)
            throw std::logic_error("fixed contact network missed the contact " +
                                   std::to_string(missed.first) + "-" +
                                   std::to_string(missed.second));
#endif
        return false;
    }
    VerletList& list = pair_.list();
    if (list.needs_rebuild_given(max_d2))
        list.build(st, ex);
#ifndef NDEBUG
    ensure_list(st, ex); // also checks for a missed contact
#endif
    if (step_totals_on_) {
        step_totals_ = ForceTotals{};
        pair_.compute_with_totals(st, ex, step_totals_);
        return false;
    }
    pair_.compute(st, ex, kick);
    return kick != nullptr;
}

} // namespace grains
