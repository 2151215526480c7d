#include "io/crystallize_records.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace grains {

namespace {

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

nlohmann::json winner_json(const RoundWinner& w) {
    return {{"round", w.round},
            {"copy", w.copy},
            {"steps", w.steps},
            {"time", w.time},
            {"temperature", w.temperature},
            {"nkk", w.nkk},
            {"selected_nkk", w.selected_nkk},
            {"held", w.held}};
}

RoundWinner winner_from_json(const nlohmann::json& j) {
    return {j.at("round").get<long>(),         j.at("copy").get<std::size_t>(),
            j.at("steps").get<long>(),         j.at("time").get<double>(),
            j.at("temperature").get<double>(), j.at("nkk").get<long>(),
            j.at("selected_nkk").get<long>(),  j.at("held").get<bool>()};
}

nlohmann::json samples_json(const std::vector<PathSample>& path) {
    nlohmann::json j = nlohmann::json::array();
    for (const PathSample& s : path)
        j.push_back(sample_json(s));
    return j;
}

} // namespace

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

nlohmann::json sample_json(const PathSample& s) {
    return {
        hex(s.time), hex(s.temperature), hex(s.nkk_over_n), hex(s.area), s.phase, s.round, s.nkk,
        s.edges,     hex(s.psi6),        hex(s.pressure)};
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
    s.pressure = unhex(j.at(9));
    return s;
}

std::vector<PathSample> path_from_json(const nlohmann::json& path) {
    std::vector<PathSample> p;
    for (const auto& row : path)
        p.push_back(sample_from_json(row));
    return p;
}

nlohmann::json snapshot_json(const MixtureSnapshot& s) {
    nlohmann::json bodies = nlohmann::json::array();
    for (const MixtureSnapshot::Body& b : s.bodies)
        bodies.push_back(
            {{"x", b.x}, {"y", b.y}, {"theta", b.theta}, {"mass", b.mass}, {"knobbed", b.knobbed}});
    nlohmann::json pairs = nlohmann::json::array();
    for (const auto& [a, b] : s.kk_pairs)
        pairs.push_back({a, b});
    return {
        {"ic", s.ic},
        {"time", s.time},
        {"nkk", s.nkk},
        {"temperature", s.temperature},
        {"box",
         {{"lx", s.lx}, {"ly", s.ly}, {"periodic_x", s.periodic_x}, {"periodic_y", s.periodic_y}}},
        {"sigma", s.sigma},
        {"knobs_per_grain", s.knobs_per_grain},
        {"knob_offset", s.knob_offset},
        {"knob_diameter", s.knob_diameter},
        {"bodies", bodies},
        {"kk_pairs", pairs}};
}

namespace {

void put_summary(const PathSummary& s, nlohmann::json& j) {
    j["start_temperature"] = s.start_temperature;
    j["liquid_samples"] = s.liquid_samples;
    j["liquid_nkk_over_n"] = s.liquid_nkk_over_n;
    j["liquid_mean_edges"] = s.liquid_mean_edges;
    j["liquid_psi6"] = s.liquid_psi6;
    j["final_psi6"] = s.final_psi6;
    j["final_nkk_over_n"] = s.final_nkk_over_n;
    j["final_nkk"] = s.final_nkk;
    j["final_temperature"] = s.final_temperature;
    j["final_area"] = s.final_area;
}

} // namespace

void summarise_path(const nlohmann::json& path, nlohmann::json& j) {
    put_summary(summarise_path(path_from_json(path)), j);
}

nlohmann::json crystallize_run_json(const CrystallizeRun& r) {
    nlohmann::json j;
    j["ic"] = r.ic;
    j["dt"] = r.dt;
    j["path"] = samples_json(r.path);
    put_summary(summarise_path(r.path), j);
    j["steps"] = r.steps;
    j["cooling_time"] = r.cooling_time;
    j["stopped_by"] = r.stopped_by;
    if (r.melt.measured)
        j["melt"] = {
            {"time", r.melt.time}, {"stationary", r.melt.stationary}, {"area_drift", r.melt.drift}};
    if (r.umbrella) {
        j["finished_by"] = r.finished_by;
        j["rounds"] = r.rounds;
        j["winners"] = nlohmann::json::array();
        for (const RoundWinner& w : r.winners)
            j["winners"].push_back(winner_json(w));
    } else {
        if (r.has_barostat)
            j["barostat"] = {{"mass", r.baro_mass}, {"damping", r.baro_damping}};
        j["snapshots"] = nlohmann::json::array();
        for (const MixtureSnapshot& s : r.snapshots)
            j["snapshots"].push_back(snapshot_json(s));
    }
    return j;
}

nlohmann::json umbrella_progress_json(const UmbrellaProgress& p) {
    nlohmann::json w = nlohmann::json::array();
    for (const RoundWinner& x : p.winners)
        w.push_back(winner_json(x));
    return {{"round", p.round},
            {"steps", p.steps},
            {"start_nkk", p.start_nkk},
            {"cooling_start", p.cooling_start},
            {"path", samples_json(p.path)},
            {"winners", w},
            {"config", restart_point_json(p.config)}};
}

UmbrellaProgress umbrella_progress_from_json(const nlohmann::json& j) {
    UmbrellaProgress p;
    p.round = j.at("round").get<long>();
    p.steps = j.at("steps").get<long>();
    p.start_nkk = j.at("start_nkk").get<long>();
    p.cooling_start = j.at("cooling_start").get<double>();
    p.path = path_from_json(j.at("path"));
    for (const auto& w : j.at("winners"))
        p.winners.push_back(winner_from_json(w));
    p.config = restart_point_from_json(j.at("config"));
    return p;
}

nlohmann::json round_share_json(const RoundShare& s) {
    nlohmann::json j = {
        {"rows", samples_json(s.rows)},   {"steps", s.steps}, {"cross_step", s.cross_step},
        {"selected_nkk", s.selected_nkk}, {"won", s.won},     {"settled", s.settled}};
    if (s.won)
        j["config"] = restart_point_json(s.config);
    return j;
}

RoundShare round_share_from_json(const nlohmann::json& j) {
    RoundShare s;
    s.rows = path_from_json(j.at("rows"));
    s.steps = j.at("steps").get<long>();
    s.cross_step = j.at("cross_step").get<long>();
    s.selected_nkk = j.at("selected_nkk").get<long>();
    s.won = j.at("won").get<bool>();
    s.settled = j.at("settled").get<bool>();
    if (s.won)
        s.config = restart_point_from_json(j.at("config"));
    return s;
}

nlohmann::json mean_error_json(const MeanError& m) {
    nlohmann::json j = {{"mean", m.mean}, {"stderr", nullptr}};
    if (std::isfinite(m.stderr_))
        j["stderr"] = m.stderr_;
    return j;
}

std::string mean_error_text(const nlohmann::json& me, int digits) {
    char b[96];
    if (me["stderr"].is_number())
        std::snprintf(b, sizeof b, "%.*f +- %.*f", digits, me["mean"].get<double>(), digits,
                      me["stderr"].get<double>());
    else
        std::snprintf(b, sizeof b, "%.*f", digits, me["mean"].get<double>());
    return b;
}

} // namespace grains
