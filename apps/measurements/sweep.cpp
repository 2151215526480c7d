#include "measurements/sweep.hpp"

#include "protocols/number_text.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>

#include "io/checks.hpp"
#include "io/scene_file.hpp"
#include "parallel/parallel_jobs.hpp"

namespace grains {

std::vector<double> parse_values(const std::string& spec) {
    std::vector<double> out;
    auto num = [&](const std::string& t) {
        // strtod, not stod: a subnormal such as 4.9e-324 is a number (the key's own range
        // then judges it); only text that is not a number, or overflows, is refused here.
        char* end = nullptr;
        const double v = t.empty() ? 0.0 : std::strtod(t.c_str(), &end);
        if (t.empty() || end != t.c_str() + t.size() ||
            std::isspace(static_cast<unsigned char>(t[0])))
            throw UsageError("--values '" + spec + "': '" + t + "' is not a number");
        if (!std::isfinite(v))
            throw UsageError("--values '" + spec + "': '" + t +
                             "' is not a finite number (the largest is 1.8e308)");
        return v;
    };
    if (spec.find(':') != std::string::npos) {
        std::vector<std::string> p;
        std::stringstream ss(spec);
        for (std::string t; std::getline(ss, t, ':');)
            p.push_back(t);
        if (p.size() < 3 || p.size() > 4 || (p.size() == 4 && p[3] != "log"))
            throw UsageError("--values '" + spec + "' must be start:stop:n or start:stop:n:log");
        const double a = num(p[0]), b = num(p[1]), nv = num(p[2]);
        const bool lg = p.size() == 4;
        if (!(nv >= 1.0 && nv <= static_cast<double>(kMaxSweepPoints)) || nv != std::floor(nv))
            throw UsageError("--values '" + spec + "': the count n = '" + p[2] +
                             "' must be a whole number in [1, " + std::to_string(kMaxSweepPoints) +
                             "]");
        const int n = static_cast<int>(nv);
        // One point cannot hold both ends: refused rather than the stop silently dropped.
        if (n == 1 && a != b)
            throw UsageError(
                "--values '" + spec + "': n = 1 gives one point, which cannot be both " + p[0] +
                " and " + p[1] + ": give n >= 2, or the one value alone (--values " + p[0] + ")");
        if (lg && (a <= 0 || b <= 0))
            throw UsageError("--values '" + spec + "': a log sweep needs positive ends");
        // A linear grid's points are the doubles nearest their 15-digit decimals, so the value
        // printed is the value run (0.375, not 0.37500000000000006): a last digit can decide a
        // result (docs/sweeps.md). A log grid's are powers of ten, so that a decade grid gives
        // the decades (1e-8, not 1.0000000000000001e-08). The ends are as typed.
        for (int i = 0; i < n; ++i) {
            const double f = n == 1 ? 0.0 : static_cast<double>(i) / (n - 1);
            if (lg) {
                out.push_back(std::pow(10.0, std::log10(a) + f * (std::log10(b) - std::log10(a))));
                continue;
            }
            char text[32];
            std::snprintf(text, sizeof text, "%.15g", a + f * (b - a));
            out.push_back(std::strtod(text, nullptr));
        }
        out.front() = a;
        if (n > 1)
            out.back() = b;
        return out;
    }
    std::stringstream ss(spec);
    for (std::string t; std::getline(ss, t, ',');) {
        out.push_back(num(t));
        if (out.size() > kMaxSweepPoints)
            throw UsageError("--values '" + spec.substr(0, 40) + "...' lists more than " +
                             std::to_string(kMaxSweepPoints) + " points");
    }
    if (out.empty())
        throw UsageError("--values is empty");
    return out;
}

void require_all_points(const std::vector<SweepPoint>& pts, const std::string& key) {
    std::size_t failed = 0;
    std::ostringstream which;
    which.precision(6);
    for (const SweepPoint& p : pts)
        if (p.result.contains("error")) {
            if (failed < 10)
                which << (failed ? ", " : "") << p.value;
            ++failed;
        }
    if (failed)
        throw PartialFailure(std::to_string(failed) + " of " + std::to_string(pts.size()) +
                             " sweep points failed (" + key + " = " + which.str() +
                             (failed > 10 ? ", ..." : "") + "); the others were written");
}

double estimated_point_cost(const Scene& point, const std::string& key, double value) {
    static const std::set<std::string> run_lengths = {
        "run.periods",           "run.duration",         "gain.periods",
        "switch.before_periods", "switch.after_periods", "vacf.duration"};
    const double sites = static_cast<double>(point.lattice.nx) * point.lattice.ny +
                         static_cast<double>(point.knobs.count) * point.knobs.n;
    double length = 1.0;
    if (key.rfind("crystallize.", 0) == 0) {
        // A crystallisation's time: its melt, then the cooling to stop_temperature, which the
        // heaviest grain sets (its kinetic energy decays as exp(-2 b t / m)), within max_time;
        // at b = 0.002 a point costs about three of b = 0.05 (the ETA assumed one).
        const Scene::Crystallize& c = point.crystallize;
        const double m = point.masses.m_small * std::max(1.0, point.masses.ratio);
        const double cool =
            c.damping > 0.0 && c.stop_temperature > 0.0 && c.start_temperature > c.stop_temperature
                ? m / (2.0 * c.damping) * std::log(c.start_temperature / c.stop_temperature)
                : c.max_time;
        length = (std::max(0.0, c.melt_time) + std::min(c.max_time, cool)) *
                 static_cast<double>(std::max(1L, c.initial_conditions));
    } else if (run_lengths.count(key) && value > 0.0)
        length = value;
    else if (key == "dynamics.dt" && value > 0.0)
        length = 1.0 / value;
    const double cost = sites * length;
    return std::isfinite(cost) ? cost : sites;
}

std::vector<Scene> sweep_scenes(const std::string& scene_text, const std::string& source,
                                const std::vector<std::string>& sets, const std::string& key,
                                const std::vector<double>& values) {
    std::vector<Scene> scenes;
    for (double v : values) {
        std::vector<std::string> s = sets;
        s.push_back(key + "=" + exact_text(v));
        scenes.push_back(parse_scene(scene_text, source, s));
    }
    return scenes;
}

std::vector<SweepPoint> run_sweep(const std::string& scene_text, const std::string& source,
                                  const std::vector<std::string>& sets, const std::string& key,
                                  const std::vector<double>& values, int threads,
                                  const PointMeasure& measure, bool progress,
                                  const SweepParts* parts) {
    // Validate every point's scene before running any of them.
    std::vector<std::vector<std::string>> point_sets;
    std::vector<Scene> scenes;
    std::vector<double> costs;
    for (double v : values) {
        point_sets.push_back(sets);
        point_sets.back().push_back(key + "=" + exact_text(v));
        scenes.push_back(parse_scene(scene_text, source, point_sets.back()));
        costs.push_back(estimated_point_cost(scenes.back(), key, v));
    }
    // The measurement's own count of the points' steps, where it gives one for each point
    // to run (a refused point counts 0 and fails at once).
    if (parts && parts->costs.size() == costs.size() &&
        std::any_of(parts->costs.begin(), parts->costs.end(), [](double c) { return c > 0.0; }))
        costs = parts->costs;
    // A point read back costs nothing: the bar's ETA weighs only the work still to run.
    if (parts && parts->done)
        for (std::size_t i = 0; i < costs.size(); ++i)
            if (parts->done(i))
                costs[i] = 0.0;
    // A point measured but not saved (the checkpoint cannot be written: a full disk, ulimit -f)
    // is no failed measurement: the sweep stops there with the output error (exit 4), and the
    // points not yet started are not run.
    std::atomic<bool> unsaved{false};
    const std::vector<JobResult> jobs = run_dealt_jobs(
        values.size(), threads, "sweep " + key,
        [&](std::size_t i) {
            if (parts && parts->done)
                if (const nlohmann::json* r = parts->done(i))
                    return *r;
            if (unsaved)
                throw OutputError("not run: an earlier point could not be saved");
            nlohmann::json r = measure(scenes[i], point_sets[i]);
            require_finite(r, key + " = " + std::to_string(values[i]));
            if (parts && parts->finished) {
                try {
                    parts->finished(i, r);
                } catch (const OutputError&) {
                    unsaved = true;
                    throw;
                }
            }
            return r;
        },
        progress, 1, costs, parts ? parts->restored : 0);
    // Every rank holds every job's result: each stops with the first point's output error.
    rethrow_first_output_error(jobs);
    std::vector<SweepPoint> pts(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
        pts[i].value = values[i];
        pts[i].result = jobs[i].ok() ? jobs[i].value : nlohmann::json{{"error", jobs[i].message}};
    }
    return pts;
}

RefinedMaximum
refine_maximum(const std::function<std::optional<double>(double x)>& f, Bracket br,
               double tolerance, int max_points,
               const std::function<void(int k, double x, const Bracket& inside)>& before,
               const std::function<std::string(const Bracket& now)>& enough) {
    constexpr double kGolden = 0.3819660112501051; // (3 - sqrt 5) / 2
    RefinedMaximum r;
    auto done = [&] {
        r.a = br.a, r.m = br.m, r.b = br.b, r.fm = br.fm;
        r.location_error = std::max(br.m - br.a, br.b - br.m);
        r.converged = br.b - br.a <= tolerance;
        return r;
    };
    while (br.b - br.a > tolerance) {
        if (r.points >= max_points) {
            r.stopped = "reached --refine-max = " + std::to_string(max_points) + " points";
            return done();
        }
        if (enough) {
            r.stopped = enough(br);
            if (!r.stopped.empty())
                return done();
        }
        const bool right = br.b - br.m >= br.m - br.a;
        const double x = right ? br.m + kGolden * (br.b - br.m) : br.m - kGolden * (br.m - br.a);
        if (!(x > br.a && x < br.b) || x == br.m) {
            r.stopped = "the bracket is at the resolution of a double";
            return done();
        }
        ++r.points;
        if (before)
            before(r.points, x, br);
        const std::optional<double> fx = f(x);
        if (!fx) {
            r.stopped = "the point at " + std::to_string(x) + " failed";
            return done();
        }
        if (*fx > br.fm) { // x is the new best: the old best bounds it on its side
            if (right)
                br = {br.m, x, br.b, br.fm, *fx, br.fb};
            else
                br = {br.a, x, br.m, br.fa, *fx, br.fm};
        } else if (right) {
            br.b = x, br.fb = *fx;
        } else {
            br.a = x, br.fa = *fx;
        }
    }
    return done();
}

int golden_points_left(double width, double tolerance) {
    if (!(width > tolerance) || !(tolerance > 0.0))
        return 0;
    const double n = std::ceil(std::log(width / tolerance) / std::log(1.618033988749895));
    return n < 1e6 ? static_cast<int>(n) : 1000000;
}

LocationFromError location_from_error(const std::vector<std::pair<double, double>>& measured,
                                      double best_x, double sigma) {
    LocationFromError r;
    r.sigma = sigma;
    // The best point and its nearest measured neighbour on either side.
    const std::pair<double, double>*left = nullptr, *mid = nullptr, *right = nullptr;
    for (const auto& p : measured) {
        if (!std::isfinite(p.first) || !std::isfinite(p.second))
            continue;
        if (p.first == best_x)
            mid = &p;
        else if (p.first < best_x && (!left || p.first > left->first))
            left = &p;
        else if (p.first > best_x && (!right || p.first < right->first))
            right = &p;
    }
    if (!mid || !left || !right) {
        r.why = "no measured point on each side of the best";
        return r;
    }
    const double x1 = left->first, x2 = mid->first, x3 = right->first;
    const double f1 = left->second, f2 = mid->second, f3 = right->second;
    r.x[0] = x1, r.x[1] = x2, r.x[2] = x3;
    r.f[0] = f1, r.f[1] = f2, r.f[2] = f3;
    // Twice the second divided difference: the parabola's f''.
    r.curvature = 2.0 * ((f3 - f2) / (x3 - x2) - (f2 - f1) / (x2 - x1)) / (x3 - x1);
    if (!(r.curvature < 0.0) || !std::isfinite(r.curvature)) {
        r.why = "the three points around the best are not concave (flat within rounding, or "
                "not a maximum)";
        return r;
    }
    const double slope = (f2 - f1) / (x2 - x1); // at (x1 + x2) / 2
    r.vertex = 0.5 * (x1 + x2) - slope / r.curvature;
    r.dx = std::sqrt(2.0 * sigma / -r.curvature);
    r.ok = std::isfinite(r.dx) && std::isfinite(r.vertex);
    if (!r.ok)
        r.why = "the error or the curvature is not a finite number";
    return r;
}

namespace {

// The points of a curve's sweep that carry a finite gain.
std::vector<nlohmann::json> gain_points(const nlohmann::json& curve) {
    std::vector<nlohmann::json> out;
    if (!curve.is_object() || !curve.contains("points"))
        return out;
    for (const nlohmann::json& p : curve["points"])
        if (p.is_object() && p.contains("gain") && p["gain"].is_number() &&
            std::isfinite(p["gain"].get<double>()) && p.contains("value"))
            out.push_back(p);
    return out;
}

double number(const nlohmann::json& p, const char* key) {
    return p.contains(key) && p[key].is_number() ? p[key].get<double>() : NAN;
}

// The largest G(on) / G(off) over the points with a lower pressure than `on` (null: none).
nlohmann::json largest_ratio_below(const std::vector<nlohmann::json>& pts,
                                   const nlohmann::json& on) {
    nlohmann::json best;
    const double p_on = number(on, "pressure"), g_on = number(on, "gain");
    for (const nlohmann::json& off : pts) {
        const double p_off = number(off, "pressure"), g_off = number(off, "gain");
        if (!(p_off < p_on) || !(g_off > 0.0))
            continue;
        const double r = g_on / g_off;
        if (best.is_null() || r > best["ratio"].get<double>())
            best = {{"ratio", r},        {"p_on", p_on},
                    {"p_off", p_off},    {"gain_on", g_on},
                    {"gain_off", g_off}, {"pressure_change", (p_on - p_off) / p_on}};
    }
    return best;
}

} // namespace

nlohmann::json gain_figure_fields(const std::vector<nlohmann::json>& curves,
                                  const std::vector<std::string>& labels, const std::string& over,
                                  const std::vector<double>& p_on) {
    nlohmann::json out = {{"curve_results", nlohmann::json::array()}};
    std::vector<std::vector<nlohmann::json>> pts;
    for (std::size_t i = 0; i < curves.size(); ++i) {
        pts.push_back(gain_points(curves[i]));
        const std::vector<nlohmann::json>& c = pts.back();
        nlohmann::json r = {{"label", i < labels.size() ? labels[i] : ""}, {"points", c.size()}};
        if (!c.empty()) {
            double lo = INFINITY, hi = -INFINITY;
            for (const nlohmann::json& p : c)
                lo = std::min(lo, number(p, "value")), hi = std::max(hi, number(p, "value"));
            r["value_min"] = lo;
            r["value_max"] = hi;
        }
        // MD only: linear response has no error of its own to be within.
        if (curves[i].is_object() && curves[i].value("method", "md") != "linear") {
            std::size_t within = 0;
            for (const nlohmann::json& p : c)
                within += std::abs(number(p, "gain") - number(p, "gain_linear")) <=
                          number(p, "error_estimate");
            r["points_within_error_of_linear"] = within;
        }
        if (over == "pressure.target") {
            nlohmann::json best;
            for (const nlohmann::json& on : c) {
                const nlohmann::json b = largest_ratio_below(c, on);
                if (!b.is_null() && (best.is_null() || b["ratio"] > best["ratio"]))
                    best = b;
            }
            if (!best.is_null())
                r["largest_ratio"] = best;
        }
        out["curve_results"].push_back(r);
    }
    // Across the curves, at each swept value that every curve has (the curves share a grid).
    if (pts.size() > 1 && !pts.front().empty()) {
        nlohmann::json worst;
        for (const nlohmann::json& p : pts.front()) {
            const double v = number(p, "value");
            double lo = number(p, "gain"), hi = lo;
            bool everywhere = true;
            for (std::size_t i = 1; i < pts.size() && everywhere; ++i) {
                const auto it = std::find_if(pts[i].begin(), pts[i].end(), [&](const auto& q) {
                    return number(q, "value") == v;
                });
                everywhere = it != pts[i].end();
                if (everywhere)
                    lo = std::min(lo, number(*it, "gain")), hi = std::max(hi, number(*it, "gain"));
            }
            if (!everywhere || !(lo > 0.0))
                continue;
            const double d = (hi - lo) / lo;
            if (worst.is_null() || d > worst["relative"].get<double>())
                worst = {{"relative", d}, {"value", v}, {"gain_min", lo}, {"gain_max", hi}};
        }
        if (!worst.is_null())
            out["largest_relative_difference"] = worst;
    }
    if (!p_on.empty() && !pts.empty() && !pts.front().empty()) {
        out["p_on_ratios"] = nlohmann::json::array();
        for (const double want : p_on) {
            const auto& c = pts.front();
            const auto on = std::min_element(c.begin(), c.end(), [&](const auto& a, const auto& b) {
                return std::abs(number(a, "pressure") - want) <
                       std::abs(number(b, "pressure") - want);
            });
            nlohmann::json r = {{"p_on_wanted", want},
                                {"p_on", number(*on, "pressure")},
                                {"gain_on", number(*on, "gain")}};
            const nlohmann::json best = largest_ratio_below(c, *on);
            if (!best.is_null()) {
                r["largest_ratio"] = best["ratio"];
                r["p_off"] = best["p_off"];
                r["pressure_change"] = best["pressure_change"];
            }
            out["p_on_ratios"].push_back(r);
        }
    }
    return out;
}

} // namespace grains
