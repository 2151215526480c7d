// The single commands of the registry's measurements (grains spectrum, gain, switch, vacf,
// crystallize: every entry with a help line): one scene, one run, the report on stdout,
// summary.json and the measurement's CSVs and plot.
#include "cli/commands.hpp"
#include "io/checks.hpp"
#include "io/output.hpp"
#include "io/scene_file.hpp"
#include "measurements/measurements.hpp"

namespace grains {

int run_measurement(const CommonOptions& o, const std::string& name, const nlohmann::json& extra) {
    const MeasurementEntry& m = find_measurement(name);
    check_output(o);
    const SceneText t = read_scene_text(o);
    const Scene sc = parse_scene(t.text, t.source, o.sets);
    if (m.check)
        check_measurement(sc, *m.check);
    MeasureInput in{sc, t, o.sets, o.threads, true};
    in.ranks_per_ic = o.ranks_per_ic;
    in.checkpoint_dir = o.checkpoint_dir;
    in.resume = o.resume;
    MeasureResult r = m.run(in);
    r.summary.update(extra);
    require_finite(r.summary, "grains " + name);
    if (m.report)
        m.report(in, r);
    if (!o.out.empty()) {
        open_out_dir(o.out);
        for (const CsvTable& c : r.tables)
            write_csv(o.out + "/" + c.name, c.header, c.rows);
        write_summary(o.out, r.summary);
        if (!m.plot.empty())
            plot(m.plot, o.out);
    }
    return 0;
}

} // namespace grains
