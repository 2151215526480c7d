#include "checks.hpp"

#include <cmath>
#include <sstream>

namespace grains {

namespace {

std::string fmt(double v) {
    std::ostringstream o;
    o.precision(6);
    o << v;
    return o.str();
}

bool find_non_finite(const nlohmann::json& j, const std::string& path, std::string& where) {
    if (j.is_number_float()) {
        if (!std::isfinite(j.get<double>())) {
            where = path + " = " + fmt(j.get<double>());
            return true;
        }
        return false;
    }
    if (j.is_object()) {
        for (const auto& [k, v] : j.items()) {
            if (k == "a0_break_linear" || k == "scene")
                continue;
            if (find_non_finite(v, path.empty() ? k : path + "." + k, where))
                return true;
        }
    } else if (j.is_array()) {
        for (std::size_t i = 0; i < j.size(); ++i)
            if (find_non_finite(j[i], path + "[" + std::to_string(i) + "]", where))
                return true;
    }
    return false;
}

[[noreturn]] void refuse(const Scene& sc, const std::string& key, const std::string& what) {
    throw SceneError(sc.source + ": key '" + key + "' " + what);
}

} // namespace

void require_finite(const nlohmann::json& j, const std::string& what) {
    std::string where;
    if (find_non_finite(j, "", where))
        throw NonFiniteResult(what + ": the result " + where +
                              " is not finite; nothing is reported for it");
}

double planned_time_step(const Scene& sc) {
    return choose_time_step(sc, build_snapshot(sc)).dt;
}

long checked_steps(const Scene& sc, double duration, double dt, const std::string& key) {
    const double steps = duration / dt;
    const std::string at =
        " at dt = " + fmt(dt) + (sc.dynamics.dt > 0.0 ? " (dynamics.dt)" : " (automatic dt)");
    if (!std::isfinite(steps) || steps > static_cast<double>(kMaxSteps))
        refuse(sc, key,
               "gives " + fmt(steps) + " steps" + at + ", above the limit of " +
                   fmt(static_cast<double>(kMaxSteps)) + " steps");
    const long n = std::lround(steps);
    if (n < 1)
        refuse(sc, key, "gives a run of zero steps" + at);
    return n;
}

void check_measurement(const Scene& sc, Measurement m) {
    const double dt = planned_time_step(sc);
    const bool driven = sc.drive.enabled;
    const double period = driven ? 2.0 * M_PI / sc.drive.omega : 0.0;
    const long every = sc.gain.sample_every;
    auto need_drive = [&](const char* what) {
        if (!driven)
            refuse(sc, "drive.enabled", std::string("must be true to ") + what);
        if (!(sc.drive.amplitude > 0.0))
            refuse(sc, "drive.amplitude",
                   std::string("must be > 0 to ") + what + " (G = |F1|/|F3| needs F3 != 0)");
    };
    auto check_sampling = [&](long steps_per_period) {
        if (2 * every >= steps_per_period)
            refuse(sc, "gain.sample_every",
                   "= " + std::to_string(every) + " samples less than twice per drive period (" +
                       std::to_string(steps_per_period) +
                       " steps): omega0 lies above the Nyquist frequency; use < " +
                       std::to_string((steps_per_period + 1) / 2));
    };
    switch (m) {
    case Measurement::run: {
        const bool by_periods = driven && sc.run.periods > 0.0;
        const double t = by_periods ? sc.run.periods * period : sc.run.duration;
        const long n = checked_steps(sc, t, dt, by_periods ? "run.periods" : "run.duration");
        if (sc.run.sample_every > n)
            refuse(sc, "run.sample_every",
                   "= " + std::to_string(sc.run.sample_every) + " is longer than the run (" +
                       std::to_string(n) + " steps)");
        if (sc.run.trajectory_every > n)
            refuse(sc, "run.trajectory_every",
                   "= " + std::to_string(sc.run.trajectory_every) + " is longer than the run (" +
                       std::to_string(n) + " steps)");
        break;
    }
    case Measurement::gain: {
        need_drive("measure a gain");
        if (sc.gain.method == "linear")
            break;
        if (sc.gain.periods < 2.0)
            refuse(sc, "gain.periods",
                   "= " + fmt(sc.gain.periods) +
                       " is below 2 drive periods: the error estimate compares T with T/2");
        const long spp = std::lround(period / dt);
        check_sampling(spp);
        const long n = checked_steps(sc, sc.gain.periods * period, dt, "gain.periods");
        if (n / every < 4)
            refuse(sc, "gain.sample_every",
                   "= " + std::to_string(every) + " leaves " + std::to_string(n / every) +
                       " samples in the window of " + std::to_string(n) + " steps, need >= 4");
        break;
    }
    case Measurement::switching: {
        need_drive("switch a driven device");
        if (!(sc.gain.p_off > 0.0))
            refuse(sc, "gain.p_off", "must give the off-state pressure to switch to");
        const auto& sw = sc.switching;
        const long spp = std::lround(period / dt);
        check_sampling(spp);
        const double total = sw.mode == "step"
                                 ? sw.before_periods + sw.after_periods
                                 : sw.before_periods + 2 * sw.cycles * sw.half_periods;
        checked_steps(sc, total * period, dt,
                      sw.mode == "step" ? "switch.after_periods" : "switch.cycles");
        if (sw.window_periods < 1.0)
            refuse(sc, "switch.window_periods",
                   "= " + fmt(sw.window_periods) + " is below one drive period");
        if (sw.window_periods > sw.before_periods)
            refuse(sc, "switch.window_periods",
                   "= " + fmt(sw.window_periods) + " is longer than the run before the switch (" +
                       "switch.before_periods = " + fmt(sw.before_periods) + ")");
        if (sw.hop_periods > sw.window_periods || sw.hop_periods > 0.75 * sw.before_periods)
            refuse(sc, "switch.hop_periods",
                   "= " + fmt(sw.hop_periods) +
                       " must be at most switch.window_periods and 3/4 of switch.before_periods");
        if (sw.mode == "step" && sw.hop_periods > 0.2 * sw.after_periods)
            refuse(sc, "switch.hop_periods",
                   "= " + fmt(sw.hop_periods) +
                       " must be at most 1/5 of switch.after_periods (the steady tail)");
        if (sw.mode == "step" && sw.window_periods > sw.after_periods)
            refuse(sc, "switch.window_periods",
                   "= " + fmt(sw.window_periods) + " is longer than the run after the switch (" +
                       "switch.after_periods = " + fmt(sw.after_periods) + ")");
        break;
    }
    case Measurement::vacf: {
        if (sc.vacf.k0_per_n.empty())
            refuse(sc, "vacf.k0_per_n", "must list the K0/N values to run, e.g. [1e-8, 1e-6]");
        const double vdt =
            sc.dynamics.dt > 0.0
                ? sc.dynamics.dt
                : sc.dynamics.dt_safety * choose_time_step(sc, build_snapshot(sc)).dt_limit;
        const double sample = vdt * static_cast<double>(sc.vacf.sample_every);
        checked_steps(sc, sc.vacf.duration, vdt, "vacf.duration");
        const double samples = sc.vacf.duration / sample;
        if (samples < 8.0)
            refuse(sc, "vacf.duration",
                   "= " + fmt(sc.vacf.duration) + " holds " + fmt(std::floor(samples)) +
                       " velocity samples (every " + fmt(sample) +
                       "), need >= 8: use vacf.duration >= " + fmt(8.0 * sample));
        break;
    }
    }
}

} // namespace grains
