#include <chrono>
#include <cstdio>

#include "commands.hpp"
#include "measure.hpp"
#include "output.hpp"
#include "sweep.hpp"

namespace grains {

int cmd_sweep(const CommonOptions& o, const SweepOptions& w) {
    return sweep_spectra(o, w, nlohmann::json::object());
}

int sweep_spectra(const CommonOptions& o, const SweepOptions& w, const nlohmann::json& extra) {
    const SceneText t = read_scene_text(o);
    parse_scene(t.text, t.source, o.sets); // the base scene must be valid on its own
    const std::vector<double> values = parse_values(w.values);
    if (w.measure != "spectrum")
        throw SceneError("--measure '" + w.measure + "' is not one of: spectrum");
    auto measure = [&](const Scene& sc) {
        PreparedScene p = prepare_scene(sc, 1);
        SpectrumData d;
        nlohmann::json j = measure_spectrum(sc, p, &d);
        j.erase("scene");
        j["omega"] = d.omega;
        return j;
    };
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<SweepPoint> pts =
        run_sweep(t.text, t.source, o.sets, w.over, values, o.threads, measure);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json summary;
    summary["version"] = GRAINS_VERSION;
    summary["over"] = w.over;
    summary["measure"] = w.measure;
    summary["wall_seconds"] = wall;
    summary["scene_source"] = t.source;
    summary["sets"] = o.sets;
    summary.update(extra);
    std::vector<std::vector<double>> rows, all;
    std::printf("%-14s %-12s %-10s %-10s %-10s %-10s\n", w.over.c_str(), "pressure", "omega_max",
                "gap", "gap_low", "gap_high");
    for (const SweepPoint& pt : pts) {
        nlohmann::json r = pt.result;
        r["value"] = pt.value;
        if (r.contains("error")) {
            std::printf("%-14.6g error: %s\n", pt.value, r["error"].get<std::string>().c_str());
        } else {
            const std::vector<double> om = r["omega"].get<std::vector<double>>();
            for (std::size_t k = 0; k < om.size(); ++k)
                all.push_back({pt.value, static_cast<double>(k + 1), om[k]});
            const double gw = r.value("gap_width", 0.0);
            rows.push_back({pt.value, r["pressure"].get<double>(), om.back(), gw,
                            r.value("gap_low", 0.0), r.value("gap_high", 0.0),
                            r.value("target_in_gap", false) ? 1.0 : 0.0});
            std::printf("%-14.6g %-12.6g %-10.5g %-10.5g %-10.5g %-10.5g\n", pt.value,
                        r["pressure"].get<double>(), om.back(), gw, r.value("gap_low", 0.0),
                        r.value("gap_high", 0.0));
            r.erase("omega");
        }
        summary["points"].push_back(r);
    }
    std::printf("sweep: %zu points in %.3f s on %d thread(s)\n", pts.size(), wall, o.threads);
    if (!o.out.empty()) {
        make_out_dir(o.out);
        write_csv(o.out + "/sweep.csv",
                  "value,pressure,omega_max,gap_width,gap_low,gap_high,target_in_gap", rows);
        write_csv(o.out + "/spectra.csv", "value,k,omega", all);
        write_json(o.out + "/summary.json", summary);
        plot("sweep", o.out);
    }
    return 0;
}

} // namespace grains
