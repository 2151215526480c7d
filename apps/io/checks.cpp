#include "io/checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "protocols/switching_run.hpp"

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
    throw SceneError(sc.label() + ": key '" + key + "' " + what);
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

namespace {

constexpr double kMax = static_cast<double>(kMaxSteps);

// A bound for a hint, printed with 6 digits and rounded so that the printed number itself
// satisfies it: the smallest such number >= v (up) or the largest <= v (down).
std::string fmt_bound(double v, bool up) {
    for (double scale = 1.0; scale < 1.0 + 1e-3; scale += 2e-6) {
        const double w =
            up ? v * (v >= 0 ? scale : 1.0 / scale) : v * (v >= 0 ? 1.0 / scale : scale);
        const std::string t = fmt(w);
        const double back = std::strtod(t.c_str(), nullptr);
        if (std::isfinite(back) && (up ? back >= v : back <= v))
            return t;
    }
    return fmt(v);
}

// The time step the scene would use with dynamics.dt unset (automatic), when it set one: the
// step counts that a set dt makes too large are blamed on dynamics.dt only when the automatic
// step would give a count in range. NaN when the time step is automatic or none is found.
double automatic_time_step(const Scene& sc, const Snapshot& lattice) {
    if (!(sc.dynamics.dt > 0.0))
        return std::nan("");
    Scene a = sc;
    a.dynamics.dt = 0.0;
    try {
        return choose_time_step(a, lattice).dt;
    } catch (const SceneError&) {
        return std::nan("");
    }
}

std::string at_dt(const Scene& sc, double dt) {
    return " at dt = " + fmt(dt) + (sc.dynamics.dt > 0.0 ? " (dynamics.dt)" : " (automatic dt)");
}

// A run of drive periods, fixed + value * per_unit of them, where value is the key's and fixed
// the fixed key's (switch.before_periods): its count of steps is formed in floating point before
// any conversion, and a count above kMaxSteps is refused naming the key that can bring it into
// range, with the bound that does: dynamics.dt when it was set and the automatic dt fits; else
// the fixed key when it alone leaves no room; else the key when a value >= min_value fits; else
// drive.omega (only where dt is held by the stability limit, so a shorter period means fewer
// steps: an automatic dt that follows the period gives a count no frequency changes).
struct PeriodSpan {
    // A key's run of drive periods; one period (or the value when shorter) is the least it can
    // be made without changing what it measures.
    PeriodSpan(std::string k, double v)
        : key(std::move(k)), value(v), min_value(std::min(1.0, v)) {}
    std::string key;
    double value = 0.0, per_unit = 1.0, min_value = 0.0;
    std::string fixed_key;
    double fixed = 0.0;
    bool whole = false; // the key takes whole numbers
};

long checked_periods(const Scene& sc, const PeriodSpan& p, double dt) {
    const double period = 2.0 * M_PI / sc.drive.omega;
    const double periods = p.fixed + p.value * p.per_unit;
    const double steps = periods * period / dt; // as the measurements count them
    const std::string set = "= " + fmt(p.value);
    if (std::isfinite(steps) && steps <= kMax) {
        const long n = std::lround(steps);
        if (n < 1)
            refuse(sc, p.key,
                   set + " gives a run of zero steps" + at_dt(sc, dt) + ": use " + p.key +
                       " >= " + fmt_bound((0.51 * dt / period - p.fixed) / p.per_unit, true));
        return n;
    }
    const std::string what = " gives " + fmt(steps) + " steps" + at_dt(sc, dt) +
                             ", above the limit of " + fmt(kMax) + " steps";
    const double dt_auto = automatic_time_step(sc, build_snapshot(sc));
    if (std::isfinite(dt_auto) && periods * period / dt_auto <= kMax)
        refuse(sc, "dynamics.dt",
               "= " + fmt(dt) + " with " + p.key + " = " + fmt(p.value) +
                   " and drive.omega = " + fmt(sc.drive.omega) + what + ": use dynamics.dt >= " +
                   fmt_bound(periods * period / kMax, true) + " (or 0, automatic)");
    const double room = kMax * dt / period; // the periods that fit at this dt
    const auto bound = [&](double v) { return p.whole ? fmt(std::floor(v)) : fmt_bound(v, false); };
    if (!p.fixed_key.empty() && p.fixed + p.min_value * p.per_unit > room && 1.0 < room) {
        const double left = room - p.value * p.per_unit;
        refuse(sc, p.fixed_key,
               "= " + fmt(p.fixed) + " with " + p.key + " = " + fmt(p.value) + what + ": use " +
                   p.fixed_key + " <= " + fmt_bound(left >= 1.0 ? left : 0.5 * room, false));
    }
    if (p.fixed + p.min_value * p.per_unit <= room)
        refuse(sc, p.key,
               set + what + ": use " + p.key + " <= " + bound((room - p.fixed) / p.per_unit));
    refuse(sc, "drive.omega",
           "= " + fmt(sc.drive.omega) + " with " + p.key + " = " + fmt(p.value) + what +
               ": use drive.omega >= " + fmt_bound(2.0 * M_PI * periods / (kMax * dt), true));
}

// Samples every `every` steps must come more than twice a drive period (Nyquist), counted in
// floating point: gain.sample_every is named when one step per sample would do, else the time
// step (only a set dynamics.dt can leave fewer than two steps a period).
void check_sampling(const Scene& sc, double dt, long every) {
    const double period = 2.0 * M_PI / sc.drive.omega;
    const double spp = period / dt;
    if (2.0 * static_cast<double>(every) < spp)
        return;
    if (2.0 < spp)
        refuse(sc, "gain.sample_every",
               "= " + std::to_string(every) + " samples less than twice per drive period (" +
                   fmt(spp) + " steps" + at_dt(sc, dt) +
                   "): omega0 lies above the Nyquist frequency; use gain.sample_every <= " +
                   std::to_string(static_cast<long>(std::ceil(0.5 * spp)) - 1));
    refuse(sc, sc.dynamics.dt > 0.0 ? "dynamics.dt" : "drive.omega",
           (sc.dynamics.dt > 0.0 ? "= " + fmt(dt) : "= " + fmt(sc.drive.omega)) + " leaves " +
               fmt(spp) + " steps per drive period (drive.omega = " + fmt(sc.drive.omega) +
               at_dt(sc, dt) + "), fewer than the 2 a sample needs: " +
               (sc.dynamics.dt > 0.0
                    ? "use dynamics.dt <= " + fmt_bound(0.49 * period, false) + " (or 0, automatic)"
                    : "the automatic dt gives dynamics.steps_per_period a period")); // unreached
}

} // namespace

long checked_steps(const Scene& sc, double duration, double dt, const std::string& key) {
    const double steps = duration / dt;
    const bool periods = key.find("periods") != std::string::npos && sc.drive.enabled;
    if (!std::isfinite(steps) || steps > kMax) {
        if (periods) // a count of drive periods: refused in the key's own units
            checked_periods(sc, {key, duration * sc.drive.omega / (2.0 * M_PI)}, dt);
        const std::string what = " gives " + fmt(steps) + " steps" + at_dt(sc, dt) +
                                 ", above the limit of " + fmt(kMax) + " steps";
        const double dt_auto = automatic_time_step(sc, build_snapshot(sc));
        if (std::isfinite(dt_auto) && duration / dt_auto <= kMax)
            refuse(sc, "dynamics.dt",
                   "= " + fmt(dt) + " with " + key + " = " + fmt(duration) + what +
                       ": use dynamics.dt >= " + fmt_bound(duration / kMax, true) +
                       " (or 0, automatic)");
        refuse(sc, key,
               "= " + fmt(duration) + what + ": use " + key + " <= " + fmt_bound(kMax * dt, false));
    }
    const long n = std::lround(steps);
    if (n < 1) {
        if (periods)
            checked_periods(sc, {key, duration * sc.drive.omega / (2.0 * M_PI)}, dt);
        refuse(sc, key,
               "= " + fmt(duration) + " gives a run of zero steps" + at_dt(sc, dt) + ": use " +
                   key + " >= " + fmt_bound(0.51 * dt, true));
    }
    return n;
}

long check_measurement(const Scene& sc, Measurement m) {
    const TimeStepChoice planned = choose_time_step(sc, build_snapshot(sc));
    const double dt = planned.dt;
    const bool driven = sc.drive.enabled;
    if (driven && m != Measurement::vacf) {
        // Port 3 moves at up to A0 omega0: beyond 1e100 its kinetic energy and the forces it
        // causes overflow. Said of the factor further from its scale (sigma, omega_max).
        constexpr double kMaxSpeed = 1e100;
        const double a = sc.drive.amplitude, w = sc.drive.omega;
        if (!(a * w <= kMaxSpeed)) {
            const bool omega = w / planned.omega_max_estimate >= a / sc.lattice.sigma;
            const std::string key = omega ? "drive.omega" : "drive.amplitude";
            refuse(sc, key,
                   "= " + fmt(omega ? w : a) + " with " +
                       (omega ? "drive.amplitude = " + fmt(a) : "drive.omega = " + fmt(w)) +
                       " moves port 3 at up to A0 omega0 = " + fmt(a * w) + ", above " +
                       fmt(kMaxSpeed) + " (its kinetic energy would overflow)");
            // No "use" bound: below it a drive this far above the band still moves no output.
        }
    }
    // These measurements build the plain-disk lattice (build_snapshot): knobbed grains exist only
    // in crystallize, so a scene that asks for them is refused rather than run without them.
    if ((sc.gives("knobs.n") || sc.gives("knobs.count")) && sc.knobs.n > 0 && sc.knobs.count > 0)
        refuse(sc, "knobs.n",
               "= " + std::to_string(sc.knobs.n) +
                   " with knobs.count = " + std::to_string(sc.knobs.count) +
                   ": this command simulates plain disks only (knobbed grains are built by "
                   "grains crystallize); set knobs.n = 0 or knobs.count = 0, or leave both out");
    const long every = sc.gain.sample_every;
    long planned_steps = 0;
    auto need_drive = [&](const char* what) {
        if (!driven)
            refuse(sc, "drive.enabled", std::string("must be true to ") + what);
        if (!(sc.drive.amplitude > 0.0))
            refuse(sc, "drive.amplitude",
                   std::string("must be > 0 to ") + what + " (G = |F1|/|F3| needs F3 != 0)");
        // A gain is a small-amplitude measurement: from half a diameter the driven grain is
        // pushed into its neighbours' cores, where no contact law of small overlaps applies.
        if (!(sc.drive.amplitude <= 0.5 * sc.lattice.sigma))
            refuse(sc, "drive.amplitude",
                   "= " + fmt(sc.drive.amplitude) +
                       " moves the driven grain more than half a "
                       "diameter (" +
                       fmt(0.5 * sc.lattice.sigma) +
                       ") into its neighbours, far outside the small-overlap contacts "
                       "the model is for (the gain's linear range, the column A0*, ends orders "
                       "of magnitude lower): use drive.amplitude <= " +
                       fmt_bound(0.5 * sc.lattice.sigma, false));
        // The error estimate's resolution part divides by A0: a subnormal A0 overflows it.
        if (!(sc.drive.amplitude >= std::numeric_limits<double>::min()))
            refuse(sc, "drive.amplitude",
                   "= " + fmt(sc.drive.amplitude) + " is subnormal: use drive.amplitude >= " +
                       fmt_bound(std::numeric_limits<double>::min(), true));
    };
    switch (m) {
    case Measurement::run: {
        const bool by_periods = driven && sc.run.periods > 0.0;
        if (!by_periods && !(sc.run.duration > 0.0))
            refuse(sc, driven ? "run.periods" : "run.duration",
                   driven
                       ? "= 0 leaves the run's length to run.duration, which is 0: a run of zero "
                         "steps; give run.periods > 0 (drive periods) or run.duration > 0 (time)"
                       : "= 0 gives a run of zero steps: give run.duration > 0 (time)");
        const long n = by_periods ? checked_periods(sc, {"run.periods", sc.run.periods}, dt)
                                  : checked_steps(sc, sc.run.duration, dt, "run.duration");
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
        PeriodSpan window("gain.periods", sc.gain.periods);
        window.min_value = 2.0;
        const long n = checked_periods(sc, window, dt);
        check_sampling(sc, dt, every);
        if (n / every < 4)
            refuse(sc, "gain.sample_every",
                   "= " + std::to_string(every) + " leaves " + std::to_string(n / every) +
                       " samples in the window of " + std::to_string(n) + " steps, need >= 4");
        planned_steps = n;
        break;
    }
    case Measurement::switching: {
        need_drive("switch a driven device");
        if (!(sc.gain.p_off > 0.0))
            refuse(sc, "gain.p_off", "must give the off-state pressure to switch to");
        const auto& sw = sc.switching;
        PeriodSpan run = sw.mode == "step"
                             ? PeriodSpan("switch.after_periods", sw.after_periods)
                             : PeriodSpan("switch.cycles", static_cast<double>(sw.cycles));
        if (sw.mode != "step") {
            run.per_unit = 2.0 * sw.half_periods;
            run.min_value = 1.0;
            run.whole = true;
        }
        run.fixed_key = "switch.before_periods";
        run.fixed = sw.before_periods;
        planned_steps = checked_periods(sc, run, dt);
        // The plan counts the extension to a steady state the switch makes by itself (10
        // m_max / b before the switch, and after it in step mode): at a small b the most.
        {
            const Snapshot snap = build_snapshot(sc);
            const double m_max =
                snap.mass.empty() ? 0.0 : *std::max_element(snap.mass.begin(), snap.mass.end());
            // Too weak a damping for any steady state within the extension: refused here,
            // before anything relaxes (a sweep's point fails at once, not after its plan).
            if (const std::string why = steady_extension_refusal(sc, m_max); !why.empty()) {
                // Above the top mode the drive is what is out of place (its periods are short,
                // so the damping time is many of them), not the damping.
                if (sc.drive.omega > planned.omega_max_estimate)
                    refuse(sc, "drive.omega",
                           "= " + fmt(sc.drive.omega) + " lies above every mode (omega_max <= " +
                               fmt(planned.omega_max_estimate) +
                               ", where the output barely moves; the modes: grains spectrum), "
                               "and in its short periods dynamics.damping " +
                               why.substr(2, why.find("; set them") - 2) +
                               ": drive within the band");
                refuse(sc, "dynamics.damping", why);
            }
            const double needed = steady_periods_needed(m_max, sc.dynamics.damping, sc.drive.omega);
            const double steps =
                switch_periods(sw, needed).total * (2.0 * M_PI / sc.drive.omega) / dt;
            if (std::isfinite(steps) && steps > static_cast<double>(planned_steps) &&
                steps < 9.0e18)
                planned_steps = std::lround(steps);
        }
        check_sampling(sc, dt, every);
        // F1 is computed at most once per sample: a shorter hop would be one sample, silently.
        const double sample_periods =
            static_cast<double>(every) * dt * sc.drive.omega / (2.0 * M_PI);
        if (sw.hop_periods < sample_periods * (1.0 - 1e-9))
            refuse(sc, "switch.hop_periods",
                   "= " + fmt(sw.hop_periods) +
                       " is below one sample (gain.sample_every = " + std::to_string(every) +
                       " steps = " + fmt(sample_periods) + " periods" + at_dt(sc, dt) +
                       "): use switch.hop_periods >= " + fmt_bound(sample_periods, true));
        if (sw.window_periods < 1.0)
            refuse(sc, "switch.window_periods",
                   "= " + fmt(sw.window_periods) + " is below one drive period");
        if (sw.window_periods > sw.before_periods)
            refuse(sc, "switch.window_periods",
                   "= " + fmt(sw.window_periods) + " is longer than the run before the switch (" +
                       "switch.before_periods = " + fmt(sw.before_periods) + ")");
        // The levels are judged over the last two quarters before the switch (drift: one's mean
        // over the other's; scatter within the last): each needs two windows, or the check
        // passes on no evidence (a level of one window has drift and scatter 0).
        if (sw.hop_periods > sw.window_periods || sw.hop_periods > 0.125 * sw.before_periods)
            refuse(sc, "switch.hop_periods",
                   "= " + fmt(sw.hop_periods) +
                       " must be at most switch.window_periods and 1/8 of switch.before_periods "
                       "(two windows in each of the last two quarters before the switch, which "
                       "judge the level's drift and scatter)");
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
        const double samples = sc.vacf.duration / sample;
        if (!(samples >= 8.0)) // first: a run too short for a sample is too short for a step
            refuse(sc, "vacf.duration",
                   "= " + fmt(sc.vacf.duration) + " holds " + fmt(std::floor(samples)) +
                       " velocity samples (every " + fmt(sample) +
                       "), need >= 8: use vacf.duration >= " + fmt_bound(8.0 * sample, true));
        // Every sample's velocities are kept (16 bytes a grain and ~100 of bookkeeping and
        // transform) for each K0/N value: at most half the machine's memory for all of them.
        const double grains = static_cast<double>(build_snapshot(sc).size());
        const double per_sample =
            (16.0 * grains + 100.0) * static_cast<double>(sc.vacf.k0_per_n.size());
        const double max_samples =
            std::min(0.5 * machine_bytes() / per_sample,
                     static_cast<double>(kMax) / static_cast<double>(sc.vacf.sample_every));
        if (samples > max_samples) {
            const std::string what =
                " holds " + fmt(samples) + " velocity samples of " + fmt(grains) + " grains for " +
                fmt(static_cast<double>(sc.vacf.k0_per_n.size())) + " energies (every " +
                fmt(sample) + "), about " + fmt(samples * per_sample / 1073741824.0) +
                " GiB or beyond the 1e12-step limit; this machine takes " +
                fmt(std::floor(max_samples));
            if (sc.dynamics.dt > 0.0 && 8.0 <= max_samples)
                refuse(sc, "dynamics.dt",
                       "= " + fmt(vdt) + " with vacf.duration = " + fmt(sc.vacf.duration) + what +
                           ": use dynamics.dt >= " +
                           fmt_bound(sc.vacf.duration /
                                         (max_samples * static_cast<double>(sc.vacf.sample_every)),
                                     true) +
                           " (or 0, automatic)");
            refuse(sc, "vacf.duration",
                   "= " + fmt(sc.vacf.duration) + what +
                       ": use vacf.duration <= " + fmt_bound(max_samples * sample, false));
        }
        checked_steps(sc, sc.vacf.duration, vdt, "vacf.duration");
        break;
    }
    }
    return planned_steps;
}

} // namespace grains
