// grains convergence: error of the gain against run time (paper Appendix A):
// G vs the window T (gain.periods), the sampling interval Delta (gain.sample_every) and the time
// step (dynamics.steps_per_period), each point with its wall time; the reference is the linear
// response of the same packing (exact for an infinite window and dt -> 0).
#include <chrono>
#include <cmath>
#include <cstdio>

#include "cli/commands.hpp"
#include "io/checks.hpp"
#include "io/output.hpp"
#include "io/scene_file.hpp"
#include "measurements/measurements.hpp"
#include "measurements/sweep.hpp"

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
    auto measure = [&](const Scene& sc, const std::vector<std::string>& sets) {
        check_measurement(sc, Measurement::gain);
        return gain.sweep.point(MeasureInput{sc, t, sets, 1, false});
    };
    nlohmann::json summary = {{"version", GRAINS_VERSION}, {"scene", toml_to_json(base.resolved)}};
    std::vector<std::vector<double>> rows;
    std::vector<SweepPoint> all_points;
    const auto t0 = std::chrono::steady_clock::now();
    std::printf("%-26s %-10s %-14s %-12s %-12s %s\n", "parameter", "value", "gain", "rel. error",
                "own estimate", "wall s");
    for (std::size_t a = 0; a < axes.size(); ++a) {
        const auto pts =
            run_sweep(t.text, t.source, o.sets, axes[a].key, axes[a].values, o.threads, measure);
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
            // Delta in the paper's terms: omega0 Delta / 2 pi.
            const double shown = a == 1 ? r["omega0_delta_over_2pi"].get<double>() : pt.value;
            rows.push_back(
                {static_cast<double>(a), shown, g, err, own, r["wall_seconds"].get<double>()});
            std::printf("%-26s %-10.4g %-14.7g %-12.3g %-12.3g %.2f\n",
                        a == 1 ? "omega0 Delta / 2 pi" : axes[a].key, shown, g, err, own,
                        r["wall_seconds"].get<double>());
            nlohmann::json e = r;
            e["axis"] = axes[a].key;
            e["axis_label"] = axes[a].label;
            e["relative_error_vs_linear"] = err;
            summary["points"].push_back(e);
        }
    }
    summary["wall_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary["axes"] = {"gain.periods", "omega0 Delta / 2 pi", "dynamics.steps_per_period"};
    if (!o.out.empty()) {
        open_out_dir(o.out);
        write_csv(o.out + "/convergence.csv",
                  "axis,value,gain,rel_error_vs_linear,own_error_estimate,wall_seconds", rows);
        write_summary(o.out, summary);
        plot("convergence", o.out);
    }
    require_all_points(all_points, "convergence point");
    return 0;
}

} // namespace grains
