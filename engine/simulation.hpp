#pragma once
// The engine's front door: a State, the force field that computes its forces, and the
// integrator that moves it by a list of integration methods (velocity Verlet with exact viscous
// damping, rigid bodies, an optional prescribed drive, and the methods added: a barostat, the
// piston, thermostats). Each part picks its kernel once per change of features (walls,
// periodicity, damping), so a scene without walls or damping runs loops without their code.
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include <tbb/task_arena.h>

#include "force_field.hpp"
#include "integration_method.hpp"
#include "integrator.hpp"
#include "model/pair_law.hpp"
#include "state.hpp"
#include "timings.hpp"

namespace grains {

class Simulation;
struct FireParams;
struct FireResult;
FireResult fire_minimize(Simulation& sim, const FireParams& p);
struct SimulationTestAccess; // tests' peer (tests/helpers.hpp): loop splitting on small systems

// What a simulation reports besides its timings: the loops the next step runs (with the variant
// the force loop picks), the drift passes' checks, and the bytes it holds.
struct SimulationReport {
    std::string kernel;
    Integrator::DriftChecks drift_checks;
    std::size_t bytes = 0;
};

class Simulation {
  public:
    // `ledger`, when given, receives this simulation's timings as its loops end (a command sums
    // every simulation it ran there); it must outlive the simulation.
    Simulation(State st, PairLaw law, double dt, int threads = 1, double skin = 0.3,
               TimingLedger* ledger = nullptr);
    ~Simulation();
    Simulation(Simulation&&) = default; // a moved-from simulation reports nothing
    Simulation& operator=(Simulation&&) = default;

    State& state() { return st_; }
    const State& state() const { return st_; }
    double dt() const { return integrator_.dt(); }
    void set_dt(double dt) { integrator_.set_dt(dt); }
    double time() const { return integrator_.time(); }
    long step_index() const { return integrator_.step_index(); }
    int threads() const { return exec_.threads; }

    // Viscous damping F = -b v on every grain, applied exactly as v <- v exp(-b dt / m).
    void set_damping(double b);
    // Damping torque -b_rot omega on every rigid body's spin, applied exactly like b.
    void set_rotational_damping(double b_rot);

    // Keep absolute positions (the force loop then reads no reference; see state.hpp): for
    // scenes that never resolve displacements far below the rounding of a coordinate. A drive
    // returns the state to reference + displacement first (exactly).
    void use_absolute_positions();
    void start_drive(const Drive& d);
    void stop_drive() { integrator_.stop_drive(); }

    // Run on a fixed contact network while no contact can change (small-amplitude drive), and
    // fall back to the Verlet list for good once one could; forces() tells which ran
    // (fixed_network_active, fixed_network_fallback_step, fixed_network_fallbacks).
    void use_fixed_network(bool on) { forces_.use_fixed_network(on); }
    // The force field: its law, Verlet list, kernel and pass counts.
    const ForceField& forces() const { return forces_; }
    // Diameters or reference positions changed from outside: rebuild lists and forces.
    void invalidate_structure();

    // A sampler runs inside the step loop after every `every`-th step counted from the step at
    // which it is set (its phase is relative to its start), for per-step recording without
    // leaving the loop; every = 0 removes it. A sampler that reads positions only
    // (reads_velocities = false) keeps the fused half-kicks: velocities inside the loop are then
    // half a kick behind, and the forces those of an earlier step. A sampler may not change the
    // drive, damping, time step or structure (checked: it throws std::logic_error).
    void set_sampler(long every, std::function<void(Simulation&)> f, bool reads_velocities = true) {
        integrator_.set_sampler(every, reads_velocities);
        sampler_ = std::move(f);
    }

    // Methods beside the grains' own, in the order added: a box barostat (BarostatMethod,
    // barostat_method.hpp) or the wall piston (PistonMethod, piston_method.hpp) for constant
    // pressure, a thermostat (LangevinMethod, BussiMethod). Each is attached to the current
    // state and forces (its refusals throw std::invalid_argument and add nothing) and then runs
    // inside every step: add_method<BarostatMethod>(BoxBarostat{p}) returns the method, whose
    // accessors report it (its resolved settings, the pressure it last saw).
    template <class M, class... Args> M& add_method(Args&&... args) {
        auto m = std::make_unique<M>(std::forward<Args>(args)...);
        M& added = *m;
        attach_method(std::move(m));
        return added;
    }
    // Removes the added methods of type M (none: nothing changes).
    template <class M> void remove_method() {
        integrator_.remove_if(
            [](const IntegrationMethod& m) { return dynamic_cast<const M*>(&m) != nullptr; });
    }
    // The added method of type M, or nullptr.
    template <class M> const M* method() const {
        for (const auto& m : integrator_.added())
            if (const auto* p = dynamic_cast<const M*>(m.get()))
                return p;
        return nullptr;
    }
    template <class M> M* method() {
        return const_cast<M*>(static_cast<const Simulation*>(this)->method<M>());
    }

    // Advance n steps of the method list.
    void advance(long n);

    // Recompute the forces (overwriting them) and, with them, energy, virial and contacts.
    // With rigid bodies the virials are molecular (between body centres), and the body forces
    // and torques are summed (state().bodies).
    ForceTotals compute_forces_and_totals();
    // Forces only (used by the minimiser).
    void compute_forces();

    // Keep a copy of the current state (and its time) as the last good one; a run that goes
    // non-finite throws NonFiniteState and leaves this copy for the caller to save.
    struct LastGood {
        State state;
        double time = 0.0;
    };
    void checkpoint() { last_good_ = LastGood{st_, time()}; }
    const LastGood& last_good() const { return last_good_; }
    // Where this simulation's time went so far, with the force passes it ran. The minimiser
    // (fire_minimize) reports its own wall time: what its forces did not take is counted as
    // integration. The totals also go to the ledger given at construction as loops end.
    Timings timings() const;
    SimulationReport report() const;

  private:
    friend FireResult fire_minimize(Simulation& sim, const FireParams& p);
    friend struct SimulationTestAccess;
    void attach_method(std::unique_ptr<IntegrationMethod> m);
    void add_minimiser_time(double seconds, const Timings& during);
    // Tests lower the size at which loops go parallel, to exercise threads on small systems.
    void set_parallel_min(std::size_t n) { exec_.parallel_min = n; }
    std::string kernel_name() const;
    void set_threads(int threads);
    void flush_timings();

    State st_;
    ForceField forces_;
    Integrator integrator_;
    std::function<void(Simulation&)> sampler_;
    Exec exec_;
    std::unique_ptr<tbb::task_arena> arena_;
    SampledClock force_calls_; // compute_forces() outside the step loop
    double minimiser_loop_ = 0.0, minimiser_moves_ = 0.0;
    Timings flushed_;
    // Moving hands the ledger on: the moved-from simulation reports to none.
    struct LedgerLink {
        TimingLedger* ledger = nullptr;
        LedgerLink() = default;
        explicit LedgerLink(TimingLedger* l) : ledger(l) {}
        LedgerLink(LedgerLink&& o) noexcept : ledger(std::exchange(o.ledger, nullptr)) {}
        LedgerLink& operator=(LedgerLink&& o) noexcept {
            ledger = std::exchange(o.ledger, nullptr);
            return *this;
        }
    } ledger_;
    LastGood last_good_;
};

} // namespace grains
