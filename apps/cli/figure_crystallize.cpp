#include "cli/figure_crystallize.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "cli/figure_parts.hpp"
#include "ensemble_statistics.hpp"
#include "io/configuration_file.hpp"
#include "io/crystallize_records.hpp"
#include "io/output.hpp"

namespace grains {

namespace {

MeasureInput with_ranks(MeasureInput in, const CommonOptions& o) {
    in.ranks_per_ic = o.ranks_per_ic;
    return in;
}

constexpr int kBinsPerDecade = 4;

// N_kk/N of crystallize.csv rows (ic, time, T, N_kk/N) binned in log10 T: per bin, each initial
// condition's mean first, then the mean and standard error over the initial conditions.
void add_binned(const std::vector<std::vector<double>>& rows, double curve,
                std::vector<std::vector<double>>& out) {
    std::map<long, std::map<long, std::pair<double, long>>> bins; // bin -> ic -> (sum, count)
    std::map<long, std::pair<double, long>> tsum;
    for (const auto& r : rows) {
        if (!(r[2] > 0.0))
            continue;
        const long b = static_cast<long>(std::floor(std::log10(r[2]) * kBinsPerDecade));
        auto& cell = bins[b][static_cast<long>(r[0])];
        cell.first += r[3];
        ++cell.second;
        tsum[b].first += r[2];
        ++tsum[b].second;
    }
    for (const auto& [b, ics] : bins) {
        std::vector<double> v;
        for (const auto& [ic, c] : ics)
            v.push_back(c.first / static_cast<double>(c.second));
        const MeanError m = mean_and_stderr(v); // a bin one IC reaches: no error (nan)
        out.push_back({curve, (static_cast<double>(b) + 0.5) / kBinsPerDecade,
                       tsum[b].first / static_cast<double>(tsum[b].second), m.mean, m.stderr_,
                       static_cast<double>(m.n)});
    }
}

// The bins of add_binned with the packing fraction's mean and error appended: crystallize_ensemble
// rows (ic, time, area, phi, ...) are the same samples as crystallize.csv's, row for row, so
// their bins are the same.
void add_binned_with_phi(const MeasureResult& r, double curve,
                         std::vector<std::vector<double>>& out) {
    std::vector<std::vector<double>> phi_rows, nkk, phi;
    for (std::size_t k = 0; k < r.tables[0].rows.size(); ++k) {
        const auto& a = r.tables[0].rows[k];
        phi_rows.push_back({a[0], a[1], a[2], r.tables[1].rows[k][3]});
    }
    add_binned(r.tables[0].rows, curve, nkk);
    add_binned(phi_rows, curve, phi);
    for (std::size_t k = 0; k < nkk.size(); ++k) {
        nkk[k].push_back(phi[k][3]);
        nkk[k].push_back(phi[k][4]);
        out.push_back(nkk[k]);
    }
}

// A curve's variant without its method: cooling and umbrella sampling with the same key are
// run from the same initial conditions (the same knobbed sets and melts).
std::vector<std::string> without_method(std::vector<std::string> sets) {
    std::erase_if(sets,
                  [](const std::string& s) { return s.rfind("crystallize.method=", 0) == 0; });
    std::sort(sets.begin(), sets.end());
    return sets;
}

// Per umbrella curve with a cooling twin: the paired difference of final N_kk/N over their
// initial conditions (umbrella less cooling) and how many pairs share a liquid bit for bit.
nlohmann::json paired_curves(const std::vector<std::vector<std::string>>& sets,
                             const std::vector<nlohmann::json>& per_ic,
                             const nlohmann::json& curves) {
    nlohmann::json out = nlohmann::json::array();
    for (std::size_t u = 0; u < sets.size(); ++u) {
        if (curves[u]["method"] != "umbrella sampling")
            continue;
        for (std::size_t c = 0; c < sets.size(); ++c) {
            if (curves[c]["method"] != "cooling" ||
                without_method(sets[c]) != without_method(sets[u]))
                continue;
            std::vector<double> fu, fc;
            long same_liquid = 0;
            for (const auto& a : per_ic[u])
                for (const auto& b : per_ic[c])
                    if (a["ic"] == b["ic"]) {
                        fu.push_back(a["final_nkk_over_n"].get<double>());
                        fc.push_back(b["final_nkk_over_n"].get<double>());
                        same_liquid += a["liquid_nkk_over_n"] == b["liquid_nkk_over_n"] &&
                                       a["melt"] == b["melt"];
                    }
            if (fu.empty()) // no initial condition in common: nothing to pair
                break;
            const MeanError d = paired_difference(fu, fc);
            out.push_back({{"umbrella", curves[u]["label"]},
                           {"cooling", curves[c]["label"]},
                           {"knobs_per_grain", curves[u]["knobs_per_grain"]},
                           {"pairs", d.n},
                           {"pairs_with_the_same_melt", same_liquid},
                           {"umbrella_minus_cooling", mean_error_json(d)}});
            break;
        }
    }
    return out;
}

} // namespace

namespace {

// The curves of one NkkvsT: per variant a crystallisation (its initial conditions kept in
// DIR/PREFIXcurveI for --resume), binned in log T, with cooling and umbrella sampling paired.
struct NkkvstCurves {
    std::vector<std::vector<double>> binned;
    nlohmann::json curves = nlohmann::json::array();
    nlohmann::json paired = nlohmann::json::array();
};

NkkvstCurves run_nkkvst_curves(const CommonOptions& o, const SceneText& t,
                               const std::vector<std::string>& grid_sets, const Scene& base,
                               const std::string& prefix) {
    const MeasurementEntry& m = find_measurement("crystallize");
    CommonOptions og = o;
    og.sets.insert(og.sets.end(), grid_sets.begin(), grid_sets.end());
    const auto [sets, scenes] = figure_variant_scenes(og, t, base.figure.variants);
    NkkvstCurves out;
    std::vector<nlohmann::json> per_ic; // per curve, its initial conditions' results
    for (std::size_t i = 0; i < scenes.size(); ++i) {
        const std::string label = i < base.figure.labels.size() ? base.figure.labels[i] : "";
        std::printf("curve %s%s\n", prefix.c_str(), label.c_str());
        MeasureInput in = with_ranks(MeasureInput{scenes[i], t, sets[i], o.threads, true}, o);
        keep_crystallize_part(in, o, prefix + "curve" + std::to_string(i));
        const MeasureResult r = m.run(in);
        add_binned_with_phi(r, static_cast<double>(i), out.binned);
        const nlohmann::json& s = r.summary;
        nlohmann::json c = {{"label", label},
                            {"knobs_per_grain", s["knobs_per_grain"]},
                            {"method", s["method"]},
                            {"ensemble", s["ensemble"]},
                            {"initial_conditions", scenes[i].crystallize.initial_conditions},
                            {"liquid_nkk_over_n", s["liquid_nkk_over_n"]},
                            {"final_nkk_over_n", s["final_nkk_over_n"]},
                            {"final_packing_fraction", s["final_packing_fraction"]},
                            {"stopped_by", s["stopped_by"]},
                            {"wall_seconds", s["wall_seconds"]},
                            {"all_runs_wall_seconds",
                             s.value("all_runs_wall_seconds", s["wall_seconds"].get<double>())}};
        for (const char* k :
             {"rounds", "finished_by", "selection", "select_until_cold", "liquid_psi6",
              "final_psi6", "liquid_temperature", "random_placement_final_nkk_over_n",
              "cold_over_final_packing_fraction"})
            if (s.contains(k))
                c[k] = s[k];
        out.curves.push_back(c);
        per_ic.push_back(s["initial_conditions"]);
    }
    out.paired = paired_curves(sets, per_ic, out.curves);
    return out;
}

void print_paired(const nlohmann::json& paired) {
    for (const auto& p : paired) {
        // A difference that rounds to zero reads 0.0000, not -0.0000 or +0.0000.
        char mean[32];
        std::snprintf(mean, sizeof mean, "%+.4f",
                      p["umbrella_minus_cooling"]["mean"].get<double>());
        const std::string m = std::string(mean) == "-0.0000" || std::string(mean) == "+0.0000"
                                  ? std::string("0.0000")
                                  : std::string(mean);
        const nlohmann::json& e = p["umbrella_minus_cooling"]["stderr"];
        char err[40] = ""; // one pair has no error
        if (e.is_number())
            std::snprintf(err, sizeof err, " +- %.4f", e.get<double>());
        std::printf("%s less %s: final N_kk/N %s%s (paired over %d initial conditions, "
                    "%d with the same melt)\n",
                    p["umbrella"].get<std::string>().c_str(),
                    p["cooling"].get<std::string>().c_str(), m.c_str(), err, p["pairs"].get<int>(),
                    p["pairs_with_the_same_melt"].get<int>());
    }
}

// The grid points of figure.grid: every combination of one entry from each list.
std::vector<std::vector<std::string>> grid_points(const std::vector<std::vector<std::string>>& g) {
    std::vector<std::vector<std::string>> pts = {{}};
    for (const auto& axis : g) {
        std::vector<std::vector<std::string>> next;
        for (const auto& p : pts)
            for (const std::string& v : axis) {
                next.push_back(p);
                next.back().push_back(v);
            }
        pts = std::move(next);
    }
    return pts;
}

} // namespace

int figure_nkkvst(const CommonOptions& o, const SceneText& t, const Scene& base,
                  const std::string& name) {
    const auto t0 = std::chrono::steady_clock::now();
    const NkkvstCurves r = run_nkkvst_curves(o, t, {}, base, "");
    nlohmann::json summary = {
        {"figure", name}, {"title", base.figure.title}, {"png", name + ".png"}};
    summary["curves"] = r.curves;
    summary["paired"] = r.paired;
    summary["wall_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-26s %-20s %-20s %s\n", "curve", "liquid N_kk/N", "final N_kk/N", "wall s");
    bool one_ic = false;
    for (const auto& c : r.curves) {
        std::printf("%-26s %-20s %-20s %.1f\n", c["label"].get<std::string>().c_str(),
                    mean_error_text(c["liquid_nkk_over_n"], 4).c_str(),
                    mean_error_text(c["final_nkk_over_n"], 4).c_str(),
                    c["wall_seconds"].get<double>());
        one_ic = one_ic || !c["final_nkk_over_n"]["stderr"].is_number();
    }
    if (one_ic)
        std::printf("(a curve of one initial condition has no standard error)\n");
    print_paired(r.paired);
    open_out_dir(o.out);
    write_csv(o.out + "/nkkvst.csv",
              "curve,log10_t,temperature,nkk_over_n,stderr,ics,phi,phi_stderr", r.binned);
    write_summary(o.out, summary);
    plot("nkkvst", o.out);
    return 0;
}

int figure_nkkvst_protocols(const CommonOptions& o, const SceneText& t, const Scene& base,
                            const std::string& name) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<std::vector<std::string>> pts = grid_points(base.figure.grid);
    // Every grid point's curves are validated before any runs (a typo fails now, not in hour 3).
    for (const auto& g : pts) {
        CommonOptions og = o;
        og.sets.insert(og.sets.end(), g.begin(), g.end());
        (void)figure_variant_scenes(og, t, base.figure.variants);
    }
    // A long run: say its size, where the finished curves go and how to go on, before it starts.
    std::printf("protocol map: %zu grid points x %zu curves of %ld initial conditions; each "
                "finished curve is kept in %s/gK_curveI (--resume %s continues); "
                "docs/reproduction.md gives the shipped grid's cost\n",
                pts.size(), base.figure.variants.size(), base.crystallize.initial_conditions,
                o.out.c_str(), o.out.c_str());
    std::fflush(stdout);
    nlohmann::json points = nlohmann::json::array();
    std::vector<std::vector<double>> rows;
    double curve_seconds = 0.0;
    for (std::size_t k = 0; k < pts.size(); ++k) {
        std::string at;
        for (const std::string& s : pts[k])
            at += (at.empty() ? "" : ", ") + s;
        std::printf("grid point %zu of %zu: %s\n", k + 1, pts.size(), at.c_str());
        std::string prefix = "g"; // DIR/gK_curveI (GCC 12's -Wrestrict misfires on "g" + ...)
        prefix += std::to_string(k);
        prefix += '_';
        const NkkvstCurves r = run_nkkvst_curves(o, t, pts[k], base, prefix);
        print_paired(r.paired);
        for (const auto& c : r.curves) // a resumed curve's earlier runs count too
            curve_seconds += c["all_runs_wall_seconds"].get<double>();
        points.push_back({{"sets", pts[k]}, {"curves", r.curves}, {"paired", r.paired}});
        for (const auto& p : r.paired)
            rows.push_back({static_cast<double>(k), p["knobs_per_grain"].get<double>(),
                            p["umbrella_minus_cooling"]["mean"].get<double>(),
                            p["umbrella_minus_cooling"]["stderr"].is_number()
                                ? p["umbrella_minus_cooling"]["stderr"].get<double>()
                                : std::nan(""),
                            p["pairs"].get<double>()});
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json summary = {{"figure", name},       {"title", base.figure.title},
                              {"png", name + ".png"}, {"grid", base.figure.grid},
                              {"points", points},     {"wall_seconds", wall}};
    // Cost: each curve's wall time, every run of it (a resume's earlier ones too), on o.threads
    // cores (under MPI: per rank's share).
    const double core_seconds = curve_seconds * static_cast<double>(o.threads);
    summary["threads"] = o.threads;
    summary["core_seconds"] = core_seconds;
    std::printf("protocol map: %zu grid points in %.1f s (%.3g core-hours at %d threads)\n",
                pts.size(), wall, core_seconds / 3600.0, o.threads);
    open_out_dir(o.out);
    write_csv(o.out + "/protocols.csv", "point,knobs_per_grain,umbrella_minus_cooling,stderr,pairs",
              rows);
    write_summary(o.out, summary);
    plot("nkkvst_protocols", o.out);
    return 0;
}

namespace {

// A snapshot as a configuration file, so that `grains nkk` reads it back (plain grains "S",
// knobbed "K"; centres wrapped into the box).
Configuration snapshot_configuration(const nlohmann::json& s) {
    Configuration c;
    const nlohmann::json& b = s["box"];
    c.box = Box{b["lx"].get<double>(), b["ly"].get<double>(), b["periodic_x"].get<bool>(),
                b["periodic_y"].get<bool>()};
    const double sigma = s["sigma"].get<double>();
    c.knob_offset = s["knob_offset"].get<double>() / sigma;
    const int n = s["knobs_per_grain"].get<int>();
    // The frame's time and temperature, as a trajectory's frames carry them.
    if (s.contains("temperature") && s["temperature"].is_number())
        c.temperature = s["temperature"].get<double>();
    if (s.contains("time") && s["time"].is_number())
        c.time = s["time"].get<double>();
    for (const auto& body : s["bodies"]) {
        const bool k = body["knobbed"].get<bool>() && n > 0;
        ConfiguredGrain g;
        g.species = std::string(1, k ? 'K' : 'S'); // GCC 12 -Wrestrict misfires on = "K"
        g.x = c.box.wrap_x(body["x"].get<double>());
        g.y = c.box.wrap_y(body["y"].get<double>());
        g.diameter = sigma;
        g.mass = body["mass"].get<double>();
        g.theta = k ? body["theta"].get<double>() : 0.0;
        g.knobs = k ? n : 0;
        c.grains.push_back(g);
    }
    return c;
}

} // namespace

int figure_knobs_config(const CommonOptions& o, const SceneText& t, const Scene& base,
                        const std::string& name) {
    if (base.crystallize.snapshot_nkk.empty())
        throw SceneError(t.source + ": key 'crystallize.snapshot_nkk' lists no N_kk to draw");
    if (base.crystallize.snapshot_nkk.size() > 8) // the files a reused folder is cleaned of
        throw SceneError(t.source + ": key 'crystallize.snapshot_nkk' lists " +
                         std::to_string(base.crystallize.snapshot_nkk.size()) +
                         " N_kk values; at most 8 are drawn");
    const MeasurementEntry& m = find_measurement("crystallize");
    MeasureInput in = with_ranks(MeasureInput{base, t, o.sets, o.threads, true}, o);
    keep_crystallize_part(in, o, "");
    MeasureResult r = m.run(in);
    nlohmann::json snaps = r.summary["snapshots"];
    r.summary.erase("snapshots");
    r.summary["figure"] = name;
    r.summary["title"] = base.figure.title;
    r.summary["png"] = name + ".png";
    r.summary["snapshot_file"] = "snapshots.json";
    r.summary["configuration_files"] = "knobs_config_K.xyz, K = 0, 1, ... in the order of "
                                       "crystallize.snapshot_nkk (grains nkk reads them)";
    nlohmann::json found = nlohmann::json::array();
    for (const auto& s : snaps) {
        found.push_back({{"wanted", s["wanted_nkk"]}, {"found", s["nkk"]}, {"ic", s["ic"]}});
        std::printf("N_kk %g wanted: found %d (initial condition %d, T = %.3g)\n",
                    s["wanted_nkk"].get<double>(), s["nkk"].get<int>(), s["ic"].get<int>(),
                    s["temperature"].get<double>());
    }
    r.summary["snapshots_found"] = found;
    open_out_dir(o.out);
    for (const CsvTable& c : r.tables)
        write_csv(o.out + "/" + c.name, c.header, c.rows);
    // Orientations in (-pi, pi], as the configuration files give them (a body's theta is
    // integrated unwrapped; the files' knob sites come from it as integrated).
    nlohmann::json shown = snaps;
    for (auto& sn : shown)
        for (auto& body : sn["bodies"])
            if (body.contains("theta") && body["theta"].is_number())
                body["theta"] = wrapped_angle(body["theta"].get<double>());
    write_json(o.out + "/snapshots.json", shown);
    for (std::size_t k = 0; k < snaps.size(); ++k)
        write_configuration(o.out + "/knobs_config_" + std::to_string(k) + ".xyz",
                            snapshot_configuration(snaps[k]));
    write_summary(o.out, r.summary);
    plot("knobs_config", o.out);
    return 0;
}

} // namespace grains
