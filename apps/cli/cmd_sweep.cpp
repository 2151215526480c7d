// grains sweep --measure NAME: one registered measurement over one scene key, the points in
// parallel; the table, sweep.csv and the plot are the measurement's (measurements.hpp).
#include <chrono>
#include <cstdio>

#include "cli/commands.hpp"
#include "io/checks.hpp"
#include "io/output.hpp"
#include "io/scene_file.hpp"
#include "measurements/measurements.hpp"
#include "measurements/sweep.hpp"

namespace grains {

int cmd_sweep(const CommonOptions& o, const SweepOptions& w) {
    check_output(o);
    return run_measurement_sweep(o, w, nlohmann::json::object());
}

int run_measurement_sweep(const CommonOptions& o, const SweepOptions& w,
                          const nlohmann::json& extra) {
    const MeasurementEntry& m = find_measurement(w.measure);
    const SweepTable& table = m.sweep;
    const SceneText t = read_scene_text(o);
    const Scene base = parse_scene(t.text, t.source, o.sets); // valid on its own
    if (m.check)
        check_measurement(base, *m.check);
    const std::vector<double> values = parse_values(w.values);
    auto point = [&](const Scene& sc, const std::vector<std::string>& sets) {
        if (m.check)
            check_measurement(sc, *m.check);
        return table.point(MeasureInput{sc, t, sets, 1, false});
    };
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<SweepPoint> pts =
        run_sweep(t.text, t.source, o.sets, w.over, values, o.threads, point);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json summary = {{"version", GRAINS_VERSION},
                              {"over", w.over},
                              {"measure", w.measure},
                              {"wall_seconds", wall},
                              {"sets", o.sets}};
    summary.update(table.summary_fields(base));
    summary.update(extra);
    SweepOutput out{{}, table.more};
    table.print_header(w.over);
    for (const SweepPoint& pt : pts) {
        if (pt.result.contains("error")) {
            std::printf("%-14.6g error: %s\n", pt.value,
                        pt.result["error"].get<std::string>().c_str());
            nlohmann::json r = pt.result;
            r["value"] = pt.value;
            summary["points"].push_back(r);
            continue;
        }
        summary["points"].push_back(table.add_point(pt.value, pt.result, out));
    }
    if (table.finish)
        table.finish(w.over, out);
    // The closing line, then sweep.csv (and the further tables), summary.json and the figure.
    // A sweep with failed points writes the others, then exits non-zero naming the failed ones.
    std::printf("sweep: %zu points in %.2f s on %d thread(s)\n", pts.size(), wall, o.threads);
    if (!o.out.empty() && !out.rows.empty()) {
        open_out_dir(o.out);
        write_csv(o.out + "/sweep.csv", table.csv_header(), out.rows);
        for (const CsvTable& c : out.more)
            write_csv(o.out + "/" + c.name, c.header, c.rows);
        write_summary(o.out, summary);
        if (!table.plot.empty())
            plot(table.plot, o.out);
    }
    require_all_points(pts, w.over);
    return 0;
}

} // namespace grains
