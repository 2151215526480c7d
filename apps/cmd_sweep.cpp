#include <chrono>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "checks.hpp"
#include "commands.hpp"
#include "measure.hpp"
#include "output.hpp"
#include "sweep.hpp"

namespace grains {

namespace {

struct CsvTable {
    std::string name, header;
    std::vector<std::vector<double>> rows;
};

// The end of every sweep: the closing line, then sweep.csv (and `more` tables), summary.json
// and the figure. A sweep with failed points writes the others, then exits non-zero naming the
// failed ones.
int finish_sweep(const CommonOptions& o, const SweepOptions& w, const std::vector<SweepPoint>& pts,
                 double wall, const char* header, const std::vector<std::vector<double>>& rows,
                 const nlohmann::json& summary, const char* plot_kind,
                 const std::vector<CsvTable>& more = {}) {
    std::printf("sweep: %zu points in %.2f s on %d thread(s)\n", pts.size(), wall, o.threads);
    if (!o.out.empty() && !rows.empty()) {
        open_out_dir(o.out);
        write_csv(o.out + "/sweep.csv", header, rows);
        for (const CsvTable& t : more)
            write_csv(o.out + "/" + t.name, t.header, t.rows);
        write_json(o.out + "/summary.json", summary);
        plot(plot_kind, o.out);
    }
    require_all_points(pts, w.over);
    return 0;
}

} // namespace

int cmd_sweep(const CommonOptions& o, const SweepOptions& w) {
    check_output(o);
    if (w.measure == "switch")
        return sweep_switch(o, w, nlohmann::json::object());
    if (w.measure == "gain")
        return sweep_gains(o, w, nlohmann::json::object());
    return sweep_spectra(o, w, nlohmann::json::object());
}

// Switching times against one parameter (paper Fig. AllPart_dGdt inset: t_s vs b).
int sweep_switch(const CommonOptions& o, const SweepOptions& w, const nlohmann::json& extra) {
    const SceneText t = read_scene_text(o);
    check_measurement(parse_scene(t.text, t.source, o.sets), Measurement::switching);
    const std::vector<double> values = parse_values(w.values);
    const auto t0 = std::chrono::steady_clock::now();
    auto measure = [&](const Scene& sc) {
        std::vector<std::string> sets = o.sets; // the point's scene: base sets plus its value
        std::ostringstream kv;
        kv.precision(17);
        kv << w.over << "=" << sc.resolved.at_path(w.over).value_or(0.0);
        sets.push_back(kv.str());
        std::vector<std::vector<double>> rows;
        nlohmann::json j = switch_experiment(t, sets, 1, rows, false);
        j.erase("scene");
        return j;
    };
    const auto pts = run_sweep(t.text, t.source, o.sets, w.over, values, o.threads, measure);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json summary = {{"version", GRAINS_VERSION},
                              {"over", w.over},
                              {"measure", "switch"},
                              {"wall_seconds", wall},
                              {"sets", o.sets}};
    summary.update(extra);
    std::vector<std::vector<double>> rows;
    std::printf("%-14s %-12s %-12s %-10s %-10s %s\n", w.over.c_str(), "F1_on", "F1_off", "t_s1",
                "t_s2", "wall s");
    for (const SweepPoint& pt : pts) {
        const nlohmann::json& r = pt.result;
        if (r.contains("error")) {
            std::printf("%-14.6g error: %s\n", pt.value, r["error"].get<std::string>().c_str());
            continue;
        }
        rows.push_back({pt.value, r["F1_on"], r["F1_off"], r["t_s1_periods"], r["t_s2_periods"],
                        r["wall_seconds"]});
        std::printf("%-14.6g %-12.4g %-12.4g %-10.4g %-10.4g %.2f\n", pt.value,
                    r["F1_on"].get<double>(), r["F1_off"].get<double>(),
                    r["t_s1_periods"].get<double>(), r["t_s2_periods"].get<double>(),
                    r["wall_seconds"].get<double>());
        summary["points"].push_back(r);
    }
    return finish_sweep(o, w, pts, wall,
                        "value,F1_on,F1_off,t_s1_periods,t_s2_periods,wall_seconds", rows, summary,
                        "switch_sweep");
}

int sweep_gains(const CommonOptions& o, const SweepOptions& w, const nlohmann::json& extra) {
    const SceneText t = read_scene_text(o);
    const Scene base = parse_scene(t.text, t.source, o.sets);
    check_measurement(base, Measurement::gain);
    const std::vector<double> values = parse_values(w.values);
    auto measure = [&](const Scene& sc) {
        check_measurement(sc, Measurement::gain);
        PreparedScene p = prepare_scene(sc, 1);
        return measure_gain(sc, p);
    };
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<SweepPoint> pts =
        run_sweep(t.text, t.source, o.sets, w.over, values, o.threads, measure);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json summary = {{"version", GRAINS_VERSION}, {"over", w.over},
                              {"measure", "gain"},         {"wall_seconds", wall},
                              {"scene_source", t.source},  {"sets", o.sets},
                              {"method", base.gain.method}};
    summary.update(extra);
    std::vector<std::vector<double>> rows;
    std::printf("%-14s %-10s %-13s %-10s %-13s %-10s %s\n", w.over.c_str(), "pressure", "gain",
                "error", "linear", "A0*", "wall s");
    for (const SweepPoint& pt : pts) {
        nlohmann::json r = pt.result;
        r["value"] = pt.value;
        if (r.contains("error")) {
            std::printf("%-14.6g error: %s\n", pt.value, r["error"].get<std::string>().c_str());
        } else {
            rows.push_back({pt.value, r["pressure"].get<double>(), r["gain"].get<double>(),
                            r["error_estimate"].get<double>(), r["gain_linear"].get<double>(),
                            r["a0_break_linear"].get<double>(),
                            r.value("contacts_changed", false) ? 1.0 : 0.0,
                            r["wall_seconds"].get<double>()});
            std::printf("%-14.6g %-10.4g %-13.6g %-10.2g %-13.6g %-10.3g %.2f%s\n", pt.value,
                        r["pressure"].get<double>(), r["gain"].get<double>(),
                        r["error_estimate"].get<double>(), r["gain_linear"].get<double>(),
                        r["a0_break_linear"].get<double>(), r["wall_seconds"].get<double>(),
                        r.value("contacts_changed", false) ? "  contacts changed" : "");
        }
        summary["points"].push_back(r);
    }
    // Over pressure: the on/off ratio against the highest pressure swept as p_on, with its error.
    if (w.over == "pressure.target" && !rows.empty()) {
        std::size_t on = 0;
        for (std::size_t i = 0; i < rows.size(); ++i)
            if (rows[i][1] > rows[on][1])
                on = i;
        std::printf("on/off ratio with p_on = %.4g (G_on = %.5g):\n  (p_on - p_off)/p_on   ratio\n",
                    rows[on][1], rows[on][2]);
        const double g_on = rows[on][2], e_on = rows[on][3], p_on = rows[on][1];
        for (auto& r : rows) {
            const double ratio = g_on / r[2];
            const double err = ratio * (e_on / g_on + r[3] / r[2]);
            const double dp = (p_on - r[1]) / p_on;
            r.insert(r.end(), {dp, ratio, err});
            if (r[1] < p_on)
                std::printf("  %-21.4g %.5g +- %.2g\n", dp, ratio, err);
        }
    } else {
        for (auto& r : rows)
            r.insert(r.end(), {0.0, 0.0, 0.0});
    }
    return finish_sweep(o, w, pts, wall,
                        "value,pressure,gain,error_estimate,gain_linear,a0_break,contacts_changed,"
                        "wall_seconds,dp_over_pon,ratio_to_pon,ratio_error",
                        rows, summary, "gain_sweep");
}

int sweep_spectra(const CommonOptions& o, const SweepOptions& w, const nlohmann::json& extra) {
    const SceneText t = read_scene_text(o);
    parse_scene(t.text, t.source, o.sets); // the base scene must be valid on its own
    const std::vector<double> values = parse_values(w.values);
    auto measure = [&](const Scene& sc) {
        PreparedScene p = prepare_scene(sc, 1);
        SpectrumData d;
        nlohmann::json j = measure_spectrum(sc, p, &d);
        if (d.omega.empty())
            throw std::runtime_error("the spectrum has no modes");
        j.erase("scene");
        j["omega"] = d.omega;
        return j;
    };
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<SweepPoint> pts =
        run_sweep(t.text, t.source, o.sets, w.over, values, o.threads, measure);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
                            r.value("target_in_gap", false) ? 1.0 : 0.0,
                            r["n_contacts"].get<double>(), r.value("control_grain_contacts", -1.0),
                            r.value("pressure_before_control", r["pressure"].get<double>())});
            std::printf("%-14.6g %-12.6g %-10.5g %-10.5g %-10.5g %-10.5g\n", pt.value,
                        r["pressure"].get<double>(), om.back(), gw, r.value("gap_low", 0.0),
                        r.value("gap_high", 0.0));
            r.erase("omega");
        }
        summary["points"].push_back(r);
    }
    return finish_sweep(o, w, pts, wall,
                        "value,pressure,omega_max,gap_width,gap_low,gap_high,target_in_gap,"
                        "n_contacts,control_grain_contacts,pressure_before_control",
                        rows, summary, "sweep", {{"spectra.csv", "value,k,omega", all}});
}

} // namespace grains
