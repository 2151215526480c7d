#pragma once
// An integration method moves a group of grains, or the box, through one step in two hooks, as
// HOOMD-blue's IntegrationMethodTwoStep (integrateStepOne, integrateStepTwo) and LAMMPS's fixes
// (initial_integrate, final_integrate): step_one before the force pass (opening kick, drift),
// step_two after it (closing kick). The integrator runs step_one in list order and step_two in
// reverse, a symmetric (Strang) composition: a method listed first wraps the others, as a
// barostat's box moves around the grains' step. One virtual call per method and hook per step;
// the loops over grains inside a method are picked once per run.
#include <cstddef>
#include <span>

#include "exec.hpp"
#include "force_field.hpp"
#include "force_kernel.hpp"
#include "grain_group.hpp"
#include "state.hpp"

namespace grains {

class IntegrationMethod;

// One step as the methods see it.
struct Step {
    State& st;
    ForceField& forces;
    const Exec& ex;
    double dt, hdt;
    long index;   // the step's number: the integrator's step count before it
    double time;  // the time at its end
    bool pending; // the previous step's closing kick was deferred into this step's opening
    bool kicked;  // the force pass applied both kicks to the sole method's grains: drift only
    bool touched; // something besides the drift may have moved grains since the last step
};

// What a method added to a simulation is set up against (its refusals and defaults).
struct MethodSetup {
    State& st;
    const ForceField& forces;
    const ForceTotals& totals; // of the current state, molecular where there are bodies
    double dt;
    double damping;                                   // the grains' viscous damping b
    double rotational_damping;                        // the rigid bodies' spin damping
    std::span<const IntegrationMethod* const> others; // the methods already added
};

class IntegrationMethod {
  public:
    virtual ~IntegrationMethod() = default;
    // "the box barostat": a phrase for errors and reports.
    virtual const char* name() const = 0;

    // Checks the scene and resolves defaults (std::invalid_argument where it cannot run).
    virtual void attach(const MethodSetup&) {}
    // Before a run of steps at dt; forces may be stale (the integrator refreshes them after).
    virtual void begin_run(State& st, ForceField& forces, const Exec& ex, double dt) = 0;
    // The opening; returns the largest squared displacement of its grains from the active
    // structure's build positions, +inf where anything is non-finite (0: it moves none).
    virtual double step_one(const Step& s) = 0;
    // The closing, after the forces of the new positions.
    virtual void step_two(const Step& s) = 0;

    // Whether its closing may wait for the next step's opening (nothing it does reads the
    // velocities in between).
    virtual bool defers_closing() const { return true; }
    // The kicks the force pass may apply when it is the only method, or nullptr.
    virtual const StepKick* step_kick(State&) { return nullptr; }
    // It moves the box or a wall (the fixed network cannot follow, another box mover is refused).
    virtual bool moves_box() const { return false; }
    // It can run beside a prescribed drive (whose grain it would otherwise disturb).
    virtual bool runs_with_drive() const { return !moves_box(); }
    // It reads the force pass's totals (energy, virial) every step.
    virtual bool needs_step_totals() const { return false; }
    // It takes over the grains velocity Verlet would move (a Langevin thermostat): the
    // integrator hands it that group and leaves Verlet out.
    virtual bool replaces_verlet() const { return false; }
    // It moves the rigid bodies too (the integrator then leaves the rigid-body method out).
    virtual bool moves_bodies() const { return false; }
    virtual void set_group(const GrainGroup&) {}
    virtual std::size_t bytes() const { return 0; }
};

// The first of `others` that moves the box, or nullptr (two such methods exclude each other).
inline const IntegrationMethod* box_mover(std::span<const IntegrationMethod* const> others) {
    for (const IntegrationMethod* m : others)
        if (m->moves_box())
            return m;
    return nullptr;
}

} // namespace grains
