// Switching (paper Figs. AllPart_switch, AllPart_switch_CB_1): F1(omega0) over sliding windows
// while the pressure is switched by resizing all grains (or the control grain) at fixed box:
// step switching on->off and off->on at t*, or a square wave of half-period Delta t.
#include <chrono>
#include <cmath>
#include <cstdio>

#include "io/checks.hpp"
#include "io/output.hpp"
#include "measurements/measure.hpp"
#include "measurements/measurements.hpp"
#include "parallel/parallel_jobs.hpp"
#include "parallel/run_timing.hpp"
#include "protocols/number_text.hpp"
#include "protocols/switching_run.hpp"
#include "switching.hpp"

namespace grains {

namespace {

double mean_between(const WindowedAmplitude& a, double t_lo, double t_hi) {
    double s = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < a.f.size(); ++k)
        if (a.t_end[k] > t_lo && a.t_end[k] <= t_hi) {
            s += std::log(a.f[k]);
            ++n;
        }
    return n ? std::exp(s / n) : 0.0;
}

// One switching experiment (both directions for a step). Its one-line result is printed as it
// ends, so a sweep shows each point's line as it finishes, before the table.
MeasureResult run_switch(const MeasureInput& in) {
    const Scene& on = in.scene;
    const Scene off = off_state_scene(in.text, in.sets, on);
    const auto t0 = std::chrono::steady_clock::now();
    const double w0 = on.drive.omega, period = 2.0 * M_PI / w0;
    const auto& sw = on.switching;
    std::vector<double> switches;
    double total = 0.0;
    if (sw.mode == "step") {
        switches = {sw.before_periods};
        total = sw.before_periods + sw.after_periods;
    } else {
        for (int c = 0; c < 2 * sw.cycles; ++c)
            switches.push_back(sw.before_periods + c * sw.half_periods);
        total = sw.before_periods + 2 * sw.cycles * sw.half_periods;
    }
    // Relax both states first (their sizes are what the switch swaps), then run in parallel.
    PreparedScene p_on = prepare_scene(on, 1);
    PreparedScene p_off = as_off_state([&] { return prepare_scene(off, 1); });
    const std::vector<double> size_on = p_on.sim->state().diameter,
                              size_off = p_off.sim->state().diameter;
    const std::size_t n_runs = sw.mode == "step" ? 2 : 1;
    std::vector<SwitchRun> runs(n_runs);
    rethrow_first_error(run_parallel_jobs(
        n_runs, in.threads, "switch",
        [&](std::size_t i) {
            runs[i] = i == 0 ? run_switching(on, p_on, size_off, true, switches, total)
                             : run_switching(off, p_off, size_on, false, switches, total);
            return nlohmann::json();
        },
        in.progress));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double t_star = sw.before_periods * period;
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
               {"wall_seconds", wall},
               {"scene", toml_to_json(on.resolved)}};
    std::vector<std::vector<double>> rows;
    if (sw.mode == "step") {
        // Steady values: before t* (after a settling quarter) and over the last fifth.
        const double settle = 0.25 * t_star, end = total * period;
        const double f_on = mean_between(runs[0].f1, settle, t_star);
        const double f_off = mean_between(runs[1].f1, settle, t_star);
        const double f_on_end =
            mean_between(runs[1].f1, end - 0.2 * sw.after_periods * period, end);
        const double f_off_end =
            mean_between(runs[0].f1, end - 0.2 * sw.after_periods * period, end);
        for (const double f : {f_on, f_off}) // a ratio needs two outputs that moved
            if (!(f > 0.0))
                throw NonFiniteResult(
                    std::string("grains switch: the ") + (f == f_on ? "on" : "off") +
                    " state's output did not move before the switch (F1 = " + number_text(f) +
                    " at drive.omega = " + number_text(w0) +
                    "), so there is no on/off ratio: drive nearer the band");
        const double ts1 = switching_time(runs[0].f1, t_star, f_on, f_off);
        const double ts2 = switching_time(runs[1].f1, t_star, f_on, f_off);
        summary["F1_on"] = f_on;
        summary["F1_off"] = f_off;
        summary["F1_on_after_switch"] =
            f_on_end; // reached after off->on: a check on the steady state
        summary["F1_off_after_switch"] = f_off_end;
        summary["gain_ratio_windows"] = f_on / f_off;
        summary["t_s1_periods"] = ts1 > 0 ? ts1 / period : -1.0; // omega0 t_s / 2 pi
        summary["t_s2_periods"] = ts2 > 0 ? ts2 / period : -1.0;
        summary["fixed_network_fell_back_on_to_off"] = runs[0].network_fell_back;
        summary["fixed_network_fell_back_off_to_on"] = runs[1].network_fell_back;
        for (std::size_t k = 0; k < std::min(runs[0].f1.f.size(), runs[1].f1.f.size()); ++k)
            rows.push_back(
                {(runs[0].f1.t_end[k] - t_star) / period, runs[0].f1.f[k], runs[1].f1.f[k]});
        std::printf("switch (b = %g): F1 on %.4g, off %.4g (ratio %.4g); omega0 t_s/2pi: on->off "
                    "%.4g, off->on %.4g; %.1f s\n",
                    on.dynamics.damping, f_on, f_off, f_on / f_off,
                    summary["t_s1_periods"].get<double>(), summary["t_s2_periods"].get<double>(),
                    wall);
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
        std::printf("square wave: Delta t = %g periods, %d cycles; %zu windows; %.1f s\n",
                    sw.half_periods, sw.cycles, rows.size(), wall);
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
    m.reads.insert(m.reads.end(), {"drive.", "gain.", "switch."});
    // Switching times against one parameter (paper Fig. AllPart_dGdt inset: t_s vs b).
    SweepTable& s = m.sweep;
    s.columns = {{"F1_on", json_number("F1_on"), "F1_on", "%-12.4g"},
                 {"F1_off", json_number("F1_off"), "F1_off", "%-12.4g"},
                 {"t_s1_periods", json_number("t_s1_periods"), "t_s1", "%-10.4g"},
                 {"t_s2_periods", json_number("t_s2_periods"), "t_s2", "%-10.4g"},
                 {"wall_seconds", json_number("wall_seconds"), "wall s", "%.2f"}};
    s.network = true; // of the on state (the sweep relaxes it once more)
    s.plot = "switch_sweep";
    s.point = [](const MeasureInput& in) {
        nlohmann::json j = run_switch(in).summary;
        j.erase("scene");
        return j;
    };
    s.summary_fields = [](const Scene&) { return nlohmann::json::object(); };
    return m;
}

} // namespace grains
