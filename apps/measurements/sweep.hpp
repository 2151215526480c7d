#pragma once
// One-parameter sweeps: every point is a scene with one key overridden, run as its own job
// (run_dealt_jobs: over the ranks of an MPI run, one thread each), results kept in point order.
#include <functional>
#include <optional>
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

// The scene of each value of `key` (`sets` plus key=value), each validated: the first invalid
// one is refused (SceneError) before anything runs.
std::vector<Scene> sweep_scenes(const std::string& scene_text, const std::string& source,
                                const std::vector<std::string>& sets, const std::string& key,
                                const std::vector<double>& values);

// A resumed sweep's points: `done(i)` gives point i's result read back (nullptr: run it), and
// `finished(i, result)` is told of every point that ran and succeeded, as it finishes.
struct SweepParts {
    std::function<const nlohmann::json*(std::size_t)> done;
    std::function<void(std::size_t, const nlohmann::json&)> finished;
    std::size_t restored = 0; // how many `done` holds (left out of the progress bar's rate)
    // Each point's MD steps where the measurement counts them (empty: estimated_point_cost):
    // the progress bar's weights and the ranks' deal.
    std::vector<double> costs;
};

// Runs measure for every value of `key` (the point's overrides: `sets` plus key=value), in
// parallel on `threads` workers, with progress (unless `progress` is false).
std::vector<SweepPoint> run_sweep(const std::string& scene_text, const std::string& source,
                                  const std::vector<std::string>& sets, const std::string& key,
                                  const std::vector<double>& values, int threads,
                                  const PointMeasure& measure, bool progress = true,
                                  const SweepParts* parts = nullptr);

// Golden-section refinement of a maximum bracketed by three points a < m < b with
// f(m) >= f(a), f(b): each step measures one point inside the longer side of m, at the golden
// fraction, and keeps a bracket around the largest value seen, until b - a <= tolerance or
// max_points points were measured or a point fails (f returns nothing). The bracket shrinks by
// at least 0.618 every two steps; from a grid bracket of two spacings h, a tolerance of h / 1000
// takes about 16 points.
struct RefinedMaximum {
    double a = 0.0, m = 0.0, b = 0.0; // the bracket and the best point inside it
    double fm = 0.0;                  // the largest value measured (at m)
    // The uncertainty of the location m: the maximum lies in [a, b], so within this of m (the
    // distance to the bracket's farther edge; at most b - a, the tolerance once converged).
    double location_error = 0.0;
    int points = 0;         // extra points measured
    bool converged = false; // b - a <= tolerance
    std::string stopped;    // why it stopped short ("" when converged)
};
struct Bracket {
    double a, m, b, fa, fm, fb;
};
// `before` (may be empty) is told of each point before it is measured: its number (from 1), x,
// and the bracket it lies in. `enough` (may be empty) is asked before each point whether the
// bracket is already as good as it can be made (a reason why, or ""): the refinement stops there.
RefinedMaximum
refine_maximum(const std::function<std::optional<double>(double x)>& f, Bracket start,
               double tolerance, int max_points,
               const std::function<void(int k, double x, const Bracket& inside)>& before = {},
               const std::function<std::string(const Bracket& now)>& enough = {});

// About how many more golden-section points shrink a bracket of this width to the tolerance
// (0.618 per point once settled; 0 when it is there already).
int golden_points_left(double width, double tolerance);

// The uncertainty of a maximum's location that the error of its values implies (the bracket
// only says where this run's curve peaks): the parabola through the best measured point and its
// nearest measured neighbour on each side, f(x) = f(x0) + f'' (x - x0)^2 / 2 with f'' < 0, falls
// by sigma at dx = sqrt(2 sigma / |f''|) from its vertex x0.
struct LocationFromError {
    bool ok = false;        // a point on each side of the best, and the three concave
    double dx = 0.0;        // sqrt(2 sigma / |f''|)
    double sigma = 0.0;     // the error of the values it was given
    double curvature = 0.0; // f'' of the parabola
    double vertex = 0.0;    // the parabola's maximum
    double x[3] = {0, 0, 0}, f[3] = {0, 0, 0}; // the three points, in increasing x
    std::string why;                           // when not ok
};
// measured: every (x, f(x)) of the sweep and its refinement (any order; non-finite f skipped);
// best_x: the best point's x, which must be among them.
LocationFromError location_from_error(const std::vector<std::pair<double, double>>& measured,
                                      double best_x, double sigma);

// What a gain figure's curves (each its sweep's summary.json; null: the curve failed) say
// together, the numbers docs/reproduction.md's rows read:
//   curve_results[i]: label, points, the swept range, for MD the points whose G is within its
//     stated error of linear response, and over pressure.target the largest ratio
//     G(p_on) / G(p_off) over the curve's pairs with p_on > p_off (the pressures relaxed);
//   largest_relative_difference: over the swept values every curve has, the largest
//     (max - min) / min of G across the curves, and where;
//   p_on_ratios[k] (figure.p_on): on the first curve, the point nearest p_on[k] and its largest
//     ratio against a lower pressure, at (p_on - p_off) / p_on.
nlohmann::json gain_figure_fields(const std::vector<nlohmann::json>& curves,
                                  const std::vector<std::string>& labels, const std::string& over,
                                  const std::vector<double>& p_on);

} // namespace grains
