#include "knobbed_mixture.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "random_stream.hpp"
#include "run_timing.hpp"
#include "time_step.hpp"

namespace grains {

namespace {

// Purposes of the streams of one initial condition (and copy).
constexpr std::uint64_t kPurposeKnobs = 1, kPurposeVelocities = 2, kPurposeOrientation = 3;

std::string hex(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%a", v);
    return buf;
}

double unhex(const nlohmann::json& j) {
    const std::string s = j.get<std::string>();
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0')
        throw std::runtime_error("checkpoint: '" + s + "' is not a number");
    return v;
}

// Composite body index of each core site (-1: a plain grain).
std::vector<long> body_of_core(const State& st) {
    std::vector<long> b(st.size(), -1);
    for (std::size_t k = 0; k < st.bodies.size(); ++k)
        b[st.bodies.first[k]] = static_cast<long>(k);
    return b;
}

} // namespace

Mixture make_mixture(const Scene& sc, const Snapshot& lattice, std::size_t ic, std::size_t copy) {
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
    key.copy = copy;
    key.purpose = kPurposeOrientation;
    RandomStream orng(key);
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
            b.theta = 2.0 * std::numbers::pi * orng.uniform();
        } else {
            b.geometry = KnobGeometry{0, sigma, sc.knobs.offset};
        }
    }
    key.purpose = kPurposeVelocities;
    RandomStream vrng(key);
    const ThermalVelocities v = thermal_velocities(vrng, sc.crystallize.start_temperature, mass,
                                                   inertia, true, momentum_fixed(lattice.box));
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

double crystallize_dt(const Scene& sc, const State& st) {
    const StabilityEstimate e = estimate_body_stability(st, sc.law);
    TimeStepChoice c;
    c.dt_limit = e.dt_limit;
    c.omega_max_estimate = e.omega_max;
    c.dt = sc.dynamics.dt > 0.0 ? sc.dynamics.dt : sc.dynamics.dt_safety * e.dt_limit;
    if (!(std::isfinite(e.omega_max) && c.dt > 0.0))
        throw SceneError(sc.source + ": key 'knobs.inertia' = " +
                         [&] {
                             char b[32];
                             std::snprintf(b, sizeof b, "%g", sc.knobs.inertia);
                             return std::string(b);
                         }() +
                         " leaves no stable time step (a knob's spin is too light); use 0 for "
                         "m sigma^2 / 8");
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

RestartPoint start_point(const Scene& sc, const Box& box, const Mixture& m, double dt) {
    RestartPoint c;
    c.bodies = m.bodies;
    c.lx = box.Lx;
    c.ly = box.Ly;
    c.dt = dt;
    c.baro_mass = sc.crystallize.barostat_mass;
    c.baro_damping = sc.crystallize.barostat_damping;
    return c;
}

RestartPoint restart_point_of(const Simulation& sim, const Mixture& m, double time,
                              double baro_mass, double baro_damping) {
    const State& st = sim.state();
    const std::vector<long> body = body_of_core(st);
    RestartPoint c;
    c.lx = st.box.Lx;
    c.ly = st.box.Ly;
    c.time = time;
    c.dt = sim.dt();
    c.baro_mass = baro_mass;
    c.baro_damping = baro_damping;
    c.bodies = m.bodies;
    for (std::size_t i = 0; i < m.bodies.size(); ++i) {
        const std::size_t s = m.core[i];
        BodySpec& b = c.bodies[i];
        b.x = st.box.wrap_x(st.xr[s] + st.ux[s]);
        b.y = st.box.wrap_y(st.yr[s] + st.uy[s]);
        b.vx = st.vx[s];
        b.vy = st.vy[s];
        b.mass = 1.0 / st.inv_mass[s];
        if (body[s] >= 0) {
            const std::size_t k = static_cast<std::size_t>(body[s]);
            b.theta = st.bodies.theta[k];
            b.omega = st.bodies.omega[k];
            b.inertia = st.bodies.inertia[k];
        }
    }
    return c;
}

nlohmann::json restart_point_json(const RestartPoint& c) {
    nlohmann::json b = nlohmann::json::array();
    for (const BodySpec& s : c.bodies)
        b.push_back({hex(s.x), hex(s.y), hex(s.theta), hex(s.vx), hex(s.vy), hex(s.omega),
                     hex(s.mass), hex(s.inertia), s.geometry.n_knobs, hex(s.geometry.sigma),
                     hex(s.geometry.offset)});
    return {{"lx", hex(c.lx)},
            {"ly", hex(c.ly)},
            {"time", hex(c.time)},
            {"dt", hex(c.dt)},
            {"baro_mass", hex(c.baro_mass)},
            {"baro_damping", hex(c.baro_damping)},
            {"bodies", b}};
}

RestartPoint restart_point_from_json(const nlohmann::json& j) {
    RestartPoint c;
    c.lx = unhex(j.at("lx"));
    c.ly = unhex(j.at("ly"));
    c.time = unhex(j.at("time"));
    c.dt = unhex(j.at("dt"));
    c.baro_mass = unhex(j.at("baro_mass"));
    c.baro_damping = unhex(j.at("baro_damping"));
    for (const auto& b : j.at("bodies")) {
        BodySpec s;
        s.x = unhex(b.at(0));
        s.y = unhex(b.at(1));
        s.theta = unhex(b.at(2));
        s.vx = unhex(b.at(3));
        s.vy = unhex(b.at(4));
        s.omega = unhex(b.at(5));
        s.mass = unhex(b.at(6));
        s.inertia = unhex(b.at(7));
        s.geometry = KnobGeometry{b.at(8).get<int>(), unhex(b.at(9)), unhex(b.at(10))};
        c.bodies.push_back(s);
    }
    return c;
}

bool momentum_fixed(const Box& box) {
    return box.periodic_x && box.periodic_y;
}

Simulation start_trajectory(const Scene& sc, const Box& lattice_box, const RestartPoint& c,
                            bool cooling) {
    Box box = lattice_box;
    box.Lx = c.lx;
    box.Ly = c.ly;
    Simulation sim(make_body_state(box, sc.law.eps, c.bodies), sc.law, c.dt, 1, scene_skin(sc));
    sim.use_absolute_positions(); // a thermal run: no displacement below a coordinate's rounding
    if (cooling) {
        sim.set_damping(sc.crystallize.damping);
        sim.set_rotational_damping(sc.crystallize.rotational_damping);
    }
    if (sc.crystallize.constant_pressure) {
        if (momentum_fixed(box))
            sim.set_barostat(BoxBarostat{sc.crystallize.pressure, c.baro_mass, c.baro_damping});
        else
            sim.set_piston(WallPiston{sc.crystallize.pressure, c.baro_mass, c.baro_damping});
    }
    return sim;
}

bool pressure_settled(const Scene& sc, const Simulation& sim) {
    const Scene::Crystallize& c = sc.crystallize;
    if (!c.constant_pressure)
        return true;
    const double p =
        sim.piston_on() ? sim.wall_force() / sim.state().box.Lx : sim.barostat_pressure();
    return std::abs(p / c.pressure - 1.0) < c.pressure_tolerance;
}

void resolved_barostat(const Simulation& sim, double& mass, double& damping) {
    mass = 0.0;
    damping = -1.0;
    if (sim.barostat_on()) {
        mass = sim.barostat().mass;
        damping = sim.barostat().damping;
    } else if (sim.piston_on()) {
        mass = sim.piston().mass;
        damping = sim.piston().damping;
    }
}

namespace {

struct Centres {
    std::vector<double> x, y;
};

// Body centres = core sites (reference + displacement).
Centres body_centres(const State& st, const Mixture& m) {
    const std::size_t n = m.core.size();
    Centres c{std::vector<double>(n), std::vector<double>(n)};
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t s = m.core[i];
        c.x[i] = st.xr[s] + st.ux[s];
        c.y[i] = st.yr[s] + st.uy[s];
    }
    return c;
}

VoronoiGraph centre_graph(const Box& box, const Centres& c, double sigma) {
    VoronoiOptions o;
    o.sigma = sigma;
    try {
        return voronoi_neighbours(c.x, c.y, box, o);
    } catch (const std::invalid_argument& e) { // a grain crossed a wall or left the cell
        throw std::runtime_error(std::string("the mixture left the box: ") + e.what() +
                                 "; lower crystallize.start_temperature or dynamics.dt");
    }
}

double psi6_of(const VoronoiGraph& g, const Centres& c, const Box& box) {
    const std::size_t n = c.x.size();
    std::vector<std::complex<double>> sum(n);
    std::vector<int> count(n, 0);
    for (const auto& [i, j] : g.edges) {
        double dx = c.x[j] - c.x[i], dy = c.y[j] - c.y[i];
        if (box.periodic_x)
            dx -= box.Lx * std::round(dx / box.Lx);
        if (box.periodic_y)
            dy -= box.Ly * std::round(dy / box.Ly);
        const std::complex<double> e = std::polar(1.0, 6.0 * std::atan2(dy, dx)); // same from j
        sum[i] += e;
        sum[j] += e;
        ++count[i];
        ++count[j];
    }
    double total = 0.0;
    for (std::size_t i = 0; i < n; ++i)
        total += count[i] > 0 ? std::abs(sum[i]) / count[i] : 0.0;
    return total / static_cast<double>(n);
}

} // namespace

VoronoiNkk mixture_nkk(const State& st, const Mixture& m, double sigma) {
    PhaseTimer timer(AppPhase::analysis); // between advances: not the engine's sampling
    return knobbed_pairs(centre_graph(st.box, body_centres(st, m), sigma), m.knobbed);
}

double local_psi6(const State& st, const Mixture& m, double sigma) {
    PhaseTimer timer(AppPhase::analysis);
    const Centres c = body_centres(st, m);
    return psi6_of(centre_graph(st.box, c, sigma), c, st.box);
}

PathSample sample_of(const Simulation& sim, const Mixture& m, double sigma, double time, int phase,
                     long round) {
    PathSample s;
    const State& st = sim.state();
    // One triangulation serves N_kk and psi6.
    VoronoiNkk r;
    {
        PhaseTimer timer(AppPhase::analysis);
        const Centres c = body_centres(st, m);
        VoronoiGraph g = centre_graph(st.box, c, sigma);
        s.psi6 = psi6_of(g, c, st.box);
        r = knobbed_pairs(std::move(g), m.knobbed);
    }
    s.time = time;
    s.temperature = kinetic_temperature(sim.state(), momentum_fixed(sim.state().box)).temperature;
    s.nkk = static_cast<long>(r.n_kk);
    s.edges = static_cast<long>(r.n_edges);
    s.nkk_over_n = static_cast<double>(r.n_kk) / static_cast<double>(m.core.size());
    s.area = sim.state().box.area();
    s.phase = phase;
    s.round = round;
    return s;
}

nlohmann::json sample_json(const PathSample& s) {
    return {
        hex(s.time), hex(s.temperature), hex(s.nkk_over_n), hex(s.area), s.phase, s.round, s.nkk,
        s.edges,     hex(s.psi6)};
}

PathSample sample_from_json(const nlohmann::json& j) {
    PathSample s;
    s.time = unhex(j.at(0));
    s.temperature = unhex(j.at(1));
    s.nkk_over_n = unhex(j.at(2));
    s.area = unhex(j.at(3));
    s.phase = j.at(4).get<int>();
    s.round = j.at(5).get<long>();
    s.nkk = j.at(6).get<long>();
    s.edges = j.at(7).get<long>();
    s.psi6 = unhex(j.at(8));
    return s;
}

nlohmann::json snapshot_json(const Simulation& sim, const Mixture& m, const Scene& sc,
                             std::size_t ic, double time) {
    const State& st = sim.state();
    const RestartPoint c = restart_point_of(sim, m, time, 0.0, -1.0);
    const VoronoiNkk r = mixture_nkk(st, m, sc.lattice.sigma);
    nlohmann::json bodies = nlohmann::json::array();
    for (std::size_t i = 0; i < c.bodies.size(); ++i)
        bodies.push_back({{"x", c.bodies[i].x},
                          {"y", c.bodies[i].y},
                          {"theta", c.bodies[i].theta},
                          {"mass", c.bodies[i].mass},
                          {"knobbed", static_cast<bool>(m.knobbed[i])}});
    nlohmann::json pairs = nlohmann::json::array();
    for (const auto& [a, b] : r.kk_edges)
        pairs.push_back({a, b});
    return {{"ic", ic},
            {"time", time},
            {"nkk", r.n_kk},
            {"temperature", kinetic_temperature(st, momentum_fixed(st.box)).temperature},
            {"box",
             {{"lx", st.box.Lx},
              {"ly", st.box.Ly},
              {"periodic_x", st.box.periodic_x},
              {"periodic_y", st.box.periodic_y}}},
            {"sigma", sc.lattice.sigma},
            {"knobs_per_grain", sc.knobs.n},
            {"knob_offset", sc.knobs.offset * sc.lattice.sigma},
            {"knob_diameter", knob_diameter(sc.lattice.sigma)},
            {"bodies", bodies},
            {"kk_pairs", pairs}};
}

} // namespace grains
