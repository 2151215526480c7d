#include "protocols/knobbed_mixture.hpp"
#include "protocols/crystallize_run.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "barostat_method.hpp"
#include "langevin_method.hpp"
#include "model/knobbed_body.hpp"
#include "model/walls.hpp"
#include "order_parameters.hpp"
#include "piston_method.hpp"
#include "protocols/number_text.hpp"
#include "protocols/phase_timer.hpp"
#include "random_stream.hpp"
#include "time_step.hpp"

namespace grains {

namespace {

// Purposes of the streams of one initial condition (and copy).
constexpr std::uint64_t kPurposeKnobs = 1, kPurposeVelocities = 2, kPurposeOrientation = 3;

// Composite body index of each core site (-1: a plain grain).
std::vector<long> body_of_core(const State& st) {
    std::vector<long> b(st.size(), -1);
    for (std::size_t k = 0; k < st.bodies.size(); ++k)
        b[st.bodies.first[k]] = static_cast<long>(k);
    return b;
}

// Body centres binned on a grid of cells at least `cell` wide (one cell across a side shorter
// than three): the bodies whose knobs can reach a site are in its cell and the eight around it.
class CentreGrid {
  public:
    CentreGrid(const std::vector<BodySpec>& bodies, const Box& box, double cell) : box_(box) {
        nx_ = std::max(1, static_cast<int>(box.Lx / cell));
        ny_ = std::max(1, static_cast<int>(box.Ly / cell));
        nx_ = nx_ < 3 ? 1 : nx_;
        ny_ = ny_ < 3 ? 1 : ny_;
        cells_.resize(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_));
        for (std::size_t j = 0; j < bodies.size(); ++j)
            cells_[index(cx(bodies[j].x), cy(bodies[j].y))].push_back(j);
    }
    template <class F> void near(double x, double y, F&& f) const {
        const int ix = cx(x), iy = cy(y);
        const int rx = nx_ > 1 ? 1 : 0, ry = ny_ > 1 ? 1 : 0;
        for (int dy = -ry; dy <= ry; ++dy) {
            int jy = iy + dy;
            if (jy < 0 || jy >= ny_) {
                if (!box_.periodic_y)
                    continue;
                jy = (jy + ny_) % ny_;
            }
            for (int dx = -rx; dx <= rx; ++dx)
                for (std::size_t j : cells_[index((ix + dx + nx_) % nx_, jy)])
                    f(j);
        }
    }

  private:
    int cx(double x) const {
        const double w = box_.periodic_x ? x - box_.Lx * std::floor(x / box_.Lx) : x;
        return std::clamp(static_cast<int>(w / box_.Lx * nx_), 0, nx_ - 1);
    }
    int cy(double y) const {
        const double w = box_.periodic_y ? y - box_.Ly * std::floor(y / box_.Ly) : y;
        return std::clamp(static_cast<int>(w / box_.Ly * ny_), 0, ny_ - 1);
    }
    std::size_t index(int ix, int iy) const {
        return static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx_) +
               static_cast<std::size_t>(ix);
    }
    Box box_;
    int nx_ = 1, ny_ = 1;
    std::vector<std::vector<std::size_t>> cells_;
};

// Above this start overlap energy (eps) of a knobbed body's knobs a drawn turn is replaced
// (clear_turn). The shipped scenes at their offset 0.5 start below 0.02 (walls) and at 0
// (periodic): their placements are as they were.
constexpr double kHotTurn = 0.1;

// The turn of knobbed body i (make_mixture): theta0, the drawn one, unless its knobs touch a
// wall or overlap the other bodies' cores and the knobs of the bodies turned before it by more
// than kHotTurn eps; then the turn of least such energy with no knob on a wall, over a grid of
// 720 turns per knob period from theta0 and the best turn against the nearer wall (one knob
// pointing away from it). A knob at offset ~1 reaches into its neighbours' cores: random turns
// start those overlaps at up to ~eps / 2 each, which heated the liquid ~40-fold (T ~ 0.04 from
// 1e-3 on scenes/crystallize.toml), hot enough for a core to cross the soft mirror-ghost wall
// (barrier eps / 4) within a melt.
double clear_turn(const std::vector<BodySpec>& bodies, const std::vector<bool>& knobbed,
                  const CentreGrid& grid, std::size_t i, const Box& box, double theta0) {
    const BodySpec& b = bodies[i];
    const KnobGeometry& g = b.geometry;
    const double sigma = g.sigma, dk = g.knob_diameter();
    const double period = 2.0 * std::numbers::pi / g.n_knobs;
    auto energy = [&](double theta) {
        const BodySites own = body_sites(g, b.x, b.y, theta);
        double e = 0.0;
        for (std::size_t k = 1; k < own.count; ++k) {
            const Site& s = own.site[k];
            if (box.has_walls() && touches_a_wall(box.Ly, s.y, dk))
                return std::numeric_limits<double>::infinity();
            grid.near(s.x, s.y, [&](std::size_t j) {
                if (j == i)
                    return;
                const BodySites other = body_sites(
                    j < i && knobbed[j] ? bodies[j].geometry : KnobGeometry{0, sigma, g.offset},
                    bodies[j].x, bodies[j].y, bodies[j].theta);
                for (const Site& o : other) {
                    const double dx = box.image_dx(s.x - o.x), dy = box.image_dy(s.y - o.y);
                    const double c = 0.5 * (dk + o.diameter), r = std::sqrt(dx * dx + dy * dy);
                    if (r < c)
                        e += 0.5 * (1.0 - r / c) * (1.0 - r / c);
                }
            });
        }
        return e;
    };
    double best = theta0, e_best = energy(theta0);
    if (!(e_best > kHotTurn))
        return theta0;
    constexpr int kGrid = 720;
    for (int k = 1; k < kGrid && e_best > 0.0; ++k) {
        const double t = theta0 + period * k / kGrid;
        const double e = energy(t);
        if (e < e_best)
            best = t, e_best = e;
    }
    const double away = (b.y < 0.5 * box.Ly ? 0.5 : -0.5) * std::numbers::pi +
                        (g.n_knobs % 2 == 0 ? 0.5 * period : 0.0);
    if (box.has_walls() && (std::isinf(e_best) || energy(away) < e_best))
        best = away;
    return best;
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
    const double span = y_max - y_min;
    const double fy_walls = span > 0.0 ? (box.Ly - 2.0 * y_lo) / span : 0.0;
    const bool spread_walls = fy_walls >= 1.0; // never squeeze the rows
    // Otherwise (a long knob: knobs.offset above ~0.75 in the shipped cell) the knobbed grains
    // of the outer rows are turned so that no knob touches a wall, which needs the rows only as
    // far off the walls as a knob's reach towards the wall at the best turn, offset cos(pi/n) +
    // knob radius (one knob pointing away from the wall for n = 3). The rows keep the lattice's
    // spacing (build_snapshot centred them) when that leaves the room, else they are squeezed
    // down to where the cores of neighbouring rows, opened by fx in x, still clear each other.
    // (Before, this case spread the rows by the periodic factor fy, which put the outer rows
    // closer to the walls than the lattice had them: knob centres started beyond a wall and
    // the start blew up, "grain N lies on or outside a wall".)
    const double n_knobs = sc.knobs.n > 0 ? static_cast<double>(sc.knobs.n) : 3.0;
    const double turned_reach =
        std::max(0.5 * sigma, (sc.knobs.offset * std::cos(std::numbers::pi / n_knobs) +
                               0.5 * knob_diameter(1.0)) *
                                  sigma * (1.0 + 1e-3));
    // Six knobs cannot be turned off a wall without pointing two of them along the row into the
    // neighbours (at offset ~1 on scenes/crystallize.toml: start overlaps of ~1.2 eps per outer
    // grain, and a core crossed a wall within the melt): between walls their whole reach must
    // fit, as before.
    if (!box.periodic_y && !spread_walls && sc.knobs.n == 6 && sc.knobs.count > 0) {
        const double room = 0.5 * (box.Ly - span);
        throw SceneError(sc.label() + ": key 'knobs.offset' = " + number_text(sc.knobs.offset) +
                         " with knobs.n = 6 must be at most " +
                         number_text(room / (sigma * (1.0 + 1e-3)) - 0.5 * knob_diameter(1.0)) +
                         " between these walls: the outer rows lie " + number_text(room) +
                         " from the walls, and a knob's reach (offset + knob radius) must fit "
                         "there at every turn (three knobs can be turned clear); enlarge "
                         "lattice.ly or use knobs.n = 3");
    }
    double y_lo_turned = y_min, fy_turned = 1.0;
    if (!box.periodic_y && !spread_walls && turned_reach > y_min) {
        y_lo_turned = turned_reach;
        fy_turned = span > 0.0 ? (box.Ly - 2.0 * y_lo_turned) / span : 1.0;
        // Adjacent rows sit h fy apart and fx sigma / 2 aside: their cores clear at sigma.
        const double h = 0.5 * std::numbers::sqrt3 * sigma, dx = 0.5 * fx * sigma;
        const double fy_cores = dx < sigma ? std::sqrt(sigma * sigma - dx * dx) / h : 0.0;
        if (!(fy_turned >= fy_cores * (1.0 + 1e-3)))
            throw SceneError(sc.label() + ": key 'knobs.offset' = " + number_text(sc.knobs.offset) +
                             " with knobs.n = " + std::to_string(sc.knobs.n) +
                             ": the rows do not fit between the walls with the knobs clear of "
                             "them (the outer rows need " +
                             number_text(turned_reach) + " from each wall); enlarge lattice.ly");
    }
    m.bodies.resize(n);
    std::vector<double> mass(n), inertia(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        BodySpec& b = m.bodies[i];
        b.x = lattice.x[i] * fx; // periodic x: [0, nx sigma) onto [0, Lx)
        b.y = box.periodic_y ? lattice.y[i] * fy
              : spread_walls ? y_lo + (lattice.y[i] - y_min) * fy_walls
                             : y_lo_turned + (lattice.y[i] - y_min) * fy_turned;
    }
    // A knob reaches offset + its radius from its centre, a core sigma / 2 beyond that.
    const CentreGrid grid(m.bodies, box, (std::max(1.0, sc.knobs.offset) + 0.5) * sigma * 1.01);
    for (std::size_t i = 0; i < n; ++i) {
        BodySpec& b = m.bodies[i];
        b.mass = lattice.mass[i];
        mass[i] = b.mass;
        if (m.knobbed[i] && sc.knobs.n > 0) {
            b.geometry = KnobGeometry{sc.knobs.n, sigma, sc.knobs.offset};
            b.inertia = sc.knobs.inertia > 0.0 ? sc.knobs.inertia
                                               : default_moment_of_inertia(b.mass, sigma);
            inertia[i] = b.inertia;
            b.theta = 2.0 * std::numbers::pi * orng.uniform();
            b.theta = clear_turn(m.bodies, m.knobbed, grid, i, box, b.theta);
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
    const StabilityEstimate e = estimate_stability(st, sc.law);
    const double dt0 = sc.dynamics.dt > 0.0 ? sc.dynamics.dt : sc.dynamics.dt_safety * e.dt_limit;
    if (!(std::isfinite(e.omega_max) && dt0 > 0.0))
        throw SceneError(sc.label() + ": key 'knobs.inertia' = " + number_text(sc.knobs.inertia) +
                         " leaves no stable time step (a knob's spin is too light); use 0 for "
                         "m sigma^2 / 8");
    double m_min = std::numeric_limits<double>::infinity();
    for (double im : st.inv_mass)
        if (im > 0.0 && std::isfinite(im))
            m_min = std::min(m_min, 1.0 / im);
    // The one policy, with no drive. The cooling's damping is applied exactly (stable for any
    // b) and only removes energy, so it does not bound the step: an overdamped cooling is
    // still a cooling (crystallize.damping = 1e6 runs as fast as 0.05).
    const TimeStepChoice c = choose_time_step(sc, e, m_min, {0.0, "crystallize.damping"}, false);
    // A grain 5 thermal widths fast must move less than sigma / 50 per step: hotter starts
    // tunnel through knobs and walls (and leave the box) instead of colliding.
    const double sigma = sc.lattice.sigma;
    const double t_max = m_min * std::pow(0.02 * sigma / (5.0 * c.dt), 2.0);
    if (!(sc.crystallize.start_temperature <= t_max))
        throw SceneError(sc.label() + ": key 'crystallize.start_temperature' = " +
                         number_text(sc.crystallize.start_temperature) +
                         " is too hot for the time step " + number_text(c.dt) +
                         ": a grain of mass " + number_text(m_min) +
                         " would move more than sigma/50 per step; use at most " +
                         number_text(t_max) + " (or a smaller dynamics.dt)");
    return c.dt;
}

namespace {

double lightest_body(const std::vector<BodySpec>& bodies) {
    double m_min = std::numeric_limits<double>::infinity();
    for (const BodySpec& b : bodies)
        m_min = std::min(m_min, b.mass);
    return m_min;
}

} // namespace

double barostat_time_of(const Scene& sc, const std::vector<BodySpec>& bodies) {
    const Scene::Crystallize& c = sc.crystallize;
    if (c.barostat_time > 0.0)
        return c.barostat_time;
    const double m_min = lightest_body(bodies);
    // The pressure falls with the temperature, whose kinetic part decays as exp(-2 b t / m):
    // the box must follow faster than that, for the lightest (the fastest cooling) body; and
    // ring ten times within the melt (at most a tenth of melt_time, or 2), whatever b is.
    const double cap = std::max(2.0, 0.1 * c.melt_time);
    return c.damping > 0.0 && std::isfinite(m_min) ? std::min(cap, 0.2 * m_min / (2.0 * c.damping))
                                                   : cap;
}

double cold_barostat_stiffness(const Scene& sc, const Box& box, std::size_t n_bodies) {
    const double sigma = sc.lattice.sigma, n = static_cast<double>(n_bodies);
    const double k_c = std::numbers::sqrt3 * sc.law.eps / (2.0 * sigma * sigma);
    const double a_c = n * 0.5 * std::numbers::sqrt3 * sigma * sigma;
    return momentum_fixed(box) ? k_c / a_c : k_c * box.Lx * box.Lx / a_c;
}

BarostatCoupling barostat_coupling(const Scene& sc, const Box& box,
                                   const std::vector<BodySpec>& bodies, double dt) {
    const Scene::Crystallize& c = sc.crystallize;
    BarostatCoupling r;
    r.time = barostat_time_of(sc, bodies);
    // The liquid's bulk modulus at its lower bound p (an ideal gas's; a denser fluid's is
    // larger, so it rings faster): the box (area A) or the wall (stiffness p Lx / Ly).
    const double stiffness =
        momentum_fixed(box) ? c.pressure / box.area() : c.pressure * box.Lx / box.Ly;
    const double omega = 2.0 * std::numbers::pi / r.time;
    r.mass = stiffness / (omega * omega);
    // The automatic coupling is no faster than the step resolves once the packing is cold: at
    // most omega dt = 0.45 there (measure_crystallize refuses a set one above 0.5).
    if (c.barostat_time <= 0.0) {
        const double w_ring =
            cold_barostat_stiffness(sc, box, bodies.size()) * dt * dt / (0.45 * 0.45);
        if (r.mass < w_ring) {
            r.mass = w_ring;
            r.floored = true;
        }
    }
    // A wall touches the grains: no lighter than the lightest body, so that no wall contact
    // rings faster than a grain-grain contact, which the step resolves (a wall of 5e-4 on
    // NkkvsT's scene, tau_p = 2, pumped energy in: the cold box swung between packing
    // fractions 0.42 and 0.85).
    if (!momentum_fixed(box)) {
        const double m_min = lightest_body(bodies);
        if (std::isfinite(m_min) && r.mass < m_min) {
            r.mass = m_min;
            r.floored = true;
        }
    }
    if (c.barostat_mass > 0.0) {
        r.mass = c.barostat_mass;
        r.floored = false;
    }
    r.ring_time = 2.0 * std::numbers::pi * std::sqrt(r.mass / stiffness);
    r.damping = c.barostat_damping >= 0.0 ? c.barostat_damping
                                          : 2.0 * std::sqrt(stiffness * r.mass); // critical
    return r;
}

RestartPoint start_point(const Scene& sc, const Box& box, const Mixture& m, double dt) {
    RestartPoint c;
    c.bodies = m.bodies;
    c.lx = box.Lx;
    c.ly = box.Ly;
    c.dt = dt;
    if (sc.crystallize.constant_pressure) {
        const BarostatCoupling b = barostat_coupling(sc, box, m.bodies, dt);
        c.baro_mass = b.mass;
        c.baro_damping = b.damping;
    }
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

bool momentum_fixed(const Box& box) {
    return box.periodic_x && box.periodic_y;
}

PressureLimit crystallize_pressure_limit(const Scene& sc, const Snapshot& lattice) {
    const Box& box = lattice.box;
    const double sigma = sc.lattice.sigma, eps = sc.law.eps;
    const double n = static_cast<double>(lattice.size());
    PressureLimit l;
    if (momentum_fixed(box)) {
        const double range = sigma + scene_skin(sc);
        const double side = std::min(box.Lx, box.Ly);
        // 1.2: the barostat overshoots the equilibrium area while it compresses the liquid
        // (offset 0 at p = 1.59 on scenes/crystallize_pressure.toml reached Lx = 2.597, below the
        // 2.6 the packing estimate gives for the equilibrium).
        const double a_min = box.area() * std::pow(1.2 * 2.0 * range / side, 2.0);
        const double a_hex = n * 0.5 * std::numbers::sqrt3 * sigma * sigma;
        const double delta = std::sqrt(a_hex / a_min) - 1.0;
        l.value = std::max(0.0, std::numbers::sqrt3 * eps / (sigma * sigma) * delta);
        l.reason = "the box barostat would shrink the box's shorter side below 1.2 times twice "
                   "the neighbour range sigma + skin = " +
                   number_text(range) + " (the cores' hexagonal packing at that pressure, area " +
                   number_text(a_hex) + " / (1 + p sigma^2 / (sqrt(3) eps))^2, needs at least " +
                   number_text(a_min) + ")";
    } else {
        const double nx = static_cast<double>(sc.lattice.nx);
        l.value = 0.125 * eps / sigma * nx / box.Lx;
        l.reason = "the piston's load p Lx over the " + std::to_string(sc.lattice.nx) +
                   " grains of a row along a wall must stay below an eighth of the largest wall "
                   "force eps / sigma (a core's centre on the wall)";
    }
    return l;
}

Simulation start_trajectory(const Scene& sc, const Box& lattice_box, const RestartPoint& c,
                            bool cooling) {
    Box box = lattice_box;
    box.Lx = c.lx;
    box.Ly = c.ly;
    Simulation sim(make_body_state(box, sc.law.eps, c.bodies), sc.law, c.dt, 1, scene_skin(sc),
                   command_ledger());
    sim.use_absolute_positions(); // a thermal run: no displacement below a coordinate's rounding
    if (cooling) {
        sim.set_damping(sc.crystallize.damping);
        sim.set_rotational_damping(sc.crystallize.rotational_damping);
    }
    if (sc.crystallize.constant_pressure) {
        if (momentum_fixed(box))
            sim.add_method<BarostatMethod>(
                BoxBarostat{sc.crystallize.pressure, c.baro_mass, c.baro_damping});
        else
            sim.add_method<PistonMethod>(
                WallPiston{sc.crystallize.pressure, c.baro_mass, c.baro_damping});
    }
    return sim;
}

double measured_pressure(const Simulation& sim) {
    const PistonMethod* piston = sim.method<PistonMethod>();
    const BarostatMethod* baro = sim.method<BarostatMethod>();
    return piston ? piston->wall_force() / sim.state().box.Lx : (baro ? baro->pressure() : 0.0);
}

bool pressure_settled(const Scene& sc, const Simulation& sim) {
    const Scene::Crystallize& c = sc.crystallize;
    if (!c.constant_pressure)
        return true;
    return std::abs(measured_pressure(sim) / c.pressure - 1.0) < c.pressure_tolerance;
}

void resolved_barostat(const Simulation& sim, double& mass, double& damping) {
    mass = 0.0;
    damping = -1.0;
    if (const BarostatMethod* b = sim.method<BarostatMethod>()) {
        mass = b->settings().mass;
        damping = b->settings().damping;
    } else if (const PistonMethod* p = sim.method<PistonMethod>()) {
        mass = p->settings().mass;
        damping = p->settings().damping;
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
        // No advice: the start temperature is already held cool enough for the step
        // (crystallize_dt), and a lower one or a smaller dt was never seen to help; the cases
        // found (long knobs between walls, a piston pushing cores through a wall) are fixed or
        // refused up front.
        throw std::runtime_error(std::string("the mixture left the box: ") + e.what());
    }
}

} // namespace

VoronoiNkk mixture_nkk(const State& st, const Mixture& m, double sigma) {
    PhaseTimer timer(AppPhase::analysis); // between advances: not the engine's sampling
    return knobbed_pairs(centre_graph(st.box, body_centres(st, m), sigma), m.knobbed);
}

double local_psi6(const State& st, const Mixture& m, double sigma) {
    PhaseTimer timer(AppPhase::analysis);
    const Centres c = body_centres(st, m);
    return mean_local_psi6(centre_graph(st.box, c, sigma), c.x, c.y, st.box);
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
        s.psi6 = mean_local_psi6(g, c.x, c.y, st.box);
        r = knobbed_pairs(std::move(g), m.knobbed);
    }
    s.time = time;
    // A Langevin bath exchanges momentum with the grains: their centre of mass is free then.
    const bool fixed = momentum_fixed(st.box) && sim.method<LangevinMethod>() == nullptr;
    s.temperature = kinetic_temperature(st, fixed).temperature;
    s.nkk = static_cast<long>(r.n_kk);
    s.edges = static_cast<long>(r.n_edges);
    s.nkk_over_n = static_cast<double>(r.n_kk) / static_cast<double>(m.core.size());
    s.area = sim.state().box.area();
    s.pressure = measured_pressure(sim);
    s.phase = phase;
    s.round = round;
    return s;
}

MixtureSnapshot snapshot_of(const Simulation& sim, const Mixture& m, const Scene& sc,
                            std::size_t ic, double time) {
    const State& st = sim.state();
    const RestartPoint c = restart_point_of(sim, m, time, 0.0, -1.0);
    const VoronoiNkk r = mixture_nkk(st, m, sc.lattice.sigma);
    MixtureSnapshot s;
    s.ic = ic;
    s.time = time;
    s.nkk = static_cast<long>(r.n_kk);
    s.temperature = kinetic_temperature(st, momentum_fixed(st.box)).temperature;
    s.lx = st.box.Lx;
    s.ly = st.box.Ly;
    s.periodic_x = st.box.periodic_x;
    s.periodic_y = st.box.periodic_y;
    s.sigma = sc.lattice.sigma;
    s.knobs_per_grain = sc.knobs.n;
    s.knob_offset = sc.knobs.offset * sc.lattice.sigma;
    s.knob_diameter = knob_diameter(sc.lattice.sigma);
    for (std::size_t i = 0; i < c.bodies.size(); ++i)
        s.bodies.push_back({c.bodies[i].x, c.bodies[i].y, c.bodies[i].theta, c.bodies[i].mass,
                            static_cast<bool>(m.knobbed[i])});
    for (const auto& [a, b] : r.kk_edges)
        s.kk_pairs.emplace_back(a, b);
    return s;
}

} // namespace grains
