#pragma once
// What the commands refuse before they work, and what they refuse to report: exit
// codes, step counts that fit, measurements that can be made, finite results.
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "scene.hpp"

namespace grains {

// Exit codes, documented in README.md ("Exit codes").
inline constexpr int kExitOk = 0;
inline constexpr int kExitRuntime = 1;   // a failure while running, or failed sweep points/parts
inline constexpr int kExitScene = 2;     // the scene (file, key or value) is refused
inline constexpr int kExitNonFinite = 3; // the state or a result went non-finite
inline constexpr int kExitOutput = 4;    // an output folder or file could not be written
inline constexpr int kExitUsage = 64;    // the command line itself is wrong

// A measured value is NaN or infinite: reported as an error, never written as a number.
struct NonFiniteResult : std::runtime_error {
    explicit NonFiniteResult(const std::string& what) : std::runtime_error(what) {}
};
// Some points of a sweep, or parts of a figure, failed; the rest were written.
struct PartialFailure : std::runtime_error {
    explicit PartialFailure(const std::string& what) : std::runtime_error(what) {}
};

// Throws NonFiniteResult naming the first non-finite number in j (by its JSON path). A key in
// which infinity has a meaning (a0_break_linear: no contact ever opens) is skipped.
void require_finite(const nlohmann::json& j, const std::string& what);

// The number of steps of a phase of length `duration` at time step dt: refuses a phase of zero
// steps and one of more than kMaxSteps, naming `key` (and dynamics.dt when it was set).
long checked_steps(const Scene& sc, double duration, double dt, const std::string& key);

enum class Measurement { run, gain, switching, vacf };

// Refuses, before anything is relaxed or run, a measurement the scene cannot make (a window
// shorter than a sample, a zero drive amplitude, a switch window longer than the run, ...):
// builds the lattice and the time step (cheap) and checks every count against them.
void check_measurement(const Scene& sc, Measurement m);

// The time step a run of the scene uses, from the lattice as built (before relaxation).
double planned_time_step(const Scene& sc);

} // namespace grains
