#pragma once
// The errors a command ends with, each with its exit status: shared by every layer of apps/ (a
// parallel job's error crosses ranks by its kind), so they sit in the lowest one.
#include <stdexcept>
#include <string>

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

// The command line names what does not exist (a figure, a sweep's --refine column): exit 64,
// as CLI11's own usage errors; the message names what is wrong and the nearest choice.
struct UsageError : std::invalid_argument {
    explicit UsageError(const std::string& what) : std::invalid_argument(what) {}
};

// An output folder or file that cannot be written (exit status 4); the message names the path.
struct OutputError : std::runtime_error {
    explicit OutputError(const std::string& what) : std::runtime_error(what) {}
};

} // namespace grains
