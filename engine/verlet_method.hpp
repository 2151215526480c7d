#pragma once
// Velocity Verlet (constant energy) on a group of grains, with exact viscous damping F = -b v as a
// property of the method. Strang splitting per step: damp(dt/2) kick(dt/2) drift(dt), then the
// forces, then kick(dt/2) damp(dt/2). Where nothing reads the velocities between steps, the
// closing kick is deferred into the next step's opening pass (one pass over the arrays less; the
// same operations in the same order, so the trajectory is bit-identical).
#include <cstddef>
#include <vector>

#include "displacement_bound.hpp"
#include "exec.hpp"
#include "force_kernel.hpp"
#include "grain_group.hpp"
#include "integration_method.hpp"
#include "state.hpp"

namespace grains {

class VerletMethod final : public IntegrationMethod {
  public:
    const char* name() const override { return "velocity Verlet"; }
    void set_group(const GrainGroup& g) override { group_ = g; }
    const GrainGroup& group() const { return group_; }

    void begin_run(State& st, ForceField& forces, const Exec& ex, double dt) override;
    // The opening pass; after a force pass that kicked every grain (s.kicked), the drift alone
    // and the list's check: the largest squared displacement since the list's build, or 0
    // where a DisplacementBound proves it below half the skin (no rebuild either way).
    double step_one(const Step& s) override;
    void step_two(const Step& s) override { kick(s.st, s.ex); }

    // How the drifts after a kicking force pass checked the list: by measuring every grain's
    // displacement, by the bound alone, or by the bound and then a measurement (the speed grew).
    struct DriftChecks {
        long measured = 0, bounded = 0, remeasured = 0;
    };
    const DriftChecks& drift_checks() const { return drift_checks_; }

    // Viscous damping b >= 0 (exp(-b dt / m) per step, exact for any b).
    void set_damping(double b);
    double damping() const { return damping_; }
    // Damping factors exp(-b dt / (2 m_i)) for every grain (nullptr without damping), refreshed
    // for this dt and these masses; picks the step kernels.
    void prepare(const State& st, double dt);
    const double* damp_half() const { return damping_ > 0.0 ? damp_half_.data() : nullptr; }

    // The opening pass, led (when `pending`) by the previous step's deferred closing kick. It
    // also writes each chunk's largest squared displacement from (ux_ref, uy_ref), +inf where
    // anything is non-finite, into chunk_d2 (zero for chunks without grains of the group).
    void kick_drift(State& st, const Exec& ex, bool pending, const double* ux_ref,
                    const double* uy_ref, double* chunk_d2) const {
        (pending ? open_pending_ : open_)(*this, st, ex, ux_ref, uy_ref, chunk_d2);
    }
    // The opening pass after the force pass already applied both kicks (StepKick): drift only.
    // It also writes each chunk's largest squared speed (+inf where non-finite) into chunk_v2;
    // drift_measuring_speed measures nothing else, so it never reads the build positions.
    void drift(State& st, const Exec& ex, const double* ux_ref, const double* uy_ref,
               double* chunk_d2, double* chunk_v2) const;
    void drift_measuring_speed(State& st, const Exec& ex, double* chunk_v2) const;
    // The kicks the force pass may apply for this method, or nullptr where it cannot (the
    // group is not every grain).
    const StepKick* step_kick(State& st) override;
    // The closing kick(dt/2) damp(dt/2).
    void kick(State& st, const Exec& ex) const { close_(*this, st, ex); }

    std::size_t bytes() const override {
        return (damp_half_.capacity() + damp_inv_mass_.capacity() + chunk_d2_.capacity() +
                chunk_v2_.capacity()) *
               sizeof(double);
    }

  private:
    using OpenFn = void (*)(const VerletMethod&, State&, const Exec&, const double*, const double*,
                            double*);
    using CloseFn = void (*)(const VerletMethod&, State&, const Exec&);
    template <bool Damp, bool Pending>
    static void open_kernel(const VerletMethod& m, State& st, const Exec& ex, const double* uxr,
                            const double* uyr, double* cd2);
    template <bool Measure_d>
    static void drift_kernel(const VerletMethod& m, State& st, const Exec& ex, const double* uxr,
                             const double* uyr, double* cd2, double* cv2);
    template <bool Damp> static void close_kernel(const VerletMethod& m, State& st, const Exec& ex);
    double drift_and_check_list(State& st, const VerletList& list, const Exec& ex,
                                const double* uxr, const double* uyr);

    GrainGroup group_;
    double damping_ = 0.0;
    double dt_ = 0.0, hdt_ = 0.0;
    AlignedVector<double> damp_half_;
    AlignedVector<double> damp_inv_mass_; // the masses damp_half_ was computed for
    double damp_dt_ = -1.0;
    OpenFn open_ = nullptr, open_pending_ = nullptr;
    CloseFn close_ = nullptr;
    StepKick step_kick_;
    std::vector<double> chunk_d2_, chunk_v2_;
    DisplacementBound bound_;
    std::size_t seen_builds_ = 0; // the list's builds at the last opening
    double speed_ = 0.0;          // the largest speed at the last drift
    DriftChecks drift_checks_;
};

} // namespace grains
