// Switching (paper Figs. AllPart_switch, AllPart_switch_CB_1): F1(omega0) over sliding windows
// while the pressure is switched by resizing all grains (or the control grain) at fixed box:
// step switching on->off and off->on at t*, or a square wave of half-period Delta t.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "io/checks.hpp"
#include "io/output.hpp"
#include "measurements/measure.hpp"
#include "measurements/measurements.hpp"
#include "parallel/parallel_jobs.hpp"
#include "parallel/partition.hpp"
#include "parallel/progress.hpp"
#include "parallel/run_timing.hpp"
#include "protocols/number_text.hpp"
#include "protocols/switching_run.hpp"
#include "switching.hpp"

namespace grains {

namespace {

// A level that still moves by more than this (relative) over the last quarter before the switch
// is reported as drifting (a warning; its error carries the drift).
constexpr double kSteadyDrift = 0.05;
// A level whose windows scatter by more than this (the standard deviation of ln F1, a factor
// 1.28) jumps about rather than settles (contacts opening and closing): not steady. Measured:
// the device's switches scatter by 2e-4 to 0.03, AllPart_switch_CB_1_a's by 1.0-1.1.
constexpr double kSteadyScatter = 0.25;

// The error of t_s on either side, from the parts switching_time_with_error adds up. Below t_s:
// the window (the end-time window lags the instantaneous amplitude by up to W, so the crossing
// lies before t_s), the hop and the threshold; never below t* (t_s >= 0 after the switch).
// Above it: the hop, the threshold and the band (the later crossings). The threshold's part is
// the larger move of the two, on both sides. Their sum, `error`, bounds both sides at once.
struct SidedError {
    double lower = 0.0, upper = 0.0;
};
SidedError sided_error(const SwitchingTime& ts) {
    if (!(ts.t > 0.0))
        return {};
    return {std::min(ts.window_part + ts.hop_part + ts.threshold_part, ts.t),
            ts.hop_part + ts.threshold_part + ts.band_part};
}

// "51.1 -12/+75" (periods), or "not crossed".
std::string time_text(double t, double lower, double upper) {
    if (!(t > 0.0))
        return "not crossed";
    char b[96];
    std::snprintf(b, sizeof b, "%.4g -%.2g/+%.2g", t, lower, upper);
    return b;
}

// The two steady levels before the first switch (F1 is |DFT| / M of the window: half the
// amplitude of a steady sine; gain's |u1| is twice it: u1_amplitude_*).
void put_levels(nlohmann::json& summary, const SteadyLevel& on, const SteadyLevel& off) {
    summary["F1_on"] = on.f;
    summary["F1_off"] = off.f;
    summary["F1_on_error"] = on.rel_error; // relative
    summary["F1_off_error"] = off.rel_error;
    summary["F1_on_drift"] = on.drift; // relative, over the last quarter before t*
    summary["F1_off_drift"] = off.drift;
    summary["F1_on_scatter"] = on.scatter; // the standard deviation of ln F1 over that quarter
    summary["F1_off_scatter"] = off.scatter;
    summary["u1_amplitude_on"] = 2.0 * on.f;
    summary["u1_amplitude_off"] = 2.0 * off.f;
    summary["threshold"] = std::sqrt(on.f * off.f);
}

// The steady-state check: damping, and each level moved by at most kSteadyDrift over the last
// quarter before the switch and scattered by at most kSteadyScatter within it. A switch that fails
// it is flagged in summary.json, in the sweep's rows and in the plots, not only warned about on
// stderr. Returns why it failed ("" passed).
std::string steady_state_check(nlohmann::json& summary, const SteadyLevel& on_level,
                               const SteadyLevel& off_level, double b) {
    std::string failed;
    if (!(b > 0.0))
        failed = "dynamics.damping = 0: nothing decays";
    for (const auto& [state, level] : {std::pair{"on", on_level}, std::pair{"off", off_level}})
        if (level.drift > kSteadyDrift) {
            char why[128];
            std::snprintf(why, sizeof why, "the %s state's F1 drifts by %.2g%% (> %.2g%%)", state,
                          100.0 * level.drift, 100.0 * kSteadyDrift);
            failed += (failed.empty() ? "" : "; ") + std::string(why);
        }
    for (const auto& [state, level] : {std::pair{"on", on_level}, std::pair{"off", off_level}})
        if (level.scatter > kSteadyScatter) {
            char why[160];
            std::snprintf(why, sizeof why,
                          "the %s state's F1 scatters by a factor %.2g from window to window "
                          "(sd of ln F1 %.2g > %.2g): it jumps about rather than settles",
                          state, std::exp(level.scatter), level.scatter, kSteadyScatter);
            failed += (failed.empty() ? "" : "; ") + std::string(why);
        }
    summary["steady_state"]["drift_limit"] = kSteadyDrift;
    summary["steady_state"]["scatter_limit"] = kSteadyScatter;
    summary["steady_state"]["passed"] = failed.empty();
    summary["steady_state"]["failed_because"] = failed;
    summary["steady_state_passed"] = failed.empty();
    return failed;
}

// One switching experiment (both directions for a step). Its one-line result is printed as it
// ends, so a sweep shows each point's line as it finishes, before the table.
MeasureResult run_switch(const MeasureInput& in) {
    const Scene& on = in.scene;
    const Scene off = off_state_scene(in.text, in.sets, on);
    const auto t0 = std::chrono::steady_clock::now();
    const double w0 = on.drive.omega, period = 2.0 * M_PI / w0;
    const auto& sw = on.switching;
    // Relax both states first (their sizes are what the switch swaps), then run in parallel.
    PreparedScene p_on = prepare_scene(on, 1);
    PreparedScene p_off = as_off_state([&] { return prepare_scene(off, 1); });
    // The steady state before the switch: at least kSteadyDampingTimes m_max / b, else the run
    // before it (and a step's run after it) is extended to that, and the output says so.
    const double m_max = p_on.sim->state().heaviest_mass();
    const double b = on.dynamics.damping;
    const double needed = steady_periods_needed(m_max, b, w0);
    const bool step = sw.mode == "step";
    // A damping too weak to reach a steady state within the extension is refused by
    // check_measurement (steady_extension_refusal) before anything is relaxed.
    const SwitchPeriods ran = switch_periods(sw, needed);
    const double before = ran.before, after = ran.after;
    const bool extended = before > sw.before_periods || after > sw.after_periods;
    std::string steady_note;
    if (!(b > 0.0))
        steady_note = "dynamics.damping = 0: no transient decays, so no state before the switch "
                      "is steady and the switching times are not defined";
    else if (extended)
        steady_note = "extended switch.before_periods from " + number_text(sw.before_periods) +
                      " to " + number_text(before) +
                      (after > sw.after_periods
                           ? " and switch.after_periods from " + number_text(sw.after_periods) +
                                 " to " + number_text(after)
                           : std::string()) +
                      " periods: the state before a switch is steady only after " +
                      number_text(kSteadyDampingTimes) + " m_max / b = " + whole_text(needed) +
                      " periods (m_max = " + number_text(m_max) + ", b = " + number_text(b) +
                      "); set them at least that long to run exactly what you ask";
    if (!steady_note.empty())
        std::fprintf(stderr, "grains: note: switch: %s\n", steady_note.c_str());
    std::vector<double> switches;
    const double total = ran.total;
    if (sw.mode == "step") {
        switches = {before};
    } else {
        for (int c = 0; c < 2 * sw.cycles; ++c)
            switches.push_back(before + c * sw.half_periods);
    }
    const std::vector<double> size_on = p_on.sim->state().diameter,
                              size_off = p_off.sim->state().diameter;
    // A square wave's second run holds the off state up to the first switch: its steady level,
    // so the square wave has both levels and a threshold as a step has.
    std::vector<SwitchRun> runs(2);
    // The run that starts on is the longer one: its steps are the bar (a count of two jobs
    // would say nothing for the whole run).
    std::optional<Progress> bar;
    // What it will cost, before it runs (a small damping can make the runs long).
    const double steps_per_period = std::round(period / p_on.sim->dt());
    if (in.progress && partition::is_root() && progress_shown())
        std::fprintf(stderr,
                     "switch: runs of %.4g and %.4g MD steps (%s and %s periods of drive.omega at "
                     "%.0f steps per period%s)\n",
                     total * steps_per_period, (step ? total : before) * steps_per_period,
                     whole_text(total).c_str(), whole_text(step ? total : before).c_str(),
                     steps_per_period,
                     steps_per_period > on.dynamics.steps_per_period
                         ? ", more than dynamics.steps_per_period: the step is kept stable "
                           "for the damping and the stiffest contact"
                         : "");
    const auto started = std::chrono::steady_clock::now();
    const auto progress = [&](double done, double all) {
        if (!bar)
            bar.emplace("switch", all, in.progress, 0.0, started);
        bar->update(done);
    };
    // On one thread the two runs go one after the other: the bar counts both (it counted the
    // first, and said half the time: 28 s of a 52 s run). The second's work, in the first's:
    // a step's runs are alike, a square wave's second holds the off state up to t* only.
    const bool in_turn = in.threads < 2;
    const double second = sw.mode == "step" ? 1.0 : before / total;
    double first_all = 0.0;
    const std::function<void(double, double)> progress_first = [&](double done, double all) {
        first_all = all;
        progress(done, in_turn ? all * (1.0 + second) : all);
    };
    std::function<void(double, double)> progress_second;
    if (in_turn)
        progress_second = [&](double done, double) {
            progress(first_all + done, first_all * (1.0 + second));
        };
    rethrow_first_error(run_parallel_jobs(
        2, in.threads, "switch",
        [&](std::size_t i) {
            if (i == 0)
                runs[i] = run_switching(on, p_on, size_off, true, switches, total, progress_first);
            else if (sw.mode == "step")
                runs[i] =
                    run_switching(off, p_off, size_on, false, switches, total, progress_second);
            else
                runs[i] = run_switching(off, p_off, size_on, false, {}, before, progress_second);
            return nlohmann::json();
        },
        false));
    if (bar)
        bar->finish();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double t_star = before * period;
    MeasureResult r;
    nlohmann::json& summary = r.summary;
    summary = {{"version", GRAINS_VERSION},
               {"mode", sw.mode},
               {"omega0", w0},
               {"p_on", on.pressure.target},
               {"p_off", on.gain.p_off},
               {"damping", on.dynamics.damping},
               {"amplitude", on.drive.amplitude},
               {"window_periods", sw.window_periods},
               {"hop_periods", sw.hop_periods},
               {"steady_state",
                {{"rule", "switch.before_periods (and a step's switch.after_periods) >= " +
                              number_text(kSteadyDampingTimes) + " m_max / b, else extended"},
                 {"m_max", m_max},
                 {"damping_time_periods", b > 0.0 ? m_max / b / period : -1.0},
                 {"needed_periods", needed},
                 {"before_periods_requested", sw.before_periods},
                 {"before_periods_used", before},
                 {"after_periods_requested", sw.after_periods},
                 {"after_periods_used", after},
                 {"extended", extended},
                 {"note", steady_note}}},
               {"wall_seconds", wall},
               {"scene", toml_to_json(on.resolved)}};
    std::vector<std::vector<double>> rows;
    if (sw.mode == "step") {
        // Steady values: over the last quarter before t* (steady_level) and the last fifth.
        const double end = total * period;
        const SteadyLevel on_level = steady_level(runs[0].f1, t_star);
        const SteadyLevel off_level = steady_level(runs[1].f1, t_star);
        const double f_on = on_level.f, f_off = off_level.f;
        const double f_on_end = windowed_mean(runs[1].f1, end - 0.2 * after * period, end);
        const double f_off_end = windowed_mean(runs[0].f1, end - 0.2 * after * period, end);
        for (const double f : {f_on, f_off}) // a ratio needs two outputs that moved
            if (!(f > 0.0))
                throw NonFiniteResult(
                    std::string("grains switch: the ") + (f == f_on ? "on" : "off") +
                    " state's output did not move before the switch (F1 = " + number_text(f) +
                    " at drive.omega = " + number_text(w0) +
                    "), so there is no on/off ratio: drive nearer the band");
        const SwitchingTime ts1 = switching_time_with_error(runs[0].f1, t_star, on_level, off_level,
                                                            runs[0].window_time, runs[0].hop_time);
        const SwitchingTime ts2 = switching_time_with_error(runs[1].f1, t_star, on_level, off_level,
                                                            runs[1].window_time, runs[1].hop_time);
        put_levels(summary, on_level, off_level);
        summary["F1_on_after_switch"] =
            f_on_end; // reached after off->on: a check on the steady state
        summary["F1_off_after_switch"] = f_off_end;
        summary["gain_ratio_windows"] = f_on / f_off;
        // On not above off: nothing switches, and there are no switching times (a level only
        // crosses the threshold between two near-equal levels). Flagged, not refused: the sweep
        // goes on.
        const bool switches = f_on > f_off;
        summary["switches"] = switches;
        if (!switches)
            std::fprintf(
                stderr,
                "grains: warning: switch (b = %g): the on state's F1 (%.4g) is not above "
                "the off state's (%.4g, %.3g times it): nothing switches%s, so there are no "
                "switching times (summary.json: switches = false, "
                "t_s*_periods null, the threshold's crossings as "
                "t_s*_crossing_without_switch_periods)\n",
                on.dynamics.damping, f_on, f_off, f_off / f_on,
                f_off > 2.0 * f_on ? " (inverted: the off state transmits more at this drive)"
                                   : "");
        const auto periods = [&](double t) { return t > 0 ? t / period : -1.0; };
        // Where nothing switches there is no switching time (-1 here, null once written, as for
        // a threshold never crossed); the crossings between the near-equal levels kept apart.
        const auto ts_periods = [&](double t) { return switches ? periods(t) : -1.0; };
        summary["t_s1_periods"] = ts_periods(ts1.t); // omega0 t_s / 2 pi
        summary["t_s2_periods"] = ts_periods(ts2.t);
        for (const auto& [name, ts] : {std::pair{"t_s1", ts1}, std::pair{"t_s2", ts2}}) {
            const std::string n = name;
            summary[n + "_error_periods"] = switches && ts.t > 0 ? ts.error / period : 0.0;
            const SidedError e = switches ? sided_error(ts) : SidedError{};
            summary[n + "_error_lower_periods"] = e.lower / period;
            summary[n + "_error_upper_periods"] = e.upper / period;
            if (!switches)
                summary[n + "_crossing_without_switch_periods"] = periods(ts.t);
            summary[n + "_last_crossing_periods"] = periods(ts.last);
            summary[n + "_error_parts"] = {{"window", ts.window_part / period},
                                           {"hop", ts.hop_part / period},
                                           {"threshold", ts.threshold_part / period},
                                           {"band", ts.band_part / period}};
            // A time is resolved where even its lower end, t_s less its lower error, is at
            // least one window and hop, W + h: the switch surely took longer than the windows
            // resolve. Judged by the value alone, 12.64 -12/+2 (a lower end of 0.64) passed.
            const double t = summary[n + "_periods"].get<double>();
            summary[n + "_resolved"] =
                !(t > 0.0) || t - summary[n + "_error_lower_periods"].get<double>() >=
                                  sw.window_periods + sw.hop_periods;
        }
        const double floor_periods = sw.window_periods + sw.hop_periods;
        // An upper error many times the time: F1 crossed the threshold again long after.
        const auto loose = [&](const char* n) {
            const std::string k = n;
            return loose_time(summary[k + "_periods"].get<double>(),
                              summary[k + "_error_upper_periods"].get<double>());
        };
        const auto time_of = [&](const char* n) {
            const std::string k = n;
            std::string text = time_text(summary[k + "_periods"].get<double>(),
                                         summary[k + "_error_lower_periods"].get<double>(),
                                         summary[k + "_error_upper_periods"].get<double>());
            if (!summary[k + "_resolved"].get<bool>())
                text += "*";
            if (loose(n))
                text += "^";
            return text;
        };
        const bool unresolved = switches && !(summary["t_s1_resolved"].get<bool>() &&
                                              summary["t_s2_resolved"].get<bool>());
        summary["fixed_network_fell_back_on_to_off"] = runs[0].network_fell_back;
        summary["fixed_network_fell_back_off_to_on"] = runs[1].network_fell_back;
        for (std::size_t k = 0; k < std::min(runs[0].f1.f.size(), runs[1].f1.f.size()); ++k)
            rows.push_back(
                {(runs[0].f1.t_end[k] - t_star) / period, runs[0].f1.f[k], runs[1].f1.f[k]});
        const std::string failed = steady_state_check(summary, on_level, off_level, b);
        // The two levels are told apart where ln(F1_on / F1_off) exceeds the sum of their
        // relative errors: a drive far from the band leaves both at the noise floor, and a
        // threshold between them is noise (drive.omega = 1e3: ratio 3.2, errors 92% and 220%).
        const double level_errors = on_level.rel_error + off_level.rel_error;
        const bool levels_resolved = std::log(f_on / f_off) > level_errors;
        // Judged only with damping (b = 0 has no steady level to judge): null there.
        summary["levels_resolved"] =
            b > 0.0 ? nlohmann::json(levels_resolved) : nlohmann::json(nullptr);
        // Without damping no state before the switch is steady, and levels not told apart have
        // no threshold: their crossings are printed as crossings, not as switching times.
        const bool defined = b > 0.0 && switches && levels_resolved;
        summary["switching_times_defined"] = defined;
        std::string undefined_because;
        if (!(b > 0.0))
            undefined_because = "without damping no state before the switch is steady";
        else if (!switches)
            undefined_because = "the on state's F1 is not above the off state's: nothing switches";
        else if (!defined) {
            char why[200];
            std::snprintf(why, sizeof why,
                          "the on and off levels are not told apart: ln(F1 on / off) = %.3g is "
                          "within their errors %.2g + %.2g: the ratio is not determined",
                          std::log(f_on / f_off), on_level.rel_error, off_level.rel_error);
            undefined_because = why;
        }
        summary["switching_times_undefined_because"] = undefined_because;
        if (b > 0.0 && switches && !defined)
            std::fprintf(stderr,
                         "grains: warning: switch (b = %g): %s, so there are no switching times "
                         "(summary.json: switching_times_defined = false); drive nearer the band "
                         "(grains spectrum) or run longer\n",
                         b, undefined_because.c_str());
        std::string floor_note =
            unresolved ? " (* not resolved: its lower error reaches below the resolution W + "
                         "h = " +
                             number_text(floor_periods) +
                             " periods, so the switch may have been faster than the windows "
                             "tell)"
                       : "";
        if (switches && (loose("t_s1") || loose("t_s2")))
            floor_note += " (^ an upper error over 5 times the time: F1 crossed the threshold "
                          "again long after, so the time is its first crossing and may be much "
                          "later; see t_s*_last_crossing_periods)";
        const std::string failed_note =
            failed.empty() ? "" : " [steady-state check failed: " + failed + "]";
        // The threshold's first crossing, without an error: what b = 0 has instead of a time.
        const auto crossing = [&](const SwitchingTime& ts) {
            if (!(ts.t > 0.0))
                return std::string("none");
            char b[32];
            std::snprintf(b, sizeof b, "%.4g", ts.t / period); // the times' digits
            return std::string(b);
        };
        // The command's result line; a sweep's point has its row instead (this line, printed per
        // point on stdout before the table, broke `sweep ... | head`).
        if (in.progress && defined)
            std::printf("switch (b = %g mass / time): F1 on %.4g, off %.4g sigma (ratio %.4g); "
                        "omega0 t_s/2pi (periods of the drive): on->off %s, off->on %s%s; %.1f "
                        "s%s%s\n",
                        on.dynamics.damping, f_on, f_off, f_on / f_off,
                        switches ? time_of("t_s1").c_str() : "none (nothing switches)",
                        switches ? time_of("t_s2").c_str() : "none", floor_note.c_str(), wall,
                        extended ? " (runs extended to 10 m_max / b)" : "", failed_note.c_str());
        else if (in.progress)
            std::printf("switch (b = %g mass / time): F1 on %.4g, off %.4g sigma (ratio %.4g); "
                        "no switching times (%s); the threshold's first crossings, in periods "
                        "after t*: on->off %s, off->on %s; %.1f s%s\n",
                        b, f_on, f_off, f_on / f_off, undefined_because.c_str(),
                        crossing(ts1).c_str(), crossing(ts2).c_str(), wall, failed_note.c_str());
        // Where there is no switching time (b = 0, nothing switches, a threshold never crossed)
        // its keys are null, as the sweep's cells are nan: never a number that reads as a time.
        for (const auto& [name, ts] : {std::pair{"t_s1", ts1}, std::pair{"t_s2", ts2}}) {
            const std::string n = name;
            summary[n + "_first_crossing_periods"] =
                ts.t > 0.0 ? nlohmann::json(ts.t / period) : nlohmann::json(nullptr);
            if (defined && switches && ts.t > 0.0)
                continue;
            for (const char* k : {"_periods", "_error_periods", "_error_lower_periods",
                                  "_error_upper_periods", "_resolved", "_last_crossing_periods"})
                summary[n + k] = nullptr;
            if (summary.contains(n + "_crossing_without_switch_periods") &&
                !(summary[n + "_crossing_without_switch_periods"].get<double>() > 0.0))
                summary[n + "_crossing_without_switch_periods"] = nullptr;
        }
        for (const auto& [state, level] : {std::pair{"on", on_level}, std::pair{"off", off_level}})
            if (level.drift > kSteadyDrift)
                std::fprintf(
                    stderr,
                    "grains: warning: switch (b = %g, omega0 = %g): the %s state's F1 still "
                    "drifts by %.2g%% over the last quarter before the switch (more than "
                    "%.2g%%): its level, the threshold and t_s carry that in their errors\n",
                    b, on.drive.omega, state, 100.0 * level.drift, 100.0 * kSteadyDrift);
    } else {
        for (std::size_t k = 0; k < runs[0].f1.f.size(); ++k) {
            const double tt = runs[0].f1.t_end[k];
            int st = 1;
            for (const auto& [tc, on_state] : runs[0].state_changes)
                if (tc <= tt)
                    st = on_state;
            rows.push_back({(tt - t_star) / (sw.half_periods * period), runs[0].f1.f[k],
                            static_cast<double>(st)});
        }
        // The two steady levels before the first switch, as a step's (the off one from the
        // off state held as long), and their drift: the same steady-state check.
        const SteadyLevel on_level = steady_level(runs[0].f1, t_star);
        const SteadyLevel off_level = steady_level(runs[1].f1, t_star);
        put_levels(summary, on_level, off_level);
        summary["gain_ratio_windows"] = off_level.f > 0.0 ? on_level.f / off_level.f : -1.0;
        summary["switches"] = on_level.f > off_level.f;
        const std::string failed = steady_state_check(summary, on_level, off_level, b);
        if (in.progress)
            std::printf(
                "square wave: Delta t = %g periods, %d cycles; F1 on %.4g, off %.4g sigma (ratio "
                "%.4g) before the first switch; %zu windows; %.1f s%s\n",
                sw.half_periods, sw.cycles, on_level.f, off_level.f,
                off_level.f > 0.0 ? on_level.f / off_level.f : 0.0, rows.size(), wall,
                failed.empty() ? "" : (" [steady-state check failed: " + failed + "]").c_str());
    }
    r.tables.push_back(
        {"switch.csv",
         sw.mode == "step" ? "t_minus_tstar_periods,F1_on_to_off,F1_off_to_on" : "t_over_dt,F1,on",
         std::move(rows)});
    return r;
}

} // namespace

MeasurementEntry switch_measurement() {
    MeasurementEntry m;
    m.name = "switch";
    m.help = "F1(omega0) over time while switching between p_on and gain.p_off";
    m.check = Measurement::switching;
    m.run = run_switch;
    m.plot = "switch";
    m.reads = device_keys();
    // Of gain.*, only what the switch reads: the off state, the sampling, the force path.
    m.reads.insert(m.reads.end(), {"drive.", "gain.p_off", "gain.sample_every",
                                   "gain.fixed_network", "switch.", "knobs.n", "knobs.count"});
    // Switching times against one parameter (paper Fig. AllPart_dGdt inset: t_s vs b).
    SweepTable& s = m.sweep;
    // At b = 0 a row has no switching times: nan (its crossings stay in the point's summary).
    // A yes/no of the point's result as 1/0 (yes where an older result lacks it).
    const auto flag_cell = [](const char* key) {
        return [key](const nlohmann::json& r) { return r.value(key, true) ? 1.0 : 0.0; };
    };
    // A row's switching time, its errors and whether it is resolved: nan where there is no time
    // (b = 0: not defined; nothing switches; never crossed, -1 in the point's summary), never a
    // number that reads as one.
    const auto has_time = [](const nlohmann::json& r, const std::string& t) {
        const auto at = r.find(t + "_periods"); // null where there is none (-1 before)
        return r.value("switching_times_defined", true) && r.value("switches", true) &&
               at != r.end() && at->is_number() && at->get<double>() > 0.0;
    };
    const auto time_cell = [has_time](const char* key) {
        const std::string k = key, t = k.substr(0, 4); // "t_s1" or "t_s2"
        return [has_time, k, t](const nlohmann::json& r) {
            return has_time(r, t) ? r[k].get<double>() : static_cast<double>(NAN);
        };
    };
    const auto time_flag = [has_time](const char* key) {
        const std::string k = key, t = k.substr(0, 4);
        return [has_time, k, t](const nlohmann::json& r) {
            return has_time(r, t) ? (r.value(k, true) ? 1.0 : 0.0) : static_cast<double>(NAN);
        };
    };
    // 1 where the upper error is over five times the time (the line's "^"): F1 crossed the
    // threshold again long after, and the time is in effect a lower bound.
    const auto loose_flag = [has_time](const char* t) {
        const std::string k = t;
        return [has_time, k](const nlohmann::json& r) {
            if (!has_time(r, k))
                return static_cast<double>(NAN);
            return loose_time(r[k + "_periods"].get<double>(),
                              r.value(k + "_error_upper_periods", 0.0))
                       ? 1.0
                       : 0.0;
        };
    };
    s.columns = {
        {"F1_on", json_number("F1_on"), "F1_on", "%-12.4g"},
        {"F1_off", json_number("F1_off"), "F1_off", "%-12.4g"},
        {"t_s1_periods", time_cell("t_s1_periods"), "t_s1", "%-10.4g"},
        {"t_s1_error_periods", time_cell("t_s1_error_periods"), "", ""},
        {"t_s1_error_lower_periods", time_cell("t_s1_error_lower_periods"), "t_s1-", "%-8.2g"},
        {"t_s1_error_upper_periods", time_cell("t_s1_error_upper_periods"), "t_s1+", "%-8.2g"},
        {"t_s2_periods", time_cell("t_s2_periods"), "t_s2", "%-10.4g"},
        {"t_s2_error_periods", time_cell("t_s2_error_periods"), "", ""},
        {"t_s2_error_lower_periods", time_cell("t_s2_error_lower_periods"), "t_s2-", "%-8.2g"},
        {"t_s2_error_upper_periods", time_cell("t_s2_error_upper_periods"), "t_s2+", "%-8.2g"},
        {"steady_state_passed", flag_cell("steady_state_passed"), "steady", "%-7.0f"},
        // 0: the on state's F1 is not above the off state's, nothing switches, and t_s1, t_s2
        // are nan (no switching time).
        {"switches", flag_cell("switches"), "switches", "%-9.0f"},
        // 0: the time lies below one window and hop (W + h): not resolved.
        {"t_s1_resolved", time_flag("t_s1_resolved"), "res1", "%-5.0f"},
        {"t_s2_resolved", time_flag("t_s2_resolved"), "res2", "%-5.0f"},
        {"t_s1_loose", loose_flag("t_s1"), "loose1", "%-7.0f"},
        {"t_s2_loose", loose_flag("t_s2"), "loose2", "%-7.0f"},
        // 0: at b = 0 no level before the switch is steady, or the on and off levels are not
        // told apart within their errors: t_s1, t_s2 are nan (the point's summary says why).
        {"switching_times_defined", flag_cell("switching_times_defined"), "defined", "%-8.0f"},
        // 0: ln(F1 on / off) within the levels' errors (no threshold between them); nan at
        // b = 0, where no level is steady.
        {"levels_resolved",
         [](const nlohmann::json& r) {
             const auto at = r.find("levels_resolved");
             if (at == r.end())
                 return static_cast<double>(NAN); // not judged (a square wave, an older result)
             return at->is_boolean() ? (at->get<bool>() ? 1.0 : 0.0) : static_cast<double>(NAN);
         },
         "apart", "%-6.0f"},
        // 1: the run before the switch (or a step's after it) was extended to a steady state.
        {"extended",
         [](const nlohmann::json& r) {
             return r.contains("steady_state") && r["steady_state"].value("extended", false) ? 1.0
                                                                                             : 0.0;
         },
         "extended", "%-9.0f"},
        {"wall_seconds", json_number("wall_seconds"), "wall s", "%.2f"}};
    s.network = true; // of the on state (the sweep relaxes it once more)
    s.plot = "switch_sweep";
    s.point = [](const MeasureInput& in) {
        nlohmann::json j = run_switch(in).summary;
        j.erase("scene");
        return j;
    };
    s.summary_fields = [](const Scene& base) {
        return nlohmann::json{{"scene_source", base.source}};
    };
    // Unresolved times, on stderr too: a row's 0 under res1 / res2 is easy to read past, and
    // a fit of t_s against b through them fits the windows, not the switch.
    s.finish = [](const std::string& over, const std::vector<nlohmann::json>& pts) {
        std::size_t times = 0, unresolved = 0;
        std::string at;
        for (const nlohmann::json& r : pts) {
            bool any = false;
            for (const char* k : {"t_s1", "t_s2"}) {
                const std::string key = std::string(k) + "_resolved";
                if (!r.contains(key) || !r[key].is_boolean())
                    continue; // no time here (nothing switches, b = 0)
                ++times;
                if (!r[key].get<bool>()) {
                    ++unresolved;
                    any = true;
                }
            }
            if (any)
                at += (at.empty() ? "" : ", ") + number_text(r.value("value", std::nan("")));
        }
        if (unresolved > 0 && partition::is_root())
            std::fprintf(stderr,
                         "grains: warning: %zu of %zu switching times are not resolved (the time "
                         "less its lower error is below the windows' W + h) at %s = %s: their "
                         "rows say res1 / res2 = 0 and the plot draws them faded; they bound "
                         "nothing below W + h\n",
                         unresolved, times, over.c_str(), at.c_str());
    };
    s.note = [](const nlohmann::json& r) {
        if (!r.value("switching_times_defined", true))
            return "  [no switching times: " +
                   r.value("switching_times_undefined_because",
                           std::string("without damping no state before the switch is steady")) +
                   "]";
        return r.value("switches", true) ? std::string()
                                         : std::string("  [nothing switches: F1 on <= off, no "
                                                       "switching times]");
    };
    return m;
}

} // namespace grains
