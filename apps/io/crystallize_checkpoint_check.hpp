#pragma once
// The entries of a crystallisation checkpoint checked on read against the scene they must come
// from: every field's type and range, and what the run itself would have written (the mixture's
// masses and knobs, the time step, N_kk / N = N_kk / N, the summary re-derived from the path),
// so an edited or damaged entry is refused naming its field instead of crashing the resumed run
// or changing its numbers.
#include <cstddef>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "model/snapshot.hpp"
#include "protocols/scene.hpp"

namespace grains {

// A field that is not what the run writes: `field` is its path inside the entry.
struct CheckpointFieldError : std::runtime_error {
    CheckpointFieldError(std::string f, const std::string& why)
        : std::runtime_error(why), field(std::move(f)) {}
    std::string field;
};

class CheckpointEntryCheck {
  public:
    CheckpointEntryCheck(const Scene& sc, const Snapshot& lattice) : sc_(sc), lattice_(lattice) {}
    // Both throw CheckpointFieldError.
    void finished(std::size_t ic, const nlohmann::json& result) const;
    void in_progress(std::size_t ic, const nlohmann::json& state) const;

  private:
    // What a run of the scene can reach: its simulated time (melt, budget and a round), and the
    // temperature at which a grain would move a tenth of its size in a step.
    struct Reach {
        double time, temperature;
    };
    double expected_dt(std::size_t ic) const;
    Reach reach(std::size_t ic) const;
    void path(const nlohmann::json& p, const std::string& at, long max_round, const Reach& r) const;
    const Scene& sc_;
    const Snapshot& lattice_;
};

} // namespace grains
