// grains crystallize: a knobbed mixture melted at constant energy, then cooled by damping at
// constant volume, with N_kk / N (Voronoi neighbours of the body centres) and the kinetic
// temperature recorded. One task per initial condition, each on its own random stream, so the
// files do not depend on the thread count.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "body_state.hpp"
#include "measurements.hpp"
#include "parallel_jobs.hpp"
#include "random_stream.hpp"
#include "run_timing.hpp"
#include "simulation.hpp"
#include "time_step.hpp"
#include "voronoi_nkk.hpp"

namespace grains {

namespace {

// Purposes of the streams of one initial condition.
constexpr std::uint64_t kPurposeKnobs = 1, kPurposeVelocities = 2;

struct Mixture {
    std::vector<BodySpec> bodies;
    std::vector<bool> knobbed;
    std::vector<std::size_t> core; // core site of each body in the State
};

// The lattice's sites and box; knobs.count grains chosen at random become knobbed bodies with
// a random orientation; thermal velocities at the start temperature.
Mixture make_mixture(const Scene& sc, const Snapshot& lattice, std::size_t ic) {
    const std::size_t n = lattice.size();
    StreamKey key;
    key.seed = static_cast<std::uint64_t>(sc.crystallize.seed);
    key.initial_condition = ic;
    key.purpose = kPurposeKnobs;
    RandomStream rng(key);
    // Partial Fisher-Yates: the first knobs.count of a random permutation are knobbed.
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i)
        order[i] = i;
    Mixture m;
    m.knobbed.assign(n, false);
    const std::size_t k = static_cast<std::size_t>(sc.knobs.count);
    for (std::size_t i = 0; i < k; ++i) {
        const std::size_t j = i + static_cast<std::size_t>(rng.bits() % (n - i));
        std::swap(order[i], order[j]);
        m.knobbed[order[i]] = true;
    }
    const double sigma = sc.lattice.sigma;
    // An opened cell (lattice.lx, lattice.ly) gets the sites spread evenly over it, so knobs do
    // not start inside their neighbours' cores (that overlap energy would heat the start).
    const Box& box = lattice.box;
    const double fx = std::max(1.0, box.Lx / (sc.lattice.nx * sigma));
    const double fy = std::max(1.0, box.Ly / sc.lattice.ny / (0.5 * std::numbers::sqrt3 * sigma));
    // Between walls the outer rows keep a knob's reach (offset + knob radius) off the walls.
    double y_min = box.Ly, y_max = 0.0;
    for (double y : lattice.y) {
        y_min = std::min(y_min, y);
        y_max = std::max(y_max, y);
    }
    const double reach =
        std::max(0.5, sc.knobs.offset + 0.5 * knob_diameter(1.0)) * sigma * (1.0 + 1e-3);
    const double y_lo = std::max(y_min, reach);
    const double fy_walls = y_max > y_min ? (box.Ly - 2.0 * y_lo) / (y_max - y_min) : 0.0;
    const bool spread_walls = fy_walls >= 1.0; // never squeeze the rows
    m.bodies.resize(n);
    std::vector<double> mass(n), inertia(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        BodySpec& b = m.bodies[i];
        b.x = lattice.x[i] * fx; // periodic x: [0, nx sigma) onto [0, Lx)
        b.y = box.periodic_y ? lattice.y[i] * fy
              : spread_walls ? y_lo + (lattice.y[i] - y_min) * fy_walls
                             : 0.5 * box.Ly + (lattice.y[i] - 0.5 * box.Ly) * fy;
        b.mass = lattice.mass[i];
        mass[i] = b.mass;
        if (m.knobbed[i] && sc.knobs.n > 0) {
            b.geometry = KnobGeometry{sc.knobs.n, sigma, sc.knobs.offset};
            b.inertia = sc.knobs.inertia > 0.0 ? sc.knobs.inertia
                                               : default_moment_of_inertia(b.mass, sigma);
            inertia[i] = b.inertia;
            b.theta = 2.0 * std::numbers::pi * rng.uniform();
        } else {
            b.geometry = KnobGeometry{0, sigma, sc.knobs.offset};
        }
    }
    key.purpose = kPurposeVelocities;
    RandomStream vrng(key);
    const ThermalVelocities v =
        thermal_velocities(vrng, sc.crystallize.start_temperature, mass, inertia, true);
    std::size_t site = 0;
    m.core.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        m.bodies[i].vx = v.vx[i];
        m.bodies[i].vy = v.vy[i];
        m.bodies[i].omega = v.omega[i];
        m.core[i] = site;
        site += m.bodies[i].geometry.n_sites();
    }
    return m;
}

// Body centres = core sites (reference + displacement).
double nkk_over_n(const State& st, const Mixture& m, const Box& box, double sigma, double* edges) {
    PhaseTimer timer(AppPhase::analysis); // between advances: not the engine's sampling
    const std::size_t n = m.core.size();
    std::vector<double> x(n), y(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t s = m.core[i];
        x[i] = st.xr[s] + st.ux[s];
        y[i] = st.yr[s] + st.uy[s];
    }
    VoronoiOptions o;
    o.sigma = sigma;
    VoronoiNkk r;
    try {
        r = voronoi_nkk(x, y, box, m.knobbed, o);
    } catch (const std::invalid_argument& e) { // a grain crossed a wall or left the cell
        throw std::runtime_error(std::string("the mixture left the box: ") + e.what() +
                                 "; lower crystallize.start_temperature or dynamics.dt");
    }
    if (edges)
        *edges = static_cast<double>(r.n_edges);
    return static_cast<double>(r.n_kk) / static_cast<double>(n);
}

double dt_for(const Scene& sc, const State& st) {
    const StabilityEstimate e = estimate_body_stability(st, sc.law);
    TimeStepChoice c;
    c.dt_limit = e.dt_limit;
    c.omega_max_estimate = e.omega_max;
    c.dt = sc.dynamics.dt > 0.0 ? sc.dynamics.dt : sc.dynamics.dt_safety * e.dt_limit;
    if (!(c.dt < c.dt_limit))
        throw SceneError(dt_limit_error(sc, c));
    // A grain 5 thermal widths fast must move less than sigma / 50 per step: hotter starts
    // tunnel through knobs and walls (and leave the box) instead of colliding.
    double m_min = std::numeric_limits<double>::infinity();
    for (double im : st.inv_mass)
        if (im > 0.0 && std::isfinite(im))
            m_min = std::min(m_min, 1.0 / im);
    const double sigma = sc.lattice.sigma;
    const double t_max = m_min * std::pow(0.02 * sigma / (5.0 * c.dt), 2.0);
    if (!(sc.crystallize.start_temperature <= t_max))
        throw SceneError(sc.source + ": key 'crystallize.start_temperature' = " +
                         std::to_string(sc.crystallize.start_temperature) +
                         " is too hot for the time step " + std::to_string(c.dt) +
                         ": a grain of mass " + std::to_string(m_min) +
                         " would move more than sigma/50 per step; use at most " +
                         std::to_string(t_max) + " (or a smaller dynamics.dt)");
    return c.dt;
}

nlohmann::json run_ic(const Scene& sc, const Snapshot& lattice, std::size_t ic) {
    const Scene::Crystallize& c = sc.crystallize;
    const Mixture m = make_mixture(sc, lattice, ic);
    State st = make_body_state(lattice.box, sc.law.eps, m.bodies);
    const double dt = dt_for(sc, st);
    Simulation sim(std::move(st), sc.law, dt, 1, scene_skin(sc));
    const bool momentum_fixed = lattice.box.periodic_x && lattice.box.periodic_y;
    nlohmann::json rows = nlohmann::json::array();
    double liquid_sum = 0.0, edge_sum = 0.0;
    long liquid_samples = 0;
    auto sample = [&](int phase) {
        double edges = 0.0;
        const double q = nkk_over_n(sim.state(), m, lattice.box, sc.lattice.sigma, &edges);
        const double T = kinetic_temperature(sim.state(), momentum_fixed).temperature;
        rows.push_back({sim.time(), T, q, phase, edges});
        if (phase == 0) {
            liquid_sum += q;
            edge_sum += edges;
            ++liquid_samples;
        }
        return T;
    };
    // The first sample is the random placement itself, so a zero melt time still has a liquid.
    const double T0 = sample(0);
    const long melt_steps = static_cast<long>(std::ceil(c.melt_time / dt));
    for (long s = 0; s < melt_steps; s += c.sample_every) {
        sim.advance(std::min(c.sample_every, melt_steps - s));
        sample(0);
    }
    sim.set_damping(c.damping);
    sim.set_rotational_damping(c.rotational_damping);
    const double t_melt = sim.time();
    std::string stopped_by = "budget";
    double T = kinetic_temperature(sim.state(), momentum_fixed).temperature;
    while (sim.time() - t_melt < c.max_time * (1.0 - 1e-12)) {
        const long left = static_cast<long>(std::ceil((c.max_time - (sim.time() - t_melt)) / dt));
        sim.advance(std::max(1L, std::min(c.sample_every, left)));
        T = sample(1);
        if (T < c.stop_temperature) {
            stopped_by = "temperature";
            break;
        }
    }
    const nlohmann::json& last = rows.back();
    nlohmann::json j;
    j["ic"] = ic;
    j["dt"] = dt;
    j["start_temperature"] = T0;
    j["liquid_samples"] = liquid_samples;
    j["liquid_nkk_over_n"] = liquid_samples > 0 ? liquid_sum / liquid_samples : NAN;
    j["liquid_mean_edges"] = liquid_samples > 0 ? edge_sum / liquid_samples : NAN;
    j["final_nkk_over_n"] = last[2];
    j["final_temperature"] = last[1];
    j["steps"] = sim.step_index();
    j["cooling_time"] = sim.time() - t_melt;
    j["stopped_by"] = stopped_by;
    j["rows"] = rows;
    return j;
}

// Mean and standard error over initial conditions.
nlohmann::json mean_and_error(const std::vector<double>& v) {
    const double n = static_cast<double>(v.size());
    double s = 0.0, s2 = 0.0;
    for (double x : v)
        s += x;
    const double mean = s / n;
    for (double x : v)
        s2 += (x - mean) * (x - mean);
    const double se = v.size() > 1 ? std::sqrt(s2 / (n - 1) / n) : 0.0;
    return {{"mean", mean}, {"stderr", se}};
}

constexpr const char* kHeader = "ic,time,temperature,nkk_over_n";

MeasureResult run_crystallize(const MeasureInput& in) {
    const auto t0 = std::chrono::steady_clock::now();
    const Scene& sc = in.scene;
    const Snapshot lattice = build_snapshot(sc);
    const std::size_t n = lattice.size();
    // Checked here, not when the scene loads: other commands' scenes leave the knobs alone.
    if (sc.knobs.n != 0 && sc.knobs.n != 3 && sc.knobs.n != 6)
        throw SceneError(sc.source + ": key 'knobs.n' must be 0, 3 or 6, got " +
                         std::to_string(sc.knobs.n));
    if (static_cast<std::size_t>(sc.knobs.count) > n)
        throw SceneError(sc.source + ": key 'knobs.count' = " + std::to_string(sc.knobs.count) +
                         " is more than the " + std::to_string(n) + " grains of the lattice");
    // Refuse the time step before any job starts (every IC has the same limit up to the
    // orientation-independent body bound).
    {
        const Mixture m = make_mixture(sc, lattice, 0);
        (void)dt_for(sc, make_body_state(lattice.box, sc.law.eps, m.bodies));
    }
    const auto results = run_parallel_jobs(
        static_cast<std::size_t>(sc.crystallize.initial_conditions), in.threads, "crystallize",
        [&](std::size_t ic) { return run_ic(sc, lattice, ic); }, in.progress);
    rethrow_first_error(results);
    PhaseTimer timer(AppPhase::analysis);
    CsvTable t{"crystallize.csv", kHeader, {}};
    nlohmann::json per = nlohmann::json::array();
    std::vector<double> finals, liquids;
    double edges = 0.0;
    for (const JobResult& r : results) {
        nlohmann::json j = r.value;
        for (const auto& row : j["rows"])
            t.rows.push_back({j["ic"].get<double>(), row[0].get<double>(), row[1].get<double>(),
                              row[2].get<double>()});
        j.erase("rows");
        finals.push_back(j["final_nkk_over_n"].get<double>());
        liquids.push_back(j["liquid_nkk_over_n"].get<double>());
        edges += j["liquid_mean_edges"].get<double>();
        per.push_back(j);
    }
    edges /= static_cast<double>(results.size());
    const double k = static_cast<double>(sc.knobs.count), nn = static_cast<double>(n);
    nlohmann::json s;
    s["ensemble"] = "constant volume (no barostat)";
    s["n_grains"] = n;
    s["n_knobbed"] = sc.knobs.count;
    s["knobs_per_grain"] = sc.knobs.n;
    s["box"] = {{"lx", lattice.box.Lx},
                {"ly", lattice.box.Ly},
                {"periodic_x", lattice.box.periodic_x},
                {"periodic_y", lattice.box.periodic_y}};
    s["packing_fraction_cores"] =
        nn * std::numbers::pi * sc.lattice.sigma * sc.lattice.sigma / 4.0 / lattice.box.area();
    s["dt"] = per[0]["dt"];
    s["temperature_dof"] = lattice.box.periodic_x && lattice.box.periodic_y
                               ? "2 per grain less 2 (momentum fixed), 1 per knobbed grain"
                               : "2 per grain, 1 per knobbed grain (walls: momentum not fixed)";
    s["rotational_damping"] = sc.crystallize.rotational_damping;
    s["initial_conditions"] = per;
    s["final_nkk_over_n"] = mean_and_error(finals);
    s["liquid_nkk_over_n"] = mean_and_error(liquids);
    // Knobs placed at random on a graph of E edges: E[N_kk] = E k (k - 1) / (N (N - 1)).
    s["liquid_mean_edges"] = edges;
    s["random_placement_nkk_over_n"] = edges * k * (k - 1.0) / (nn * (nn - 1.0)) / nn;
    s["wall_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    MeasureResult r;
    r.summary = s;
    r.tables.push_back(std::move(t));
    return r;
}

void report_crystallize(const MeasureInput&, const MeasureResult& r) {
    const nlohmann::json& j = r.summary;
    std::printf("crystallize (constant volume): %d knobbed (%d knobs) of %d grains, dt %.4g\n",
                j["n_knobbed"].get<int>(), j["knobs_per_grain"].get<int>(),
                j["n_grains"].get<int>(), j["dt"].get<double>());
    std::printf("  %-4s %-10s %-10s %-10s %-10s %s\n", "ic", "liquid", "final", "final T", "steps",
                "stopped by");
    for (const auto& c : j["initial_conditions"])
        std::printf("  %-4d %-10.4f %-10.4f %-10.3g %-10ld %s\n", c["ic"].get<int>(),
                    c["liquid_nkk_over_n"].get<double>(), c["final_nkk_over_n"].get<double>(),
                    c["final_temperature"].get<double>(), c["steps"].get<long>(),
                    c["stopped_by"].get<std::string>().c_str());
    std::printf(
        "  N_kk/N liquid %.4f +- %.4f (random placement %.4f), final %.4f +- %.4f, %.2f s\n",
        j["liquid_nkk_over_n"]["mean"].get<double>(),
        j["liquid_nkk_over_n"]["stderr"].get<double>(),
        j["random_placement_nkk_over_n"].get<double>(), j["final_nkk_over_n"]["mean"].get<double>(),
        j["final_nkk_over_n"]["stderr"].get<double>(), j["wall_seconds"].get<double>());
}

} // namespace

MeasurementEntry crystallize_measurement() {
    MeasurementEntry m;
    m.name = "crystallize";
    m.run = run_crystallize;
    m.report = report_crystallize;
    SweepTable& s = m.sweep;
    s.csv_header = "value,liquid_nkk_over_n,liquid_stderr,final_nkk_over_n,final_stderr,"
                   "wall_seconds";
    s.point = [](const MeasureInput& in) {
        MeasureInput one{in.scene, in.text, in.sets, 1, false};
        nlohmann::json j = run_crystallize(one).summary;
        j.erase("initial_conditions");
        return j;
    };
    s.summary_fields = [](const Scene& base) {
        return nlohmann::json{{"scene_source", base.source}, {"ensemble", "constant volume"}};
    };
    s.print_header = [](const std::string& over) {
        std::printf("%-14s %-10s %-10s %s\n", over.c_str(), "liquid", "final", "wall s");
    };
    s.add_point = [](double value, nlohmann::json r, SweepOutput& out) {
        r["value"] = value;
        const double l = r["liquid_nkk_over_n"]["mean"].get<double>();
        const double f = r["final_nkk_over_n"]["mean"].get<double>();
        out.rows.push_back({value, l, r["liquid_nkk_over_n"]["stderr"].get<double>(), f,
                            r["final_nkk_over_n"]["stderr"].get<double>(),
                            r["wall_seconds"].get<double>()});
        std::printf("%-14.6g %-10.4f %-10.4f %.2f\n", value, l, f, r["wall_seconds"].get<double>());
        return r;
    };
    return m;
}

} // namespace grains
