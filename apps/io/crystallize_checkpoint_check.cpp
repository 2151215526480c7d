#include "io/crystallize_checkpoint_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <set>
#include <vector>

#include "io/crystallize_records.hpp"
#include "io/scene_schema.hpp"
#include "protocols/cooling_run.hpp"
#include "protocols/knobbed_mixture.hpp"

namespace grains {

namespace {

using nlohmann::json;

constexpr double kMaxCheckpointSteps = 1e12; // every phase's step budget (the loader's limit)

// A value as the message shows it: its JSON text, cut.
std::string shown(const json& j) {
    std::string s = j.dump(-1, ' ', true, json::error_handler_t::replace);
    if (s.size() > 40)
        s = s.substr(0, 37) + "...";
    return s;
}

std::string num(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

[[noreturn]] void bad(const std::string& field, const std::string& why) {
    throw CheckpointFieldError(field, why);
}

const json& member(const json& obj, const char* key, const std::string& at) {
    const std::string field = at.empty() ? key : at + "." + key;
    if (!obj.is_object())
        bad(at, "must be an object, got " + shown(obj));
    const auto it = obj.find(key);
    if (it == obj.end())
        bad(field, "is missing");
    return *it;
}

const json& element(const json& arr, std::size_t i, const std::string& at) {
    if (!arr.is_array())
        bad(at, "must be an array, got " + shown(arr));
    if (i >= arr.size())
        bad(at, "has " + std::to_string(arr.size()) + " elements, needs " + std::to_string(i + 1));
    return arr[i];
}

// An integer written as one (1e9 or 3.0 are not), within [lo, hi].
long integer(const json& j, const std::string& field, long lo, long hi) {
    if (!j.is_number_integer())
        bad(field, "must be an integer, got " + shown(j));
    const bool out = j.is_number_unsigned()
                         ? (j.get<std::uint64_t>() > static_cast<std::uint64_t>(hi) ||
                            (lo > 0 && j.get<std::uint64_t>() < static_cast<std::uint64_t>(lo)))
                         : (j.get<std::int64_t>() < lo || j.get<std::int64_t>() > hi);
    if (out)
        bad(field, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                       shown(j));
    return static_cast<long>(j.get<std::int64_t>());
}

double within(double v, const json& j, const std::string& field, double lo, double hi) {
    if (!std::isfinite(v) || v < lo || v > hi)
        bad(field, "must be finite and lie in [" + num(lo) + ", " + num(hi) + "], got " + shown(j));
    return v;
}

// A JSON number (summaries).
double number(const json& j, const std::string& field, double lo, double hi) {
    if (!j.is_number())
        bad(field, "must be a number, got " + shown(j));
    return within(j.get<double>(), j, field, lo, hi);
}

// A C99 hex float string (configurations and paths: bit-exact through the text).
double hexnum(const json& j, const std::string& field, double lo, double hi) {
    if (!j.is_string())
        bad(field, "must be a number written as a hex-float string, got " + shown(j));
    const std::string& s = j.get_ref<const std::string&>();
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size())
        bad(field, "is not a number: " + shown(j));
    return within(v, j, field, lo, hi);
}

void same_bits(double got, double want, const std::string& field, const char* what) {
    if (!(got == want) && !(std::isnan(got) && std::isnan(want)))
        bad(field, "is " + num(got) + " where the run gives " + num(want) + " (" + what + ")");
}

const std::string& text(const json& j, const std::string& field,
                        const std::set<std::string>& allowed) {
    if (!j.is_string())
        bad(field, "must be a string, got " + shown(j));
    const std::string& s = j.get_ref<const std::string&>();
    if (!allowed.count(s))
        bad(field, "is not a reason the run gives: " + shown(j));
    return s;
}

const std::set<std::string> kCoolingStops = {"budget", "temperature", "temperature and pressure"};
const std::set<std::string> kUmbrellaStops = {"budget (crystallize.max_time)",
                                              "temperature",
                                              "temperature and pressure",
                                              "no crossing within crystallize.round_time",
                                              "N_kk = 0",
                                              "rounds (ceil(1 / delta_n))",
                                              "budget"};

// One winner per round: its round, copy, crossing step, time, temperature and N_kk.
void winners(const json& w, long rounds, long copies, std::size_t n, double t_max, double T_max) {
    if (!w.is_array() || w.size() != static_cast<std::size_t>(rounds))
        bad("winners", "must be an array of one winner per round (" + std::to_string(rounds) +
                           "), got " + shown(w));
    for (std::size_t i = 0; i < w.size(); ++i) {
        const std::string f = "winners[" + std::to_string(i) + "]";
        integer(member(w[i], "round", f), f + ".round", static_cast<long>(i), static_cast<long>(i));
        integer(member(w[i], "copy", f), f + ".copy", 0, copies - 1);
        integer(member(w[i], "nkk", f), f + ".nkk", 0, 3L * static_cast<long>(n));
        integer(member(w[i], "selected_nkk", f), f + ".selected_nkk", 0, 3L * static_cast<long>(n));
        if (!member(w[i], "held", f).is_boolean())
            bad(f + ".held", "must be true or false, got " + shown(w[i]["held"]));
        integer(member(w[i], "steps", f), f + ".steps", 0, static_cast<long>(kMaxCheckpointSteps));
        number(member(w[i], "time", f), f + ".time", 0.0, t_max);
        number(member(w[i], "temperature", f), f + ".temperature", 0.0, T_max);
    }
}

long max_rounds(const Scene& sc) {
    return static_cast<long>(std::ceil(1.0 / sc.crystallize.delta_n - 1e-9));
}

} // namespace

double CheckpointEntryCheck::expected_dt(std::size_t ic) const {
    const Mixture m = make_mixture(sc_, lattice_, ic, 0);
    return crystallize_dt(sc_, make_body_state(lattice_.box, sc_.law.eps, m.bodies));
}

// A path of samples: time, T, N_kk / N, area, phase, round, N_kk, edges, psi6.
CheckpointEntryCheck::Reach CheckpointEntryCheck::reach(std::size_t ic) const {
    const Scene::Crystallize& c = sc_.crystallize;
    const double dt = expected_dt(ic);
    double m_max = 0.0;
    for (const BodySpec& b : make_mixture(sc_, lattice_, ic, 0).bodies)
        m_max = std::max(m_max, b.mass);
    const double v = 0.1 * sc_.lattice.sigma / dt;
    const double rounds = c.umbrella ? c.round_time : 0.0;
    return {1.01 * (c.melt_time + c.max_time + rounds) +
                100.0 * dt * static_cast<double>(c.sample_every + c.watch_every),
            m_max * v * v};
}

void CheckpointEntryCheck::path(const json& p, const std::string& at, long max_round,
                                const Reach& reach) const {
    if (!p.is_array() || p.empty())
        bad(at, "must be a non-empty array of samples, got " + shown(p));
    const double n = static_cast<double>(lattice_.size());
    const long n_grains = static_cast<long>(lattice_.size());
    const long k = sc_.knobs.count;
    const long max_pairs = std::min(3 * n_grains, k * (k - 1) / 2);
    const double huge = std::numeric_limits<double>::max();
    double last_time = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const std::string f = at + "[" + std::to_string(i) + "]";
        const json& s = p[i];
        if (!s.is_array() || s.size() != 10)
            bad(f, "must be a sample of 10 values, got " + shown(s));
        const double t = hexnum(s[0], f + ".time", 0.0, reach.time);
        if (t < last_time)
            bad(f + ".time", "goes back in time (" + num(t) + " after " + num(last_time) + ")");
        last_time = t;
        hexnum(s[1], f + ".temperature", 0.0, reach.temperature);
        const double q = hexnum(s[2], f + ".nkk_over_n", 0.0, static_cast<double>(max_pairs) / n);
        hexnum(s[3], f + ".area", std::numeric_limits<double>::min(), huge);
        integer(s[4], f + ".phase", 0, 1);
        integer(s[5], f + ".round", 0, max_round);
        const long edges = integer(s[7], f + ".edges", 0, 3 * n_grains);
        const long nkk = integer(s[6], f + ".nkk", 0, std::min(max_pairs, edges));
        same_bits(q, static_cast<double>(nkk) / n, f + ".nkk_over_n", "N_kk / N");
        hexnum(s[8], f + ".psi6", 0.0, 1.0);
        hexnum(s[9], f + ".pressure", 0.0, 1e150); // repulsive contacts: P_inst >= 0
    }
}

void CheckpointEntryCheck::finished(std::size_t ic, const json& r) const {
    const Scene::Crystallize& c = sc_.crystallize;
    if (!r.is_object())
        bad("", "must be an object, got " + shown(r));
    integer(member(r, "ic", ""), "ic", static_cast<long>(ic), static_cast<long>(ic));
    same_bits(number(member(r, "dt", ""), "dt", 0.0, 1e300), expected_dt(ic), "dt",
              "the scene's time step");
    const long rounds =
        c.umbrella ? integer(member(r, "rounds", ""), "rounds", 0, max_rounds(sc_)) : 0;
    const json& p = member(r, "path", "");
    const Reach lim = reach(ic);
    path(p, "path", rounds, lim);
    // What summarise_path writes is re-derived from the path, bit for bit.
    json derived;
    summarise_path(p, derived);
    for (auto it = derived.begin(); it != derived.end(); ++it) {
        const json& got = member(r, it.key().c_str(), "");
        if (got != it.value())
            bad(it.key(), "is " + shown(got) + " where its path gives " + shown(it.value()));
    }
    integer(member(r, "steps", ""), "steps", 0, static_cast<long>(kMaxCheckpointSteps));
    // The cooling began with the melt's last sample (every copy melts for the same steps).
    const double t_end = sample_from_json(p.back()).time;
    double t_melt = 0.0;
    for (const auto& row : p)
        if (sample_from_json(row).phase == 0)
            t_melt = sample_from_json(row).time;
    same_bits(number(member(r, "cooling_time", ""), "cooling_time", 0.0,
                     std::numeric_limits<double>::max()),
              t_end - t_melt, "cooling_time", "the path's end less the melt's");
    text(member(r, "stopped_by", ""), "stopped_by", c.umbrella ? kUmbrellaStops : kCoolingStops);
    if (c.umbrella) {
        text(member(r, "finished_by", ""), "finished_by", kUmbrellaStops);
        winners(member(r, "winners", ""), rounds, c.copies, lattice_.size(), lim.time,
                lim.temperature);
    }
    if (r.contains("melt")) {
        const json& m = r["melt"];
        // The melt ran from time 0 to its last sample (umbrella sampling: copy 0's, the
        // path's), at most four melt times and a sampling interval.
        const double mt = number(member(m, "time", "melt"), "melt.time", 0.0,
                                 4.0 * c.melt_time + 1e6 * expected_dt(ic));
        same_bits(mt, t_melt, "melt.time", "the path's last melt sample");
        if (!member(m, "stationary", "melt").is_boolean())
            bad("melt.stationary", "must be true or false, got " + shown(m["stationary"]));
        number(member(m, "area_drift", "melt"), "melt.area_drift", -1.0, 1.0);
    }
    if (r.contains("barostat")) {
        const json& b = r["barostat"];
        number(member(b, "mass", "barostat"), "barostat.mass", 0.0, 1e300);
        number(member(b, "damping", "barostat"), "barostat.damping", -1.0, 1e300);
    }
    if (!c.umbrella && !r.contains("snapshots"))
        bad("snapshots", "is missing");
    if (r.contains("snapshots")) {
        const json& ss = r["snapshots"];
        if (!ss.is_array())
            bad("snapshots", "must be an array, got " + shown(ss));
        const std::size_t n = lattice_.size();
        for (std::size_t i = 0; i < ss.size(); ++i) {
            const std::string f = "snapshots[" + std::to_string(i) + "]";
            const json& s = ss[i];
            integer(member(s, "ic", f), f + ".ic", static_cast<long>(ic), static_cast<long>(ic));
            number(member(s, "time", f), f + ".time", 0.0, lim.time);
            integer(member(s, "nkk", f), f + ".nkk", 0, 3L * static_cast<long>(n));
            number(member(s, "temperature", f), f + ".temperature", 0.0, lim.temperature);
            const json& box = member(s, "box", f);
            number(member(box, "lx", f + ".box"), f + ".box.lx", 1e-300, 1e300);
            number(member(box, "ly", f + ".box"), f + ".box.ly", 1e-300, 1e300);
            same_bits(number(member(s, "sigma", f), f + ".sigma", 0.0, 1e300), sc_.lattice.sigma,
                      f + ".sigma", "lattice.sigma");
            integer(member(s, "knobs_per_grain", f), f + ".knobs_per_grain", sc_.knobs.n,
                    sc_.knobs.n);
            number(member(s, "knob_offset", f), f + ".knob_offset", 0.0, 1e300);
            number(member(s, "knob_diameter", f), f + ".knob_diameter", 0.0, 1e300);
            const json& bodies = member(s, "bodies", f);
            if (!bodies.is_array() || bodies.size() != n)
                bad(f + ".bodies",
                    "must hold the " + std::to_string(n) + " grains, got " + shown(bodies));
            for (std::size_t b = 0; b < n; ++b) {
                const std::string g = f + ".bodies[" + std::to_string(b) + "]";
                for (const char* key : {"x", "y", "theta"})
                    number(member(bodies[b], key, g), g + "." + key, -1e300, 1e300);
                number(member(bodies[b], "mass", g), g + ".mass", 1e-300, 1e300);
                if (!member(bodies[b], "knobbed", g).is_boolean())
                    bad(g + ".knobbed", "must be true or false");
            }
            const json& pairs = member(s, "kk_pairs", f);
            if (!pairs.is_array())
                bad(f + ".kk_pairs", "must be an array, got " + shown(pairs));
            for (std::size_t q = 0; q < pairs.size(); ++q) {
                const std::string g = f + ".kk_pairs[" + std::to_string(q) + "]";
                for (std::size_t e = 0; e < 2; ++e)
                    integer(element(pairs[q], e, g), g, 0, static_cast<long>(n) - 1);
            }
        }
    }
}

void CheckpointEntryCheck::in_progress(std::size_t ic, const json& st) const {
    const Scene::Crystallize& c = sc_.crystallize;
    if (!c.umbrella)
        bad("", "conventional cooling keeps no state between initial conditions");
    if (!st.is_object())
        bad("", "must be an object, got " + shown(st));
    const long n_rounds = max_rounds(sc_);
    // A state is saved after a won round that did not end the run: 1 <= round < ceil(1/delta_n).
    const long round = integer(member(st, "round", ""), "round", 1, n_rounds - 1);
    integer(member(st, "steps", ""), "steps", 0, static_cast<long>(kMaxCheckpointSteps));
    const double huge = std::numeric_limits<double>::max();
    const Reach lim = reach(ic);
    const double t_cool = number(member(st, "cooling_start", ""), "cooling_start", 0.0, lim.time);
    const json& p = member(st, "path", "");
    path(p, "path", round, lim);
    const PathSample last = sample_from_json(p.back());
    const long start_nkk = integer(member(st, "start_nkk", ""), "start_nkk", 1,
                                   3L * static_cast<long>(lattice_.size()));
    if (start_nkk != last.nkk)
        bad("start_nkk", "is " + std::to_string(start_nkk) + " where the path's last sample has " +
                             std::to_string(last.nkk));
    const json& w = member(st, "winners", "");
    winners(w, round, c.copies, lattice_.size(), lim.time, lim.temperature);

    // The configuration the next round starts from.
    const json& cf = member(st, "config", "");
    const double time = hexnum(member(cf, "time", "config"), "config.time", 0.0, huge);
    if (time < t_cool)
        bad("config.time", "is " + num(time) + ", before the cooling's start " + num(t_cool));
    same_bits(time, last.time, "config.time", "the path's last sample");
    same_bits(hexnum(member(cf, "dt", "config"), "config.dt", 0.0, huge), expected_dt(ic),
              "config.dt", "the scene's time step, within its stability limit");
    const double dt = expected_dt(ic);
    const Box& box0 = lattice_.box;
    const double lx = hexnum(member(cf, "lx", "config"), "config.lx", 0.0, huge);
    const double ly = hexnum(member(cf, "ly", "config"), "config.ly", 0.0, huge);
    // Only a barostat moves a side: the piston the top wall (ly), the box barostat both.
    const bool box_moves = c.constant_pressure && box0.periodic_x && box0.periodic_y;
    if (!box_moves)
        same_bits(lx, box0.Lx, "config.lx", "the lattice's box");
    if (!c.constant_pressure)
        same_bits(ly, box0.Ly, "config.ly", "the lattice's box");
    // The barostat's mass and damping were resolved when round 0's winning copy started (0 and
    // -1 at constant volume).
    const double mass = hexnum(member(cf, "baro_mass", "config"), "config.baro_mass", 0.0, huge);
    const double damping =
        hexnum(member(cf, "baro_damping", "config"), "config.baro_damping", -1.0, huge);
    {
        const std::size_t k = static_cast<std::size_t>(w[0]["copy"].get<long>());
        const Mixture mk = make_mixture(sc_, lattice_, ic, k);
        const Simulation s0 =
            start_trajectory(sc_, box0, start_point(sc_, box0, mk, expected_dt(ic)), false);
        double bm = 0.0, bd = -1.0;
        resolved_barostat(s0, bm, bd);
        same_bits(mass, bm, "config.baro_mass", "the barostat's resolved mass");
        same_bits(damping, bd, "config.baro_damping", "the barostat's resolved damping");
    }
    // A barostat's box may breathe, within reason: each side within 1000 times the lattice's.
    const double side = 1e3 * std::max(box0.Lx, box0.Ly);
    if (lx > side || ly > side)
        bad(lx > side ? "config.lx" : "config.ly",
            "is " + num(std::max(lx, ly)) + ", more than 1000 times the lattice's box");

    const Mixture m = make_mixture(sc_, lattice_, ic, 0);
    const json& bodies = member(cf, "bodies", "config");
    if (!bodies.is_array() || bodies.size() != m.bodies.size())
        bad("config.bodies", "must hold the " + std::to_string(m.bodies.size()) +
                                 " grains of the scene, got " + shown(bodies));
    const double sigma = sc_.lattice.sigma;
    const double far = 1e6 * std::max(lx, ly); // unwrapped coordinates, within reason
    for (std::size_t i = 0; i < m.bodies.size(); ++i) {
        const std::string f = "config.bodies[" + std::to_string(i) + "]";
        const json& b = bodies[i];
        if (!b.is_array() || b.size() != 11)
            bad(f, "must be a body of 11 values, got " + shown(b));
        const BodySpec& want = m.bodies[i];
        hexnum(b[0], f + ".x", box0.periodic_x ? -far : 0.0, box0.periodic_x ? far : lx);
        const double y =
            hexnum(b[1], f + ".y", box0.periodic_y ? -far : 0.0, box0.periodic_y ? far : ly);
        if (!box0.periodic_y && !(y > 0.0 && y < ly))
            bad(f + ".y", "is " + num(y) + ", on or outside a wall (0, " + num(ly) + ")");
        hexnum(b[2], f + ".theta", -far, far);
        // A step must move a grain by well under its size: the resumed state's stability.
        const double vmax = 0.1 * sigma / dt;
        hexnum(b[3], f + ".vx", -vmax, vmax);
        hexnum(b[4], f + ".vy", -vmax, vmax);
        hexnum(b[5], f + ".omega", -0.1 / dt, 0.1 / dt);
        same_bits(hexnum(b[6], f + ".mass", 0.0, huge), want.mass, f + ".mass", "the scene's mass");
        same_bits(hexnum(b[7], f + ".inertia", 0.0, huge), want.inertia, f + ".inertia",
                  "the scene's moment of inertia");
        integer(b[8], f + ".knobs", want.geometry.n_knobs, want.geometry.n_knobs);
        same_bits(hexnum(b[9], f + ".sigma", 0.0, huge), want.geometry.sigma, f + ".sigma",
                  "the scene's grain size");
        same_bits(hexnum(b[10], f + ".knob_offset", 0.0, huge), want.geometry.offset,
                  f + ".knob_offset", "the scene's knob offset");
    }
    // Last, what the engine itself refuses (a box too small for its bodies' reach, say).
    try {
        (void)start_trajectory(sc_, box0, restart_point_from_json(cf), true);
    } catch (const std::exception& e) {
        bad("config", std::string("cannot be run: ") + e.what());
    }
}

} // namespace grains
