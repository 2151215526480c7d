#pragma once
// One-parameter sweeps: every point is a scene with one key overridden, run as its own job
// (run_dealt_jobs: over the ranks of an MPI run, one thread each), results kept in point order.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/scene_schema.hpp"
#include "protocols/scene.hpp"

namespace grains {

// At most this many points in one sweep (each is validated and run; the list is kept in memory).
inline constexpr std::size_t kMaxSweepPoints = 10000;

// "1,2,3" or "start:stop:n" (linear) or "start:stop:n:log"; n a whole number.
std::vector<double> parse_values(const std::string& spec);

struct SweepPoint {
    double value = 0.0;
    nlohmann::json result; // the measurement's summary, or {"error": ...}
};

// Throws PartialFailure naming the points that failed, if any.
void require_all_points(const std::vector<SweepPoint>& pts, const std::string& key);

// measure(scene, its overrides): one point's JSON; a throw or a non-finite number fails the point.
using PointMeasure =
    std::function<nlohmann::json(const Scene&, const std::vector<std::string>& point_sets)>;

// A point's cost relative to the other points of its sweep, known before it runs: its sites
// (grains and knobs) times its run length when `key` sets one (a number of periods, a duration,
// a count of initial conditions; steps go as 1/dt when `key` is dynamics.dt). The points are
// dealt to ranks by it, so a sweep of a key that changes the cost still ends on all ranks
// together; a sweep of any other key costs alike and is dealt round robin.
double estimated_point_cost(const Scene& point, const std::string& key, double value);

// Runs measure for every value of `key` (the point's overrides: `sets` plus key=value), in
// parallel on `threads` workers, with progress.
std::vector<SweepPoint> run_sweep(const std::string& scene_text, const std::string& source,
                                  const std::vector<std::string>& sets, const std::string& key,
                                  const std::vector<double>& values, int threads,
                                  const PointMeasure& measure);

} // namespace grains
