// grains convergence: error of the gain against run time (paper Appendix A):
// G vs the window T (gain.periods), the sampling interval Delta (gain.sample_every) and the time
// step (dynamics.steps_per_period), each point with its wall time; the reference is the linear
// response of the same packing (exact for an infinite window and dt -> 0).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "cli/commands.hpp"
#include "io/checks.hpp"
#include "io/output.hpp"
#include "io/part_checkpoint.hpp"
#include "io/scene_file.hpp"
#include "measurements/measurements.hpp"
#include "measurements/sweep.hpp"
#include "parallel/partition.hpp"
#include "protocols/number_text.hpp"
#include "protocols/progress_shown.hpp"

namespace grains {

int cmd_convergence(const CommonOptions& o) {
    check_output(o);
    const SceneText t = read_scene_text(o);
    const Scene base = parse_scene(t.text, t.source, o.sets);
    check_measurement(base, Measurement::gain);
    struct Axis {
        const char* key;
        const char* label;
        std::vector<double> values;
    };
    const std::vector<Axis> axes = {
        {"gain.periods", "omega0 T / 2 pi", {1e2, 3e2, 1e3, 3e3, 1e4, 3e4, 5.9e4}},
        {"gain.sample_every", "steps per sample", {1, 2, 4, 8, 16}},
        {"dynamics.steps_per_period", "steps per period", {32, 64, 128, 256, 512}}};
    const MeasurementEntry& gain = find_measurement("gain");
    SharedResults shared; // an off state that several points share (the defaults' scene)
    auto measure = [&](const Scene& sc, const std::vector<std::string>& sets) {
        check_measurement(sc, Measurement::gain);
        MeasureInput in{sc, t, sets, 1, false};
        in.shared = &shared;
        return gain.sweep.point(in);
    };
    nlohmann::json summary = {{"version", GRAINS_VERSION}, {"scene", toml_to_json(base.resolved)}};
    std::vector<std::vector<double>> rows;
    std::vector<SweepPoint> all_points;
    // Every point is kept as it finishes (convergence_checkpoint.json); --resume runs the rest.
    std::vector<std::size_t> first{0};
    for (const Axis& ax : axes)
        first.push_back(first.back() + ax.values.size());
    KeptParts kept(o.out, o.resume, "convergence_checkpoint.json", "point",
                   part_fingerprint(base, {{"convergence", 1}}), first.back());
    kept.say_resumed("convergence");
    kept.arm("convergence", KeptParts::listed({{"version", GRAINS_VERSION},
                                               {"checkpoint", "convergence_checkpoint.json"}},
                                              "points"));
    // Steps per period is a floor: below what the scene's stable time step needs, a point runs
    // at that need. Said before the run (from the lattice as built) and marked in the table
    // from what each point ran (its relaxed packing may need a little more).
    const Axis& steps_axis = axes[2];
    if (base.dynamics.dt > 0.0 && partition::is_root())
        std::fprintf(stderr,
                     "convergence: dynamics.dt = %s is set, so %s changes nothing: each of its "
                     "rows shows the steps per period that dt gives (capped = 1 where they "
                     "differ from the value asked)\n",
                     number_text(base.dynamics.dt).c_str(), steps_axis.key);
    for (const double v : steps_axis.values) {
        if (base.dynamics.dt > 0.0)
            break;
        try {
            std::vector<std::string> sets = o.sets;
            sets.push_back(std::string(steps_axis.key) + "=" + std::to_string(std::lround(v)));
            const Scene sc = parse_scene(t.text, t.source, sets);
            const double planned = 2.0 * M_PI / sc.drive.omega / planned_time_step(sc);
            if (std::lround(planned) > std::lround(v) && partition::is_root())
                std::fprintf(stderr,
                             "convergence: %s = %ld is below the %ld steps per period this "
                             "scene's stable time step needs: that point runs at the stable "
                             "step, and its row shows the steps it ran (capped = 1)\n",
                             steps_axis.key, std::lround(v), std::lround(planned));
        } catch (const std::exception&) {
            // The point itself reports what is wrong with its scene.
        }
    }
    const auto t0 = std::chrono::steady_clock::now();
    // Each row changes one parameter; the other two stay at the scene's (with its --set): said
    // above the table and kept in the summary, so a --set gain.periods=1000 is seen in every row.
    {
        const double spp = base.dynamics.dt > 0.0
                               ? 2.0 * M_PI / base.drive.omega / base.dynamics.dt
                               : 2.0 * M_PI / base.drive.omega / planned_time_step(base);
        const double delta = static_cast<double>(base.gain.sample_every) / spp;
        summary["base"] = {{"gain.periods", base.gain.periods},
                           {"omega0 Delta / 2 pi", delta},
                           {"dynamics.steps_per_period", spp}};
        std::printf("each row changes one parameter; the others stay at omega0 T / 2 pi = %s "
                    "periods, omega0 Delta / 2 pi = %.3g, %.4g steps per period\n",
                    number_text(base.gain.periods).c_str(), delta, spp);
        std::printf("units: gain, rel. error (|G - G_lin| / G_lin) and own estimate (grains' "
                    "error_estimate / G) are pure numbers; wall s: seconds\n");
    }
    std::printf("%-26s %-10s %-14s %-12s %-12s %s\n", "parameter", "value", "gain", "rel. error",
                "own estimate", "wall s");
    for (std::size_t a = 0; a < axes.size(); ++a) {
        SweepParts parts;
        parts.done = [&, a](std::size_t i) { return kept.finished(first[a] + i); };
        for (std::size_t i = 0; i < axes[a].values.size(); ++i)
            parts.restored += kept.finished(first[a] + i) ? 1 : 0;
        parts.finished = [&, a](std::size_t i, const nlohmann::json& r) {
            kept.save(first[a] + i, r);
            if (partition::is_root() && progress_shown())
                std::fprintf(stderr, "convergence: point %zu of %zu finished: %s = %g\n",
                             first[a] + i + 1, first.back(), axes[a].key, axes[a].values[i]);
        };
        const auto pts = run_sweep(t.text, t.source, o.sets, axes[a].key, axes[a].values, o.threads,
                                   measure, true, &parts);
        all_points.insert(all_points.end(), pts.begin(), pts.end());
        for (const SweepPoint& pt : pts) {
            const nlohmann::json& r = pt.result;
            if (r.contains("error")) {
                std::printf("%-26s %-10g error: %s\n", axes[a].key, pt.value,
                            r["error"].get<std::string>().c_str());
                continue;
            }
            const double g = r["gain"], ref = r["gain_linear"];
            const double err = std::abs(g - ref) / ref;
            const double own = r["error_estimate"].get<double>() / g;
            // Delta in the paper's terms: omega0 Delta / 2 pi; steps per period as run, so that
            // the table and the plot put a capped point where it ran.
            const double used = a == 2 ? r["steps_per_period"].get<double>() : pt.value;
            const bool capped = used != pt.value;
            const double shown = a == 1 ? r["omega0_delta_over_2pi"].get<double>() : used;
            rows.push_back({static_cast<double>(a), shown, g, err, own,
                            r["wall_seconds"].get<double>(), pt.value, capped ? 1.0 : 0.0});
            std::printf("%-26s %-10.4g %-14.7g %-12.3g %-12.3g %.2f%s\n",
                        a == 1 ? "omega0 Delta / 2 pi" : axes[a].key, shown, g, err, own,
                        r["wall_seconds"].get<double>(),
                        capped ? ("  (asked " + number_text(pt.value) + ": " +
                                  (base.dynamics.dt > 0.0 ? "dynamics.dt sets the step"
                                                          : "below the stable minimum") +
                                  ", capped)")
                                     .c_str()
                               : "");
            if (capped && partition::is_root())
                std::fprintf(stderr, "convergence: %s = %s ran at %s steps per period (capped)\n",
                             axes[a].key, number_text(pt.value).c_str(), number_text(used).c_str());
            nlohmann::json e = r;
            e["axis"] = axes[a].key;
            e["axis_label"] = axes[a].label;
            e["requested"] = pt.value;
            e["value_used"] = used;
            e["capped"] = capped;
            e["relative_error_vs_linear"] = err;
            summary["points"].push_back(e);
        }
    }
    kept.disarm();
    summary["wall_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary["axes"] = {"gain.periods", "omega0 Delta / 2 pi", "dynamics.steps_per_period"};
    if (!o.out.empty()) {
        open_out_dir(o.out);
        if (partition::is_root())
            kept.keep_files();
        write_csv(o.out + "/convergence.csv",
                  "axis,value,gain,rel_error_vs_linear,own_error_estimate,wall_seconds,"
                  "requested,capped",
                  rows);
        write_summary(o.out, summary);
        plot("convergence", o.out);
    }
    require_all_points(all_points, "convergence point");
    return 0;
}

} // namespace grains
