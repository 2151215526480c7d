// grains figure NAME: runs scenes/paper/NAME.toml as its [figure] table describes and writes
// the figure's CSV, summary.json and PNG into --out (default out/NAME).
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "cli/commands.hpp"
#include "cli/figure_crystallize.hpp"
#include "cli/figure_parts.hpp"
#include "io/checks.hpp"
#include "io/configuration_file.hpp"
#include "io/data_dir.hpp"
#include "io/figure_axes.hpp"
#include "io/output.hpp"
#include "io/part_checkpoint.hpp"
#include "io/scene_file.hpp"
#include "io/scene_schema.hpp"
#include "measurements/measurements.hpp"
#include "measurements/sweep.hpp"
#include "parallel/parallel_jobs.hpp"
#include "parallel/partition.hpp"

namespace grains {

FigureVariants figure_variant_scenes(const CommonOptions& o, const SceneText& t,
                                     const std::vector<std::vector<std::string>>& variants) {
    FigureVariants f;
    for (const auto& v : variants) { // validate every curve before running any
        f.sets.push_back(o.sets);
        f.sets.back().insert(f.sets.back().end(), v.begin(), v.end());
        f.scenes.push_back(parse_scene(t.text, t.source, f.sets.back()));
    }
    return f;
}

namespace {

// One spectrum per variant (curve), the variants in parallel.
int figure_spectra(const CommonOptions& o, const SceneText& t, const Scene& base,
                   const std::string& name) {
    const MeasurementEntry& m = find_measurement("spectrum");
    const auto& vars = base.figure.variants;
    const auto [sets, scenes] = figure_variant_scenes(o, t, vars);
    const auto t0 = std::chrono::steady_clock::now();
    // Each curve is kept as it finishes (figure_checkpoint.json); --resume runs only the rest.
    const std::unique_ptr<KeptParts> kept = figure_parts(o, base, name, vars.size());
    // The frequencies travel in the job's result (under MPI the job may run on another rank).
    const std::vector<JobResult> jobs = run_dealt_jobs(
        vars.size(), o.threads, "figure " + name,
        [&](std::size_t i) {
            if (const nlohmann::json* done = kept->finished(i))
                return *done;
            const MeasureResult r = m.run(MeasureInput{scenes[i], t, sets[i], 1, false});
            nlohmann::json j = r.summary;
            j.erase("scene");
            nlohmann::json part = {{"summary", j}, {"omega", spectrum_omega(r)}};
            keep_finite_part(*kept, i, part, vars.size(), base.figure.labels[i]);
            return part;
        },
        true, 1, {}, kept->resumed());
    rethrow_first_output_error(jobs); // a curve not saved: the command's output error
    kept->disarm();
    std::vector<std::vector<double>> omega(vars.size());
    nlohmann::json summary;
    summary["figure"] = name;
    summary["labels"] = base.figure.labels;
    summary["lines"] = base.figure.lines;
    summary["title"] = base.figure.title;
    summary["png"] = name + ".png";
    summary["wall_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::vector<nlohmann::json> res(vars.size());
    for (std::size_t i = 0; i < vars.size(); ++i) {
        res[i] =
            jobs[i].ok() ? jobs[i].value["summary"] : nlohmann::json{{"error", jobs[i].message}};
        if (jobs[i].ok())
            omega[i] = jobs[i].value["omega"].get<std::vector<double>>();
    }
    std::vector<std::vector<double>> rows;
    std::string failed;
    for (std::size_t i = 0; i < vars.size(); ++i) {
        if (!res[i].contains("error")) {
            try {
                require_finite(res[i], base.figure.labels[i]);
            } catch (const std::exception& e) {
                res[i] = {{"error", e.what()}};
            }
        }
        res[i]["label"] = base.figure.labels[i];
        if (res[i].contains("error")) {
            const auto& ok = base.figure.expect_refused;
            const bool expected =
                std::find(ok.begin(), ok.end(), base.figure.labels[i]) != ok.end();
            res[i]["refusal_expected"] = expected;
            if (!expected)
                failed += (failed.empty() ? "" : ", ") + base.figure.labels[i];
            std::printf("%-28s refused%s: %s\n", base.figure.labels[i].c_str(),
                        expected ? " (as documented)" : "",
                        res[i]["error"].get<std::string>().c_str());
        } else {
            for (std::size_t k = 0; k < omega[i].size(); ++k)
                rows.push_back({static_cast<double>(i), static_cast<double>(k + 1), omega[i][k]});
            std::printf("%-28s p = %-10.4g omega_max = %-8.4g widest gap %.4g [%.4g, %.4g]%s\n",
                        base.figure.labels[i].c_str(), res[i]["pressure"].get<double>(),
                        res[i]["omega_max"].get<double>(), res[i].value("gap_width", 0.0),
                        res[i].value("gap_low", 0.0), res[i].value("gap_high", 0.0),
                        res[i].contains("target_omega")
                            ? (res[i].value("target_above_spectrum", false)
                                   ? "; target above the spectrum"
                                   : (res[i]["target_in_gap"].get<bool>() ? "; target in a gap"
                                                                          : "; target in a band"))
                            : "");
        }
        summary["variants"].push_back(res[i]);
    }
    open_out_dir(o.out);
    kept->keep_files();
    write_csv(o.out + "/spectra.csv", "variant,k,omega", rows);
    write_summary(o.out, summary);
    plot("spectra", o.out);
    if (!failed.empty())
        throw PartialFailure("figure " + name + ": curves failed: " + failed);
    return 0;
}

// The figures: the names of the regular files scenes/paper/NAME.toml whose NAME holds only
// letters, digits, '_' and '-', sorted.
std::vector<std::string> figure_names(const std::filesystem::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        const std::string stem = e.path().stem().string();
        const bool plain = !stem.empty() && std::all_of(stem.begin(), stem.end(), [](char c) {
            return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                   c == '_' || c == '-';
        });
        if (e.path().extension() == ".toml" && e.is_regular_file() && plain)
            names.push_back(stem);
    }
    std::sort(names.begin(), names.end());
    return names;
}

// Runs every part, even after one fails, then reports the failed ones (exit non-zero).
void run_parts(const std::string& name, const std::vector<std::string>& parts,
               const std::function<void(std::size_t)>& run) {
    std::string failed;
    for (std::size_t i = 0; i < parts.size(); ++i) {
        try {
            run(i);
        } catch (const SceneError& e) {
            // Bad input, not a failed run: the figure stops with it (exit 2), nothing drawn; the
            // parts before it stay in the checkpoint for --resume.
            throw SceneError("figure " + name + ", part " + parts[i] + ": " + e.what());
        } catch (const std::exception& e) {
            if (partition::is_root()) // every rank has the same error
                std::fprintf(stderr, "grains: error: figure %s, part %s: %s\n", name.c_str(),
                             parts[i].c_str(), e.what());
            failed += (failed.empty() ? "" : ", ") + parts[i];
        }
    }
    if (!failed.empty())
        throw PartialFailure("figure " + name + ": parts failed: " + failed);
}

// The text with every byte outside [A-Za-z0-9_-] replaced by '_': a name that is never a path.
std::string plain_name(const std::string& text) {
    std::string out = text;
    for (char& c : out)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '_' || c == '-'))
            c = '_';
    return out;
}

// The scene file's top-level `name`, "" when it has none or cannot be read here (the scene's
// own read then says what is wrong with it).
std::string scene_name_in(const std::string& file) {
    std::error_code ec;
    if (std::filesystem::file_size(file, ec) > kMaxSceneBytes || ec)
        return "";
    std::ifstream in(file, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    try {
        const toml::table t = toml::parse(text.str(), file);
        if (const auto v = t["name"].value<std::string>())
            return *v;
    } catch (const toml::parse_error&) {
    }
    return "";
}

// The name of a figure from a user's scene (grains figure --scene FILE), as the paper's figures
// are named: the scene's own `name`, else the file's stem (bytes outside [A-Za-z0-9_-] as '_').
// It names the default folder out/NAME and the drawing NAME.png.
std::string custom_figure_name(const std::string& file, const std::string& name) {
    if (!name.empty())
        throw UsageError("grains figure takes a figure NAME or --scene FILE, not both (got '" +
                         shown(name) + "' and --scene " + shown(file) + ")");
    for (const std::string& c :
         {plain_name(scene_name_in(file)), plain_name(std::filesystem::path(file).stem().string())})
        if (!c.empty())
            return c;
    return "figure"; // a file named ".toml"
}

// DIR/summary.json as this process wrote it: until the command ends it waits as this process's
// temporary beside it (output_folder.hpp: the latest, .grains-tmp-PID-N-summary.json); a curve
// finished by an earlier run (--resume) has its summary.json in place.
std::filesystem::path written_summary(const std::filesystem::path& dir) {
    const std::string mine = std::string(temp_prefix()) + std::to_string(::getpid()) + "-";
    const std::string tail = "-summary.json";
    std::filesystem::path best = dir / "summary.json";
    long best_n = -1;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        const std::string n = e.path().filename().string();
        if (n.rfind(mine, 0) != 0 || n.size() <= mine.size() + tail.size() ||
            n.compare(n.size() - tail.size(), tail.size(), tail) != 0)
            continue;
        const std::string counter = n.substr(mine.size(), n.size() - mine.size() - tail.size());
        if (counter.empty() || !std::all_of(counter.begin(), counter.end(),
                                            [](char c) { return c >= '0' && c <= '9'; }))
            continue;
        const long k = std::stol(counter);
        if (k > best_n)
            best_n = k, best = e.path();
    }
    return best;
}

// The gain figure's curves together, as summary.json has them.
void print_gain_figure_fields(const nlohmann::json& s) {
    for (const nlohmann::json& c : s["curve_results"]) {
        if (c.contains("largest_ratio"))
            std::printf("%-28s largest ratio G(p_on)/G(p_off) %.4g (p_on = %.4g, p_off = %.4g)\n",
                        c["label"].get<std::string>().c_str(),
                        c["largest_ratio"]["ratio"].get<double>(),
                        c["largest_ratio"]["p_on"].get<double>(),
                        c["largest_ratio"]["p_off"].get<double>());
        if (c.contains("points_within_error_of_linear"))
            std::printf("%-28s %zu of %zu points within their error of linear response\n",
                        c["label"].get<std::string>().c_str(),
                        c["points_within_error_of_linear"].get<std::size_t>(),
                        c["points"].get<std::size_t>());
    }
    if (s.contains("largest_relative_difference")) {
        // Named: a difference between curves at other drive frequencies is no error estimate.
        std::string names;
        for (const nlohmann::json& c : s["curve_results"])
            names += (names.empty() ? "" : ", ") +
                     (c.is_object() ? c.value("label", std::string("?")) : std::string("?"));
        std::printf("G of the curves (%s): largest (G_max - G_min) / G_min across them %.4g (at "
                    "%s = %.4g)\n",
                    names.c_str(), s["largest_relative_difference"]["relative"].get<double>(),
                    s["over"].get<std::string>().c_str(),
                    s["largest_relative_difference"]["value"].get<double>());
    }
    if (s.contains("p_on_ratios"))
        for (const nlohmann::json& r : s["p_on_ratios"])
            if (r.contains("largest_ratio"))
                std::printf("p_on = %.4g (G_on = %.3g): largest ratio %.4g at (p_on - p_off)/p_on "
                            "= %.3g\n",
                            r["p_on"].get<double>(), r["gain_on"].get<double>(),
                            r["largest_ratio"].get<double>(), r["pressure_change"].get<double>());
}

} // namespace

namespace {
// A figure scene's sweep: its figure.over over its figure.values (a bad value is the scene's).
SweepOptions figure_sweep(const Scene& base, const char* measure) {
    return SweepOptions{.over = base.figure.over,
                        .values = base.figure.values,
                        .measure = measure,
                        .values_key = "figure.values"};
}
} // namespace

std::string figure_cost_note(const std::string& name) {
    if (name == "NkkvsT")
        return "about 11 minutes on 2 threads at its 50 initial conditions per curve (fewer, "
               "--set crystallize.initial_conditions=N, take proportionally less)";
    if (name == "NkkvsT_protocols")
        return "about 500 core-hours at its full grid (docs/reproduction.md: the --set that "
               "shortens it, and the mpirun command)";
    return "";
}

int cmd_figure(const CommonOptions& o0, const std::string& name_arg) {
    CommonOptions o = o0;
    const std::filesystem::path dir = data_dir() / "scenes" / "paper";
    std::string name = name_arg;
    if (o.scene_given) // grains figure --scene FILE: the user's own figure scene
        name = custom_figure_name(o.scene, name);
    // NAME is one of the figure scenes' names, compared as a whole: never a path (no slash, dot
    // or byte outside [A-Za-z0-9_-] can match), so nothing outside scenes/paper is ever read.
    const std::vector<std::string> names = figure_names(dir);
    if (!o.scene_given && std::find(names.begin(), names.end(), name) == names.end()) {
        std::string known;
        for (const std::string& k : names)
            known += (known.empty() ? "" : ", ") + k;
        // A path or a file name is a scene of one's own; a near miss names the figure meant.
        std::string hint;
        const bool path = name.find('/') != std::string::npos ||
                          (name.size() > 5 && name.compare(name.size() - 5, 5, ".toml") == 0);
        // A name that differs only in case is the one meant, before any nearer spelling.
        const auto lower = [](std::string t) {
            std::transform(t.begin(), t.end(), t.begin(),
                           [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
            return t;
        };
        const auto same_case = std::find_if(names.begin(), names.end(), [&](const std::string& k) {
            return lower(k) == lower(name);
        });
        const std::string meant =
            same_case != names.end()
                ? *same_case
                : nearest_name(name, names, std::max<std::size_t>(2, name.size() / 4) + 1);
        if (!meant.empty())
            hint = "; did you mean '" + meant + "'?";
        if (path) {
            const std::string stem = std::filesystem::path(name).stem().string();
            const bool paper = std::find(names.begin(), names.end(), stem) != names.end();
            hint = (paper ? "; the paper's figure is grains figure " + stem + ", and a" : "; a") +
                   std::string(" scene file of your own is drawn with grains figure --scene ") +
                   name;
        }
        throw UsageError(name.empty()
                             ? "grains figure needs a figure name; the figures are " + known
                             : "no figure '" + shown(name) + "'" + hint + " (the figures are " +
                                   known + ")");
    }
    if (!o.scene_given)
        o.scene = (dir / (name + ".toml")).string();
    if (o.out.empty() && !o.out_given) // `--out ""` is refused below
        o.out = (std::filesystem::path("out") / name).string();
    check_output(o);
    set_resume_folder_once(o.out); // a part's interrupt names this folder's --resume
    const SceneText t = read_scene_text(o);
    const Scene base = parse_scene(t.text, t.source, o.sets);
    nlohmann::json extra = {{"figure", name}, {"title", base.figure.title}, {"png", name + ".png"}};
    if (base.figure.kind.empty()) // refused before the folder is named
        throw SceneError(t.source + ": key 'figure.kind' is not set: not a figure scene");
    // --resume into a folder whose summary.json is not this figure's (a sweep's, another
    // figure's) names what it holds, before the folder is named as this figure's.
    if (o.resume) {
        std::ifstream in(std::filesystem::path(o.out) / "summary.json");
        const nlohmann::json s = in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
        const bool other_figure = s.is_object() && s.contains("figure") &&
                                  s["figure"].is_string() && s["figure"].get<std::string>() != name;
        const bool plain_sweep = s.is_object() && !s.contains("figure") && s.contains("measure") &&
                                 s["measure"].is_string() && s.contains("over");
        if (other_figure || plain_sweep)
            throw SceneError("--resume " + o.out + ": that folder holds " +
                             (other_figure
                                  ? "figure " + s["figure"].get<std::string>() + "'s result"
                                  : "the result of a " + s["measure"].get<std::string>() +
                                        " sweep (grains sweep)") +
                             ", not figure " + name + "'s: give the folder of the run to continue");
    }
    std::printf("figure %s -> %s\n", name.c_str(), o.out.c_str());
    if (const std::string cost = figure_cost_note(name); !cost.empty() && !o.scene_given)
        std::fprintf(stderr, "figure %s: %s\n", name.c_str(), cost.c_str());
    // Every kind runs a registered measurement: over variants, as a sweep, or once. The gain and
    // switch figures write what the single command writes (their plots name the PNG from
    // summary.json's "png", which they keep as switch.png / fourier.png).
    if (base.figure.kind == "spectra")
        return figure_spectra(o, t, base, name);
    if (base.figure.kind == "sweep")
        return run_measurement_sweep(o, figure_sweep(base, "spectrum"), extra);
    if (base.figure.kind == "gain_sweep") {
        // One gain sweep per variant (curve), e.g. G vs p at three drive frequencies.
        const auto vars = base.figure.variants.empty() ? std::vector<std::vector<std::string>>{{}}
                                                       : base.figure.variants;
        std::vector<std::string> curves;
        for (std::size_t i = 0; i < vars.size(); ++i)
            curves.push_back("curve" + std::to_string(i));
        std::string failed;
        try {
            run_parts(name, curves, [&](std::size_t i) {
                CommonOptions op = o;
                op.sets.insert(op.sets.end(), vars[i].begin(), vars[i].end());
                op.out = (std::filesystem::path(o.out) / curves[i]).string();
                op.resume = o.resume && std::filesystem::exists(op.out + "/sweep_checkpoint.json");
                op.part_of = "the figure's finished curves are kept in '" + o.out + "'";
                nlohmann::json ex = extra;
                ex["label"] = i < base.figure.labels.size() ? base.figure.labels[i] : "";
                // Its own plot shows this curve alone: titled by it, not by the figure's
                // title, which names every curve.
                // Its variant's keys are named too: a bare label ("2.3e-2") says what it is.
                std::string keys;
                for (const std::string& set : vars[i])
                    keys += (keys.empty() ? ": " : ", ") + set;
                // A curve without a label is named by its place ("curve0 of AllPart_dGdt"; it
                // read "curve curve0 (curve0 of AllPart_dGdt)").
                const std::string label = ex["label"].get<std::string>();
                const std::string place = curves[i] + " of " + name + keys;
                ex["title"] = label.empty() ? place : label + " (" + place + ")";
                // Each curve's lines (its on/off ratios among them) under its own heading.
                std::printf("%s%s:\n", label.empty() ? "" : "curve ",
                            ex["title"].get<std::string>().c_str());
                run_measurement_sweep(op, figure_sweep(base, "gain"), ex);
            });
        } catch (const PartialFailure& e) {
            failed = e.what();
        }
        nlohmann::json summary = extra;
        summary["labels"] = base.figure.labels;
        summary["curves"] = vars.size();
        summary["over"] = base.figure.over;
        summary["x_axis"] = axis_json(base.figure.over);
        summary["p_on"] = base.figure.p_on;
        // The curves together (their ratios, how far they differ): read back from each curve's
        // summary.json as its sweep just wrote it (a failed curve has none).
        std::vector<nlohmann::json> curve_summaries;
        for (const std::string& c : curves) {
            std::ifstream in(written_summary(std::filesystem::path(o.out) / c));
            nlohmann::json j;
            if (in)
                j = nlohmann::json::parse(in, nullptr, false);
            curve_summaries.push_back(j.is_discarded() ? nlohmann::json() : j);
        }
        summary.update(gain_figure_fields(curve_summaries, base.figure.labels, base.figure.over,
                                          base.figure.p_on));
        print_gain_figure_fields(summary);
        open_out_dir(o.out); // the curves' own folders below it are kept
        write_summary(o.out, summary);
        plot(base.figure.plot.empty() ? "gain_curves" : base.figure.plot, o.out);
        if (!failed.empty())
            throw PartialFailure(failed);
        return 0;
    }
    if (base.figure.kind == "gain") {
        if (const int rc = run_measurement(o, "gain"); rc != 0)
            return rc;
        plot("fourier", o.out);
        return 0;
    }
    if (base.figure.kind == "switch")
        return run_measurement(o, "switch");
    if (base.figure.kind == "switch_sweep")
        return run_measurement_sweep(o, figure_sweep(base, "switch"), extra);
    if (base.figure.kind == "vacf") {
        o.checkpoint_dir = o.out; // each K0 kept as it finishes
        return run_measurement(o, "vacf", extra);
    }
    if (base.figure.kind == "band_knobs")
        return run_measurement(o, "band_knobs", extra);
    if (base.figure.kind == "crystallize") {
        o.checkpoint_dir = o.out; // its initial conditions kept as they finish
        return run_measurement(o, "crystallize", extra);
    }
    if (base.figure.kind == "knobs")
        return figure_knobs(o, base, name);
    if (base.figure.kind == "packings")
        return figure_packings(o, t, base, name);
    if (base.figure.kind == "three_port")
        return figure_three_port(o, t, base, name);
    if (base.figure.kind == "nkkvst")
        return figure_nkkvst(o, t, base, name);
    if (base.figure.kind == "nkkvst_protocols")
        return figure_nkkvst_protocols(o, t, base, name);
    if (base.figure.kind == "knobs_config")
        return figure_knobs_config(o, t, base, name);
    if (base.figure.kind == "parts") {
        run_parts(name, base.figure.parts, [&](std::size_t i) {
            CommonOptions op = o0;
            op.scene.clear(), op.scene_given = false; // the parts are paper figures
            op.out = (std::filesystem::path(o.out) / base.figure.parts[i]).string();
            op.resume = o.resume && std::filesystem::exists(op.out);
            if (const int rc = cmd_figure(op, base.figure.parts[i]); rc != 0)
                throw std::runtime_error("exit status " + std::to_string(rc));
        });
        return 0;
    }
    throw SceneError(t.source + ": key 'figure.kind' is not set: not a figure scene");
}

} // namespace grains
