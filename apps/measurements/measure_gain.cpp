// Gain at one operating point (paper Eq. Gain, Appendix A): MD with a streaming single-bin DFT,
// or linear response. Each result carries its error estimate and wall time.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <future>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "dft.hpp"
#include "io/checks.hpp"
#include "io/output.hpp"
#include "linear_response.hpp"
#include "measurements/measure.hpp"
#include "measurements/measurements.hpp"
#include "parallel/parallel_jobs.hpp"
#include "parallel/partition.hpp"
#include "parallel/progress.hpp"
#include "parallel/run_timing.hpp"
#include "protocols/driven_gain.hpp"
#include "protocols/number_text.hpp"

namespace grains {

nlohmann::json measure_gain(const Scene& sc, PreparedScene& p, GainData* data, bool progress,
                            const std::function<void(double, double)>& report) {
    const auto t0 = std::chrono::steady_clock::now();
    Simulation& sim = *p.sim;
    const Ports ports = sim.state().ports;
    const double w0 = sc.drive.omega;
    nlohmann::json j;
    j["omega0"] = w0;
    j["amplitude"] = sc.drive.amplitude;
    j["damping"] = sc.dynamics.damping;
    j["pressure"] = sc.pressure.include_walls ? p.contacts.pressure : p.contacts.pressure_no_walls;
    j["method"] = sc.gain.method;
    j["ports"] = {{"input", ports.input}, {"output", ports.output}};
    j["hold_input_y"] = sc.drive.hold_y;
    // b / (2 m omega0) of the heaviest grain: above 1 every grain is overdamped at the drive,
    // and the output's tiny G is the drive dying out near the input.
    j["damping_ratio_at_omega0"] = sc.dynamics.damping / (2.0 * sim.state().heaviest_mass() * w0);
    // The relaxed packing's network against the lattice's: a gain past the stability limit (the
    // rows slid) carries the warning into summary.json, not only onto stderr.
    j["lattice_contacts"] = p.lattice_contacts;
    j["relaxed_contacts"] = p.contacts.n_contacts();
    j["network_intact"] = p.network_intact;
    if (!p.warning.empty())
        j["warning"] = p.warning;
    const Snapshot relaxed = sim.state().snapshot();
    // Linear response is cheap: always give its A0* (where MD stops being linear).
    LinearResponseSetup lrs{ports.input, ports.output, sc.drive.hold_y, sc.dynamics.damping};
    const LinearResponse lr = [&] {
        PhaseTimer timer(AppPhase::analysis);
        return linear_response(relaxed, sc.law, lrs, {w0});
    }();
    const LinearResponsePoint& lp = lr.points.front();
    j["a0_break_linear"] = lp.a0_break;
    j["linear_valid"] = sc.drive.amplitude < lp.a0_break;
    j["gain_linear"] = lp.gain;
    if (sc.gain.method == "linear") {
        j["gain"] = lp.gain;
        j["F1_amplitude"] = lp.gain * sc.drive.amplitude; // for an infinite window
        j["F3_amplitude"] = sc.drive.amplitude;
        j["error_estimate"] = 0.0; // exact for the linearised model; see a0_break_linear
        j["determined"] = true;
        j["error_parts"] = {{"window", 0.0}, {"time_step", 0.0}};
        j["wall_seconds"] = lr.wall_seconds;
        return j;
    }
    // The integrator's own steady state (velocity Verlet's frequency shift ~ omega^2 dt^2 / 24
    // and its damping factors), from one more solve: the time step's share of the MD error.
    LinearResponseSetup lrs_dt = lrs;
    lrs_dt.dt = sim.dt();
    const double gain_discrete = [&] {
        PhaseTimer timer(AppPhase::analysis);
        return linear_response(relaxed, sc.law, lrs_dt, {w0}).points[0].gain;
    }();
    std::optional<Progress> bar;
    const auto driven = std::chrono::steady_clock::now();
    const DrivenGain d = run_driven_gain(sc, sim, [&](double done, double total) {
        if (report) {
            report(done, total);
            return;
        }
        if (!bar)
            bar.emplace("gain p=" + number_text(j["pressure"].get<double>()), total, progress, 0.0,
                        driven);
        bar->update(done);
    });
    if (bar)
        bar->finish();
    if (data) {
        data->u1 = d.u1;
        data->u3 = d.u3;
        data->delta = d.delta;
    }
    const double g = d.gain, g1 = d.gain_first_half, g2 = d.gain_second_half;
    // Window: the larger change of G from T to either half, times 2 (a transient decaying within
    // the window can make one half agree with T by accident; tests/test_error_bars.cpp).
    // Time step: exact for the linearised model. Added as a bound, not in quadrature.
    const double background = d.side_bins;
    const double err_window = 2.0 * std::max(std::abs(g - g1), std::abs(g - g2)) + background;
    const double err_dt = std::abs(gain_discrete - lp.gain);
    // An output amplitude below the rounding of a coordinate is beyond what a double-precision
    // run resolves: separations are rounded on their scale, a diameter or, across the periodic
    // wrap, the box. An output that never moved has no window or side-bin error, yet says
    // nothing of a gain below u_min / A0.
    const double f1_amplitude = d.f1_amplitude;
    const double u_min = std::numeric_limits<double>::epsilon() * d.coordinate_scale;
    const double err_resolution = f1_amplitude < u_min ? u_min / sc.drive.amplitude : 0.0;
    j["gain"] = g;
    j["gain_first_half"] = g1;
    j["gain_second_half"] = g2;
    j["error_estimate"] = err_window + err_dt + err_resolution;
    j["resolved"] = err_resolution == 0.0;
    // A gain whose error is not below it was not measured, whatever its digits say: flagged
    // in summary.json, a sweep's row and its plot, not only by the command's warning.
    j["determined"] = j["error_estimate"].get<double>() < g;
    j["error_parts"] = {{"window", err_window},
                        {"time_step", err_dt},
                        {"resolution", err_resolution},
                        {"gain_linear_at_dt", gain_discrete},
                        {"side_bins", background},
                        {"how",
                         "window: 2 max |G(T) - G(half)| over both halves + largest |F1| / |F3| "
                         "of the bins l +- 1, 2; time_step: "
                         "|G_lin(dt) - G_lin(0)|, the integrator's exact linear steady "
                         "state against the continuous one; resolution: eps L / A0 where the "
                         "output amplitude |u1| is below eps L (L: the largest of the output's "
                         "diameter and the box sides, a coordinate's rounding), else 0"}};
    // Single-bin DFT of A sin(omega0 t) over M samples is A M / 2: report amplitudes.
    j["F1_amplitude"] = f1_amplitude;
    j["F3_amplitude"] = d.f3_amplitude;
    j["samples"] = d.samples;
    j["periods"] = sc.gain.periods;
    j["omega0_delta_over_2pi"] = w0 * d.delta / (2.0 * M_PI);
    j["steps"] = d.steps;
    j["dt"] = d.dt;
    j["steps_per_period"] = d.steps_per_period;
    j["fixed_network_fallback_step"] = d.fixed_network_fallback_step;
    const bool changed = d.fixed_network_fallback_step >= 0 && d.contact_changes > 0;
    j["contacts_changed"] = changed;
    // The time-step part comes from the linearised model: it bounds nothing once contacts change.
    j["error_parts"]["time_step_bounded"] = !changed && sc.drive.amplitude < lp.a0_break;
    if (changed)
        j["error_parts"]["how"] = j["error_parts"]["how"].get<std::string>() +
                                  "; contacts changed: the time-step part is the linear model's "
                                  "and does not bound the nonlinear run's";
    j["contact_changes_sampled"] = d.contact_changes;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    j["wall_seconds"] = wall;
    j["ns_per_step"] = 1e9 * wall / static_cast<double>(std::max(1L, d.steps));
    return j;
}

namespace {

// Whether a result read back says its G (or, with `ratio`, its ratio) is determined. A point
// from a checkpoint written before the flag was is judged by the same rule, from its numbers.
bool reads_determined(const nlohmann::json& r, bool ratio = false) {
    const char* flag = ratio ? "gain_ratio_determined" : "determined";
    if (r.contains(flag))
        return r[flag].get<bool>();
    const char* value = ratio ? "gain_ratio" : "gain";
    const char* error = ratio ? "gain_ratio_error" : "error_estimate";
    if (!r.contains(value))
        return true; // nothing of that kind measured (a point without an off state)
    const double v = r[value].is_number() ? r[value].get<double>() : NAN;
    const double e = r.contains(error) && r[error].is_number() ? r[error].get<double>() : NAN;
    return e == 0.0 || e < v;
}

void print_gain_row(const char* label, const nlohmann::json& g, bool linear) {
    if (linear) { // no MD ran: no window, no run time, no error of its own
        std::printf("%-5s p = %-9.4g G = %-12.5g |u1| = %-11.4g |u3| = %-11.4g (A0* = %.3g)\n",
                    label, g["pressure"].get<double>(), g["gain"].get<double>(),
                    g["F1_amplitude"].get<double>(), g["F3_amplitude"].get<double>(),
                    g["a0_break_linear"].get<double>());
        return;
    }
    std::printf("%-5s p = %-9.4g G = %-12.5g +- %-10.2g |u1| = %-11.4g |u3| = %-11.4g %7.2f s  "
                "(linear response %.5g, A0* = %.3g%s)\n",
                label, g["pressure"].get<double>(), g["gain"].get<double>(),
                g["error_estimate"].get<double>(), g["F1_amplitude"].get<double>(),
                g["F3_amplitude"].get<double>(), g["wall_seconds"].get<double>(),
                g["gain_linear"].get<double>(), g["a0_break_linear"].get<double>(),
                g.value("contacts_changed", false)
                    ? "; contacts changed: time-step error not bounded"
                    : "");
    // The headline itself says what the warning below explains (G = 1.5e281 read as a result).
    if (!reads_determined(g))
        std::printf("      (not determined: the error is not below G)\n");
}

struct GainRatio {
    double ratio = 0.0, error = 0.0;
};

// G_on / G_off with its error (the relative errors added, a bound); throws NonFiniteResult when
// either output did not move, so there is no ratio.
GainRatio gain_ratio(const nlohmann::json& on, const nlohmann::json& off, double omega) {
    const double gon = on["gain"], goff = off["gain"];
    for (std::size_t i = 0; i < 2; ++i) // a ratio needs two outputs that moved
        if (!((i == 0 ? gon : goff) > 0.0)) {
            const nlohmann::json& g = i == 0 ? on : off;
            char what[160];
            std::snprintf(what, sizeof what,
                          "G = 0 +- %.3g at drive.omega = %.6g; the linear response gives %.3g",
                          g["error_estimate"].get<double>(), omega, g["gain_linear"].get<double>());
            throw NonFiniteResult(std::string("grains gain: the ") + (i == 0 ? "on" : "off") +
                                  " state's output did not move (" + what +
                                  "), so there is no on/off ratio: drive nearer the band");
        }
    const double ratio = gon / goff;
    const double rel =
        on["error_estimate"].get<double>() / gon + off["error_estimate"].get<double>() / goff;
    return {ratio, ratio * rel};
}

// A ratio is measured where its error is below it; linear response's is exact.
bool ratio_determined(const Scene& sc, const GainRatio& q) {
    return sc.gain.method == "linear" || q.error < q.ratio;
}

// The gain of the on state and, with gain.p_off, of the off state (both relaxed and driven in
// parallel) and their ratio.
MeasureResult run_gain(const MeasureInput& in) {
    const Scene& on = in.scene;
    std::vector<Scene> scenes{on};
    if (on.gain.p_off > 0.0) {
        scenes.push_back(off_state_scene(in.text, in.sets, on));
        as_off_state([&] { check_measurement(scenes.back(), Measurement::gain); });
    }
    std::vector<GainData> data(scenes.size());
    const auto t0 = std::chrono::steady_clock::now();
    // The off state is relaxed first: a gain.p_off that cannot be reached or is unstable is
    // refused before the on state is driven (its relaxation is a small part of the work).
    std::optional<PreparedScene> off;
    if (scenes.size() > 1)
        off.emplace(as_off_state([&] { return prepare_scene(scenes[1], 1); }));
    // One bar over both states' MD steps (it was the on state's alone: it ended while the off
    // state, half the work, ran on without one). A state's total is known when it starts; until
    // then it counts as the other's.
    std::mutex bar_mutex;
    std::vector<double> done(scenes.size(), 0.0);
    std::optional<Progress> bar;
    const auto report = [&](std::size_t i) {
        return [&, i](double d, double t) {
            std::lock_guard<std::mutex> lock(bar_mutex);
            done[i] = d;
            if (!bar)
                bar.emplace(scenes.size() > 1 ? "gain (on and off states)" : "gain",
                            t * static_cast<double>(scenes.size()), in.progress, 0.0, t0);
            double sum = 0.0;
            for (double x : done)
                sum += x;
            bar->update(sum);
        };
    };
    const std::vector<JobResult> jobs = run_parallel_jobs(
        scenes.size(), in.threads, "gain",
        [&](std::size_t i) {
            if (i == 1)
                return measure_gain(scenes[i], *off, &data[i], false, report(i));
            PreparedScene p = prepare_scene(scenes[i], 1);
            return measure_gain(scenes[i], p, &data[i], false, report(i));
        },
        false);
    if (bar)
        bar->finish();
    rethrow_first_error(jobs);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (std::size_t i = 0; i < jobs.size(); ++i)
        require_finite(jobs[i].value,
                       i == 0 ? "grains gain (on state)" : "grains gain (off state)");
    MeasureResult r;
    nlohmann::json& summary = r.summary;
    summary["version"] = GRAINS_VERSION;
    summary["scene_source"] = in.text.source;
    summary["scene"] = toml_to_json(on.resolved);
    summary["on"] = jobs[0].value;
    if (jobs.size() > 1) {
        summary["off"] = jobs[1].value;
        const GainRatio q = gain_ratio(jobs[0].value, jobs[1].value, on.drive.omega);
        summary["gain_ratio"] = q.ratio;
        summary["gain_ratio_error"] = q.error;
        summary["gain_ratio_determined"] = ratio_determined(on, q);
    }
    summary["wall_seconds"] = wall;
    if (on.gain.record) {
        for (std::size_t i = 0; i < scenes.size(); ++i) {
            CsvTable t{i == 0 ? "fourier_on.csv" : "fourier_off.csv", "omega,F1,F3", {}};
            const FourierSpectrum f1 = fourier_spectrum(data[i].u1, data[i].delta);
            const FourierSpectrum f3 = fourier_spectrum(data[i].u3, data[i].delta);
            // As amplitudes, 2 |F| / M: a sine of amplitude A on a bin reads A (sigma), whatever
            // the window's M samples (the raw sum grows with M; G is the same either way).
            const double to_amplitude = 2.0 / static_cast<double>(data[i].u1.size());
            for (std::size_t l = 0; l < f1.f.size(); ++l)
                t.rows.push_back({f1.omega[l], to_amplitude * std::abs(f1.f[l]),
                                  to_amplitude * std::abs(f3.f[l])});
            r.tables.push_back(std::move(t));
        }
    }
    return r;
}

void report_gain(const MeasureInput& in, const MeasureResult& r) {
    const Scene& on = in.scene;
    const nlohmann::json& s = r.summary;
    const bool linear = on.gain.method == "linear";
    char run[64] = "linear response of the relaxed packing (no MD)";
    if (!linear)
        std::snprintf(run, sizeof run, "md, T = %g periods", on.gain.periods);
    std::printf("gain at omega0 = %g, A0 = %g, b = %g, %s (port 3 = grain %d, port 1 = grain %d)\n",
                on.drive.omega, on.drive.amplitude, on.dynamics.damping, run,
                s["on"]["ports"]["input"].get<int>(), s["on"]["ports"]["output"].get<int>());
    std::printf("units: p eps/sigma^2; A0, |u1|, |u3|, A0* sigma; omega0 1 / time; b mass / time "
                "(time = sqrt(m sigma^2 / eps)); G is |u1| / |u3|\n");
    // A gain whose error is not below it was not measured, whatever its digits say (a drive the
    // damping swallows before the output, a window too short for a tiny output).
    const auto undetermined = [&](const char* state, const nlohmann::json& g) {
        if (reads_determined(g))
            return;
        std::fprintf(stderr,
                     "grains: warning: the %s state's gain error (%.2g) is not below its value "
                     "(%.5g): that G is not determined (its output is below what the window "
                     "resolves; a longer gain.periods or a weaker damping may resolve it)\n",
                     state, g["error_estimate"].get<double>(), g["gain"].get<double>());
    };
    if (s.contains("off") && on.gain.p_off == on.pressure.target)
        std::fprintf(stderr,
                     "grains: warning: gain.p_off = %s is the on state's pressure.target: the two "
                     "states are one packing, and their ratio is 1 by construction\n",
                     number_text(on.gain.p_off).c_str());
    if (const double z = s["on"].value("damping_ratio_at_omega0", 0.0); z > 1.0)
        std::fprintf(stderr,
                     "grains: note: b = %g overdamps every grain at omega0 (b / (2 m omega0) = "
                     "%.3g for the heaviest): the drive dies out near the input, so G is tiny "
                     "by the physics, not by a fault\n",
                     on.dynamics.damping, z);
    print_gain_row(s.contains("off") ? "on" : "", s["on"], linear);
    undetermined("on", s["on"]);
    if (s.contains("off")) {
        print_gain_row("off", s["off"], linear);
        undetermined("off", s["off"]);
        const double ratio = s["gain_ratio"];
        if (linear)
            std::printf("on/off gain ratio %.5g (log10 %.2f)\n", ratio, std::log10(ratio));
        else
            std::printf("on/off gain ratio %.5g +- %.2g (log10 %.2f)%s\n", ratio,
                        s["gain_ratio_error"].get<double>(), std::log10(ratio),
                        reads_determined(s, true) ? "" : ", not determined");
        // An error as large as the value: no ratio was measured (a drive above A0*, where
        // contacts open, or a state that barely moves), whatever the number says.
        if (!reads_determined(s, true))
            std::fprintf(stderr,
                         "grains: warning: the on/off ratio's error (%.2g) is not below its value "
                         "(%.5g): the ratio is not determined; each state's A0* (the amplitude "
                         "above which contacts open) is on its line\n",
                         s["gain_ratio_error"].get<double>(), ratio);
    }
    std::printf("total %.2f s on %d thread(s)\n", s["wall_seconds"].get<double>(), in.threads);
}

} // namespace

MeasurementEntry gain_measurement() {
    MeasurementEntry m;
    m.name = "gain";
    m.help = "gain G(omega0) = |F1|/|F3| (and on/off ratio with gain.p_off)";
    m.options = {{"--method", "md (default) or linear", "gain.method", {"md", "linear"}}};
    m.check = Measurement::gain;
    m.run = run_gain;
    m.report = report_gain;
    m.reads = device_keys();
    m.reads.insert(m.reads.end(), {"drive.", "gain.", "knobs.n", "knobs.count"});
    SweepTable& s = m.sweep;
    // The on state's columns, then with gain.p_off the off state's and the ratio's.
    auto off = [](const Scene& sc) { return sc.gain.p_off > 0.0; };
    // Linear response has no error of its own (exact for the linearised model): its error
    // columns stay in sweep.csv (0) but are not printed, and its gains name no error column, so
    // nothing prints "+- 0". MD keeps both.
    auto md = [](const Scene& sc) { return sc.gain.method != "linear"; };
    auto linear = [](const Scene& sc) { return sc.gain.method == "linear"; };
    auto off_md = [off, md](const Scene& sc) { return off(sc) && md(sc); };
    auto off_linear = [off, linear](const Scene& sc) { return off(sc) && linear(sc); };
    auto off_number = [](const char* key) {
        return [key](const nlohmann::json& r) {
            return r.contains("off") ? r["off"][key].get<double>() : NAN;
        };
    };
    auto flag = [](const nlohmann::json& r) {
        return r.value("contacts_changed", false) ? 1.0 : 0.0;
    };
    auto ratio_of = [](const nlohmann::json& r) {
        return r.value("gain_ratio", static_cast<double>(NAN));
    };
    auto ratio_error_of = [](const nlohmann::json& r) {
        return r.value("gain_ratio_error", static_cast<double>(NAN));
    };
    // 1 where the gain's error is below it (always under linear response), 0 where not.
    auto determined = [](bool ratio) {
        return [ratio](const nlohmann::json& r) { return reads_determined(r, ratio) ? 1.0 : 0.0; };
    };
    s.columns = {
        {"pressure", json_number("pressure"), "pressure", "%-10.4g", "", {}},
        {"gain", json_number("gain"), "gain", "%-13.6g", "error_estimate", md},
        {"gain", json_number("gain"), "gain", "%-13.6g", "", linear},
        {"error_estimate", json_number("error_estimate"), "gain +-", "%-10.2g", "", md},
        {"error_estimate", json_number("error_estimate"), "", "", "", linear},
        {"gain_linear", json_number("gain_linear"), "linear", "%-13.6g", "", {}},
        {"a0_break", json_number("a0_break_linear"), "A0*", "%-10.3g", "", {}},
        {"run_contacts_changed", flag, "", "", "", {}},
        {"determined", determined(false), "", "", "", {}},
        {"off_pressure", off_number("pressure"), "off p", "%-10.4g", "", off},
        {"off_gain", off_number("gain"), "off gain", "%-13.6g", "off_error_estimate", off_md},
        {"off_gain", off_number("gain"), "off gain", "%-13.6g", "", off_linear},
        {"off_error_estimate", off_number("error_estimate"), "off +-", "%-10.2g", "", off_md},
        {"off_error_estimate", off_number("error_estimate"), "", "", "", off_linear},
        {"off_gain_linear", off_number("gain_linear"), "", "", "", off},
        {"off_run_contacts_changed",
         [flag](const nlohmann::json& r) { return r.contains("off") ? flag(r["off"]) : NAN; }, "",
         "", "", off},
        {"gain_ratio", ratio_of, "ratio", "%-13.6g", "gain_ratio_error", off_md},
        {"gain_ratio", ratio_of, "ratio", "%-13.6g", "", off_linear},
        {"gain_ratio_error", ratio_error_of, "ratio +-", "%-10.2g", "", off_md},
        {"gain_ratio_error", ratio_error_of, "", "", "", off_linear},
        {"off_determined",
         [determined](const nlohmann::json& r) {
             return r.contains("off") ? determined(false)(r["off"]) : NAN;
         },
         "", "", "", off},
        {"ratio_determined", determined(true), "", "", "", off},
        {"wall_seconds", json_number("wall_seconds"), "wall s", "%.2f", "", {}}};
    s.network = true;
    s.note = [](const nlohmann::json& r) {
        const bool on = r.value("contacts_changed", false);
        const bool off = r.contains("off") && r["off"].value("contacts_changed", false);
        std::string note = on || off ? off && !on ? "  contacts changed in the off state's run"
                                                  : "  contacts changed in the run"
                                     : "";
        // What is not measured is said on its row, as `grains gain` warns of it.
        std::vector<std::string> unknown;
        if (!reads_determined(r))
            unknown.push_back(r.contains("off") ? "on G" : "G");
        if (r.contains("off") && !reads_determined(r["off"]))
            unknown.push_back("off G");
        if (!reads_determined(r, true))
            unknown.push_back("ratio");
        for (std::size_t i = 0; i < unknown.size(); ++i)
            note += (i == 0 ? "  " : i + 1 == unknown.size() ? " and " : ", ") + unknown[i];
        if (!unknown.empty())
            note += " not determined (error >= value)";
        return note;
    };
    s.plot = "gain_sweep";
    // The on state and, where the point's scene sets gain.p_off, the off state (the same
    // off_state_scene as `grains gain`: the point's overrides, then pressure.target = p_off) and
    // the ratio, as `grains gain` computes them.
    s.point = [](const MeasureInput& in) {
        const auto t0 = std::chrono::steady_clock::now();
        nlohmann::json j;
        {
            PreparedScene p = prepare_scene(in.scene, in.threads);
            j["contact_network"] = contact_network(p.sim->state().snapshot());
            const nlohmann::json g = measure_gain(in.scene, p);
            j.update(g);
        }
        if (in.scene.gain.p_off > 0.0) {
            const Scene off_scene = off_state_scene(in.text, in.sets, in.scene);
            as_off_state([&] { check_measurement(off_scene, Measurement::gain); });
            // Over pressure.target every point's off state is the same scene (its
            // pressure.target is p_off): the sweep measures it once, not once per point.
            const auto measure_off = [&] {
                PreparedScene p =
                    as_off_state([&] { return prepare_scene(off_scene, in.threads); });
                return measure_gain(off_scene, p);
            };
            std::ostringstream key;
            key << off_scene.resolved;
            j["off"] = in.shared ? in.shared->get(key.str(), measure_off) : measure_off();
            const GainRatio q = gain_ratio(j, j["off"], in.scene.drive.omega);
            j["gain_ratio"] = q.ratio;
            j["gain_ratio_error"] = q.error;
            j["gain_ratio_determined"] = ratio_determined(in.scene, q);
        }
        // The row's wall time is the point's, both states (it was the on state's alone: half
        // of a point with an off state); the on state's own stays beside it.
        j["on_wall_seconds"] = j["wall_seconds"];
        j["wall_seconds"] =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return j;
    };
    s.summary_fields = [](const Scene& base) {
        return nlohmann::json{{"scene_source", base.source}, {"method", base.gain.method}};
    };
    // Over pressure without an off state: G of the highest pressure swept over G of each lower
    // one, against (p_on - p) / p_on, printed (the ratio of a device with gain.p_off is in its
    // rows).
    s.finish = [](const std::string& over, const std::vector<nlohmann::json>& pts) {
        // Points whose G or ratio was not measured, on stderr too: a note at a row's end is
        // easy to miss, and `grains gain` warns of each.
        std::string at;
        std::size_t n = 0;
        for (const nlohmann::json& r : pts)
            if (!reads_determined(r) || (r.contains("off") && !reads_determined(r["off"])) ||
                !reads_determined(r, true)) {
                at += (n++ == 0 ? "" : ", ") + number_text(r.value("value", std::nan("")));
            }
        if (n > 0 && partition::is_root())
            std::fprintf(stderr,
                         "grains: warning: %zu of %zu points have a G or ratio whose error is not "
                         "below it (not determined) at %s = %s: their rows say which, and the "
                         "plot draws them faded\n",
                         n, pts.size(), over.c_str(), at.c_str());
        if (over != "pressure.target" || pts.empty() || pts.front().contains("off"))
            return;
        std::size_t on = 0;
        for (std::size_t i = 0; i < pts.size(); ++i)
            if (pts[i]["pressure"].get<double>() > pts[on]["pressure"].get<double>())
                on = i;
        const double g_on = pts[on]["gain"], e_on = pts[on]["error_estimate"],
                     p_on = pts[on]["pressure"];
        // Linear response: the ratios are exact for the linearised model, printed without one.
        const bool exact = pts[on].value("method", "md") == "linear";
        std::printf(
            "on/off ratio with p_on = %.4g (G_on = %.5g%s):\n  (p_on - p_off)/p_on   ratio\n", p_on,
            g_on, exact ? ", linear response: exact, no error" : "");
        bool above_one = false, below = false;
        for (const nlohmann::json& r : pts) {
            const double g = r["gain"], p = r["pressure"];
            const double ratio = g_on / g;
            const double err = ratio * (e_on / g_on + r["error_estimate"].get<double>() / g);
            if (p < p_on) {
                above_one = above_one || ratio > 1.0;
                below = true;
            }
            if (p < p_on && exact)
                std::printf("  %-21.4g %.5g\n", (p_on - p) / p_on, ratio);
            else if (p < p_on)
                std::printf("  %-21.4g %.5g +- %.2g\n", (p_on - p) / p_on, ratio, err);
        }
        // The paper's convention (p_on the highest pressure) can make p_on no on state at all.
        if (below && !above_one)
            std::printf("  (below 1 everywhere: every lower pressure transmits more at this "
                        "drive, so p_on = %.4g is no on state here)\n",
                        p_on);
    };
    return m;
}

} // namespace grains
