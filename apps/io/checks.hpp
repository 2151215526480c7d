#pragma once
// What the commands refuse before they work, and what they refuse to report: exit
// codes, step counts that fit, measurements that can be made, finite results.
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "io/scene_schema.hpp"
#include "protocols/errors.hpp"
#include "protocols/scene.hpp"

namespace grains {

// Throws NonFiniteResult naming the first non-finite number in j (by its JSON path). A key in
// which infinity has a meaning (a0_break_linear: no contact ever opens) is skipped.
void require_finite(const nlohmann::json& j, const std::string& what);

// The number of steps of a phase of length `duration` at time step dt: refuses a phase of zero
// steps and one of more than kMaxSteps, naming `key` (and dynamics.dt when it was set).
long checked_steps(const Scene& sc, double duration, double dt, const std::string& key);

enum class Measurement { run, gain, switching, vacf };

// Refuses, before anything is relaxed or run, a measurement the scene cannot make (a window
// shorter than a sample, a zero drive amplitude, a switch window longer than the run, ...):
// builds the lattice and the time step (cheap) and checks every count against them. Returns
// the MD steps it plans per driven run (the gain's window; a switch's run before and after the
// switch, before any extension to a steady state), 0 where none is planned up front.
long check_measurement(const Scene& sc, Measurement m);

// The time step a run of the scene uses, from the lattice as built (before relaxation).
double planned_time_step(const Scene& sc);

} // namespace grains
