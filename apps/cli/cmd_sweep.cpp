// grains sweep --measure NAME: one registered measurement over one scene key, the points in
// parallel; the table, sweep.csv and the plot are the measurement's (measurements.hpp). Every
// row carries its status (a failed point is a row too) and, where the points relax the device,
// whether its contact network differs from the base point's; --refine brackets the maximum of
// one column by golden-section steps after the grid.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>

#include "cli/commands.hpp"
#include "io/checks.hpp"
#include "io/figure_axes.hpp"
#include "io/output.hpp"
#include "io/part_checkpoint.hpp"
#include "io/scene_file.hpp"
#include "io/scene_schema.hpp"
#include "measurements/measurements.hpp"
#include "measurements/sweep.hpp"
#include "parallel/partition.hpp"
#include "protocols/knobbed_mixture.hpp"
#include "protocols/number_text.hpp"
#include "protocols/prepare_scene.hpp"
#include "protocols/progress_shown.hpp"

namespace grains {

namespace {

// The width of a printf cell format ("%-12.6g": 12; "%.2f": 0).
int cell_width(const std::string& format) {
    const std::size_t at = format.find_first_of("0123456789", format.find('%'));
    if (at == std::string::npos || format.find('.') < at)
        return 0;
    return std::stoi(format.substr(at));
}

// The printed headings' units, grouped: "units: drive.omega, gap: 1 / time; pressure: eps /
// sigma^2; wall s: s (time = sqrt(m sigma^2 / eps)); the rest are pure numbers".
std::string units_line(const std::string& over, const std::vector<SweepColumn>& columns) {
    std::vector<std::pair<std::string, std::string>> groups; // (unit, headings), in first order
    auto add = [&](const std::string& unit, const std::string& heading) {
        if (unit.empty() || unit == "1")
            return;
        for (auto& [u, h] : groups)
            if (u == unit) {
                if ((", " + h + ",").find(", " + heading + ",") == std::string::npos)
                    h += ", " + heading;
                return;
            }
        groups.emplace_back(unit, heading);
    };
    const SchemaKey* k = find_schema_key(over);
    add(k != nullptr ? std::string(k->unit) : "", over);
    for (const SweepColumn& c : columns)
        if (!c.label.empty())
            add(sweep_column_unit(c.name).value_or(""), c.label);
    if (groups.empty())
        return "units: every column is a pure number";
    // The simulation's time unit is said once, at the first unit made of it; the wall clock's
    // seconds are seconds.
    std::string line = "units:";
    bool said_time = false;
    for (const auto& [u, h] : groups) {
        line += " " + h + ": " + (u == "s" ? std::string("seconds (wall clock)") : u);
        if (!said_time && u.find("time") != std::string::npos) {
            line += " (time = sqrt(m sigma^2 / eps))";
            said_time = true;
        }
        line += ";";
    }
    line.pop_back();
    return line + "; the rest are pure numbers";
}

void print_header(const std::string& over, const std::vector<SweepColumn>& columns) {
    std::string line = over;
    line.resize(std::max<std::size_t>(line.size(), 14), ' ');
    for (const SweepColumn& c : columns) {
        if (c.label.empty())
            continue;
        std::string cell = c.label;
        cell.resize(
            std::max<std::size_t>(cell.size(), static_cast<std::size_t>(cell_width(c.format))),
            ' ');
        line.append(" ").append(cell);
    }
    while (!line.empty() && line.back() == ' ')
        line.pop_back();
    std::printf("%s\n", line.c_str());
    std::printf("%s\n", units_line(over, columns).c_str());
}

// A failure's reason as one CSV cell: no comma, quote or line break.
std::string status_cell(const std::string& reason) {
    std::string s = "failed: " + reason;
    for (char& c : s)
        if (c == ',')
            c = ';';
        else if (c == '"')
            c = '\'';
        else if (c == '\n' || c == '\r')
            c = ' ';
    return s;
}

// The base point's network, against which every row's contacts_changed is judged: the base
// scene (the scene with its --set overrides, without the swept key's value), relaxed.
struct NetworkReference {
    nlohmann::json network; // null: none yet
    std::string what;       // how summary.json names it
};

// The sweep's rows, printed as they are added and kept for sweep.csv and summary.json.
class SweepRows {
  public:
    SweepRows(const SweepTable& t, std::vector<SweepColumn> cols, bool refine)
        : table_(t), cols_(std::move(cols)), refine_(refine), more_{{}, t.more} {}

    const std::vector<SweepColumn>& columns() const { return cols_; }

    std::string header() const {
        std::string h = "value";
        for (const SweepColumn& c : cols_)
            h.append(",").append(c.name);
        if (table_.network)
            h += ",contacts_changed,network";
        h += ",status";
        if (refine_)
            h += ",refined";
        return h;
    }

    // The point's row, line and summary entry; returns the row's number in `column` (NaN for a
    // failed point or where the column is not a number).
    double add(const SweepPoint& pt, const NetworkReference& ref, bool refined,
               const std::string& note_after = "") {
        nlohmann::json r = pt.result;
        r["value"] = pt.value;
        std::vector<std::string> cells{csv_number(pt.value)};
        const bool failed = r.contains("error");
        Row row{pt.value, {}};
        if (failed) {
            for (std::size_t k = 0; k < cols_.size(); ++k)
                cells.push_back(csv_number(NAN));
            if (table_.network)
                cells.insert(cells.end(), {csv_number(NAN), csv_number(NAN)});
            const std::string reason = r["error"].get<std::string>();
            cells.push_back(status_cell(reason));
            r["status"] = "failed";
            std::printf("%s error: %s%s\n", value_cell(pt.value).c_str(), reason.c_str(),
                        note_after.c_str());
        } else {
            char cell[64];
            std::string line = value_cell(pt.value);
            for (const SweepColumn& c : cols_) {
                const double v = c.value ? c.value(r) : 0.0;
                row.numbers.push_back(v);
                cells.push_back(csv_number(v));
                if (c.label.empty())
                    continue;
                std::snprintf(cell, sizeof cell, c.format.c_str(), v);
                line.append(" ").append(cell);
            }
            std::string network_note;
            if (table_.network && r.contains("contact_network")) {
                // The network's index among the sweep's distinct ones (0: the base point's).
                if (networks_.empty())
                    networks_.push_back(ref.network);
                const auto it = std::find(networks_.begin(), networks_.end(), r["contact_network"]);
                const auto id = static_cast<std::size_t>(it - networks_.begin());
                if (it == networks_.end())
                    networks_.push_back(r["contact_network"]);
                const bool changed = id != 0;
                cells.push_back(changed ? "1" : "0");
                cells.push_back(std::to_string(id));
                r["contacts_changed_from_base"] = changed;
                r["network"] = id;
                if (changed)
                    network_note = "  contact network differs from the base point's";
            } else if (table_.network) { // every point brings one (run_measurement_sweep)
                cells.insert(cells.end(), {csv_number(NAN), csv_number(NAN)});
            }
            r.erase("contact_network");
            cells.push_back("ok");
            r["status"] = "ok";
            std::printf("%s%s%s%s\n", line.c_str(), table_.note ? table_.note(r).c_str() : "",
                        network_note.c_str(), note_after.c_str());
            if (table_.extra)
                table_.extra(pt.value, r, more_);
            ok_.push_back(r);
        }
        if (refine_) {
            cells.push_back(refined ? "1" : "0");
            r["refined"] = refined;
        }
        std::fflush(stdout);
        cells_.push_back(std::move(cells));
        rows_.push_back(std::move(row));
        points_.push_back(std::move(r));
        return failed ? NAN : row_number(rows_.back());
    }

    // A point's labelled cells as one line (the table's, without its notes).
    std::string line(double value, const nlohmann::json& r) const {
        char cell[64];
        std::snprintf(cell, sizeof cell, "%.*g", value_digits_, value);
        std::string out = cell;
        for (const SweepColumn& c : cols_) {
            if (c.label.empty() || !c.value)
                continue;
            std::snprintf(cell, sizeof cell, c.format.c_str(), c.value(r));
            std::string text = cell;
            while (!text.empty() && text.back() == ' ')
                text.pop_back();
            out.append(" ").append(c.label).append(" ").append(text);
        }
        return out;
    }

    void set_refine_column(std::size_t k) { refine_column_ = k; }
    // The significant digits the swept key is printed with (6 unless rows need more).
    void set_value_digits(int digits) { value_digits_ = digits; }
    int value_digits() const { return value_digits_; }
    // The swept key's cell: at least 14 wide, as the header's first column.
    std::string value_cell(double value) const {
        char cell[64];
        std::snprintf(cell, sizeof cell, "%-14.*g", value_digits_, value);
        return cell;
    }

    // The rows in the order run, or with --refine in order of value (refined points among the
    // grid's); the summary entries stay in the order run.
    std::vector<std::vector<std::string>> sorted_cells() const {
        if (!refine_)
            return cells_;
        std::vector<std::size_t> order(cells_.size());
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
            return rows_[a].value < rows_[b].value;
        });
        std::vector<std::vector<std::string>> out;
        for (std::size_t i : order)
            out.push_back(cells_[i]);
        return out;
    }
    const std::vector<nlohmann::json>& points() const { return points_; }
    const std::vector<nlohmann::json>& ok_points() const { return ok_; }
    // Whether at least two points at different values measured the same, to the last bit of
    // every column but the run time: the swept key changed nothing the measurement reports.
    bool every_point_the_same() const {
        const Row* first = nullptr;
        bool other_value = false;
        for (const Row& r : rows_) {
            if (r.numbers.empty())
                continue;
            if (!first) {
                first = &r;
                continue;
            }
            other_value = other_value || r.value != first->value;
            for (std::size_t k = 0; k < cols_.size(); ++k) {
                const double a = first->numbers[k], b = r.numbers[k];
                if (cols_[k].name != "wall_seconds" &&
                    !(a == b || (std::isnan(a) && std::isnan(b))))
                    return false;
            }
        }
        return first && other_value;
    }
    const SweepOutput& more() const { return more_; }

  private:
    struct Row {
        double value;
        std::vector<double> numbers; // empty: failed
    };
    double row_number(const Row& r) const {
        return refine_column_ < r.numbers.size() ? r.numbers[refine_column_] : NAN;
    }
    const SweepTable& table_;
    std::vector<SweepColumn> cols_;
    bool refine_;
    SweepOutput more_;
    std::vector<std::vector<std::string>> cells_;
    std::vector<Row> rows_;
    std::vector<nlohmann::json> points_, ok_;
    std::vector<nlohmann::json> networks_; // the distinct contact networks, the base's first
    std::size_t refine_column_ = static_cast<std::size_t>(-1);
    int value_digits_ = 6;
};

// The fewest significant digits (6 to 17) that print every grid value apart and, with
// --refine, resolve a tenth of the tolerance (refined points lie at least a fifth of it apart
// from the points before them), so no two rows of the table show the same value.
int value_digits(const std::vector<double>& values, double resolution) {
    double largest = 0.0;
    for (const double v : values)
        largest = std::max(largest, std::abs(v));
    std::vector<double> distinct = values;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    int digits = 6;
    if (resolution > 0.0 && largest > 0.0)
        digits = std::max(digits, static_cast<int>(std::floor(std::log10(largest)) -
                                                   std::floor(std::log10(resolution))) +
                                      1);
    for (; digits < 17; ++digits) {
        std::vector<std::string> shown;
        for (const double v : distinct) {
            char b[40];
            std::snprintf(b, sizeof b, "%.*g", digits, v);
            shown.emplace_back(b);
        }
        std::sort(shown.begin(), shown.end());
        if (std::adjacent_find(shown.begin(), shown.end()) == shown.end())
            break;
    }
    return std::min(digits, 17);
}

std::string names_of(const std::vector<SweepColumn>& cols) {
    std::string s;
    for (const SweepColumn& c : cols)
        s += (s.empty() ? "" : ", ") + c.name;
    return s;
}

// The MD steps the points plan (the measurement's check counts them), on stderr before any
// runs, so that a sweep whose low frequencies cost hours says so first. A point the check
// refuses is left out (it fails as a point of its own), and so is one --resume read back.
// Returns each point's steps (0 for those), or nothing where the check counts none: the
// progress bar's costs (a switch sweep's small dampings, extended to 10 m_max / b, cost most).
std::vector<double> say_planned_steps(const MeasurementEntry& m, const std::string& over,
                                      const std::vector<double>& values,
                                      const std::vector<Scene>& scenes, const KeptParts& kept) {
    if (!m.check)
        return {};
    std::vector<double> planned(scenes.size(), 0.0);
    double total = 0.0, most = 0.0;
    std::size_t at = 0, to_run = 0;
    for (std::size_t i = 0; i < scenes.size(); ++i) {
        if (kept.finished(i))
            continue;
        ++to_run;
        double steps = 0.0;
        try {
            steps = static_cast<double>(check_measurement(scenes[i], *m.check));
        } catch (const SceneError&) {
            continue;
        }
        // The gain drives its off state too, a switch runs on -> off and off -> on.
        const bool two = *m.check == Measurement::switching ||
                         (*m.check == Measurement::gain && scenes[i].gain.p_off > 0.0);
        steps *= two ? 2.0 : 1.0;
        planned[i] = steps;
        total += steps;
        if (steps > most) {
            most = steps;
            at = i;
        }
    }
    if (total <= 0.0)
        return {};
    if (!partition::is_root())
        return planned;
    const std::string points = to_run == scenes.size()
                                   ? std::to_string(to_run) + " points plan"
                                   : std::to_string(to_run) + " points still to run (of " +
                                         std::to_string(scenes.size()) + ") plan";
    std::fprintf(stderr, "sweep: %s %.3g MD steps in all, the most (%.3g) at %s = %s%s\n",
                 points.c_str(), total, most, over.c_str(), number_text(values[at]).c_str(),
                 *m.check == Measurement::switching
                     ? " (with each switch's extension to a steady state, 10 m_max / b)"
                     : "");
    return planned;
}

} // namespace

int cmd_sweep(const CommonOptions& o, const SweepOptions& w) {
    // A key the measurement does not read is refused before the output folder is touched; typed
    // on the command line, a usage error (64), as a --set of a key the command does not read
    // (a figure scene's figure.over is its scene's error, 2).
    try {
        check_sweep_key(find_measurement(w.measure), w.over);
    } catch (const SceneError& e) {
        throw UsageError(e.what());
    }
    check_output(o);
    return run_measurement_sweep(o, w, nlohmann::json::object());
}

int run_measurement_sweep(const CommonOptions& o, const SweepOptions& w,
                          const nlohmann::json& extra) {
    const MeasurementEntry& m = find_measurement(w.measure);
    check_sweep_key(m, w.over);
    const SweepTable& table = m.sweep;
    const SceneText t = read_scene_text(o);
    const Scene base = parse_scene(t.text, t.source, o.sets); // valid on its own
    if (m.check)
        check_measurement(base, *m.check);
    std::vector<double> values;
    try {
        values = parse_values(w.values);
    } catch (const UsageError& e) { // values a figure scene gave are the scene's error
        if (w.values_key.empty())
            throw;
        const std::string what = e.what();
        throw SceneError(base.label() + ": key '" + w.values_key + "'" +
                         (what.rfind("--values", 0) == 0 ? what.substr(8) : ": " + what));
    }
    // A value given twice is run twice (a check of determinism is a use), but rows that repeat
    // are seldom meant: said once, naming the values.
    {
        std::map<double, int> seen;
        for (double v : values)
            ++seen[v];
        std::string twice;
        for (const auto& [v, n] : seen)
            if (n > 1)
                twice += (twice.empty() ? "" : ", ") + exact_text(v) + " (" + std::to_string(n) +
                         " times)";
        if (!twice.empty() && partition::is_root())
            std::fprintf(
                stderr, "grains: warning: %s repeats %s: each is run, and its rows repeat\n",
                w.values_key.empty() ? "sweep --values" : w.values_key.c_str(), twice.c_str());
    }
    const std::vector<Scene> scenes = sweep_scenes(t.text, t.source, o.sets, w.over, values);
    // At constant pressure the automatic barostat time follows the damping (barostat_time_of),
    // and the melt is thermostatted through it: a sweep of the cooling's damping would compare
    // cooling rates from different liquids. Said before any work, with the value to fix.
    if (m.name == "crystallize" && base.crystallize.constant_pressure &&
        base.crystallize.barostat_time <= 0.0 && w.over == "crystallize.damping" &&
        partition::is_root()) {
        // The automatic value itself, at the largest damping's point (its lightest grain).
        const std::size_t i_max = static_cast<std::size_t>(
            std::max_element(values.begin(), values.end()) - values.begin());
        const double b_max = values[i_max];
        const Scene& at = scenes[i_max];
        const double tau = barostat_time_of(at, make_mixture(at, build_snapshot(at), 0, 0).bodies);
        std::fprintf(stderr,
                     "grains: warning: crystallize.barostat_time is automatic, and at constant "
                     "pressure it follows crystallize.damping, which also couples the melt: each "
                     "point melts a different liquid. To cool the same liquids at every rate, "
                     "fix it: --set crystallize.barostat_time=%s (about the automatic value at "
                     "the largest damping swept, %s)\n",
                     number_text(tau).c_str(), number_text(b_max).c_str());
    }
    const bool refine = !w.refine.empty();
    SweepRows rows(table, table.columns_for(scenes), refine);
    // --refine: the column and the grid are checked before any point runs.
    std::size_t refine_at = 0;
    if (refine) {
        // A column by its sweep.csv name, or by its heading in the printed table when no other
        // column has that heading ("ratio": gain_ratio).
        const auto& cols = rows.columns();
        auto it = std::find_if(cols.begin(), cols.end(),
                               [&](const SweepColumn& c) { return c.name == w.refine; });
        if (it == cols.end() && std::count_if(cols.begin(), cols.end(), [&](const SweepColumn& c) {
                                    return c.label == w.refine;
                                }) == 1)
            it = std::find_if(cols.begin(), cols.end(),
                              [&](const SweepColumn& c) { return c.label == w.refine; });
        if (it == cols.end()) {
            // The nearest column name or heading, as a mistyped key gets.
            std::vector<std::string> names;
            for (const SweepColumn& c : cols)
                for (const std::string& n : {c.name, c.label})
                    if (!n.empty())
                        names.push_back(n);
            const std::string n =
                nearest_name(w.refine, names, std::max<std::size_t>(2, w.refine.size() / 4) + 1);
            const std::string near = n.empty() ? "" : "; did you mean '" + n + "'?";
            throw UsageError("--refine '" + w.refine + "' is not a column of this " + m.name +
                             " sweep" + near + " (its columns are " + names_of(cols) +
                             "; a printed heading such as 'ratio' is taken where it is unique)");
        }
        refine_at = static_cast<std::size_t>(it - cols.begin());
        rows.set_refine_column(refine_at);
        if (values.size() < 3 || !std::is_sorted(values.begin(), values.end()) ||
            std::adjacent_find(values.begin(), values.end()) != values.end())
            throw UsageError("--refine needs --values of at least 3 distinct values in "
                             "increasing order (a grid to bracket the maximum on), got '" +
                             w.values + "'");
        if (!(w.refine_tol >= 0.0) || !std::isfinite(w.refine_tol))
            throw UsageError("--refine-tol must be >= 0 (0: the grid spacing / 1000), got " +
                             number_text(w.refine_tol));
        if (w.refine_max < 1 || w.refine_max > 1000)
            throw UsageError("--refine-max must be in [1, 1000], got " +
                             std::to_string(w.refine_max));
    }
    SharedResults shared; // this sweep's, shared by its points
    auto point = [&](const Scene& sc, const std::vector<std::string>& sets) {
        if (m.check)
            check_measurement(sc, *m.check);
        MeasureInput in{sc, t, sets, 1, false};
        in.shared = &shared;
        nlohmann::json r = table.point(in);
        if (table.network && !r.contains("contact_network")) {
            PreparedScene p = prepare_scene(sc, 1);
            r["contact_network"] = contact_network(p.sim->state().snapshot());
        }
        return r;
    };
    // Each point that finishes is kept in the output folder at once (sweep_checkpoint.json) and
    // printed on stderr; --resume reads the finished ones back and runs only the rest.
    nlohmann::json command = {
        {"sweep", {{"over", w.over}, {"values", w.values}, {"measure", w.measure}}}};
    // Refinement points are kept too, after the grid's (the golden-section steps are the same
    // on a resume, so each is read back where it was measured); a resume must refine alike.
    if (refine)
        command["sweep"]["refine"] = {
            {"column", w.refine}, {"tolerance", w.refine_tol}, {"max_points", w.refine_max}};
    KeptParts kept(
        o.out, o.resume, "sweep_checkpoint.json", "point", part_fingerprint(base, command),
        values.size() + (refine ? static_cast<std::size_t>(w.refine_max) : 0), values.size());
    kept.say_resumed("sweep");
    // After a refused --resume, not before.
    std::vector<double> planned = say_planned_steps(m, w.over, values, scenes, kept);
    // A forgotten --measure ran spectra without a word (a gain sweep was meant): said once the
    // input has passed its checks and the folder is named.
    if (!w.measure_given && partition::is_root()) {
        std::string others;
        for (const std::string& n : measurement_names())
            if (n != w.measure)
                others += (others.empty() ? "" : ", ") + n;
        std::fprintf(stderr,
                     "sweep: each point measures the %s (the default --measure; the others: %s)\n",
                     w.measure.c_str(), others.c_str());
    }
    nlohmann::json head = {{"version", GRAINS_VERSION}, {"over", w.over},
                           {"measure", w.measure},      {"sets", o.sets},
                           {"values", values},          {"checkpoint", "sweep_checkpoint.json"}};
    head.update(extra);
    kept.arm("the sweep over " + w.over,
             KeptParts::listed(head, "points",
                               [values](std::size_t i, const nlohmann::json& r) {
                                   nlohmann::json p = r;
                                   if (i < values.size()) // a refinement point keeps its own value
                                       p["value"] = values[i];
                                   p.erase("contact_network");
                                   return p;
                               }),
             o.part_of.empty() ? ""
                               : o.part_of + ", this curve's finished points in '" + o.out + "'");
    SweepParts parts;
    parts.costs = std::move(planned);
    parts.done = [&kept](std::size_t i) { return kept.finished(i); };
    for (std::size_t i = 0; i < values.size(); ++i)
        parts.restored += kept.finished(i) ? 1 : 0;
    parts.finished = [&](std::size_t i, const nlohmann::json& r) {
        kept.save(i, r);
        if (partition::is_root() && progress_shown())
            std::fprintf(stderr, "sweep: point %zu of %zu finished: %s = %s\n", i + 1,
                         values.size(), w.over.c_str(), rows.line(values[i], r).c_str());
    };
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<SweepPoint> pts =
        run_sweep(t.text, t.source, o.sets, w.over, values, o.threads, point, true, &parts);
    NetworkReference ref;
    if (table.network) {
        try {
            PreparedScene p = prepare_scene(base, 1);
            ref.network = contact_network(p.sim->state().snapshot());
            ref.what = "the base scene (without the swept value), relaxed";
        } catch (const std::exception& e) {
            for (const SweepPoint& pt : pts)
                if (!pt.result.contains("error") && pt.result.contains("contact_network")) {
                    ref.network = pt.result["contact_network"];
                    ref.what = "the first point that ran (" + w.over + " = " +
                               number_text(pt.value) + "): the base scene did not relax (" +
                               e.what() + ")";
                    break;
                }
        }
    }
    {
        // A refinement resolves a tenth of its tolerance; before the grid's best point is known
        // the finest spacing stands for the default's.
        double resolution = 0.0;
        if (refine) {
            double h = INFINITY;
            for (std::size_t i = 1; i < values.size(); ++i)
                h = std::min(h, values[i] - values[i - 1]);
            resolution = (w.refine_tol > 0.0 ? w.refine_tol : h / 1000.0) / 10.0;
        }
        rows.set_value_digits(value_digits(values, resolution));
    }
    print_header(w.over, rows.columns());
    std::vector<double> grid_numbers;
    for (const SweepPoint& pt : pts)
        grid_numbers.push_back(rows.add(pt, ref, false));
    nlohmann::json refined = nlohmann::json::object();
    std::vector<SweepPoint> refine_points;
    if (refine) {
        // The largest finite value of the grid, bracketed by its two neighbours.
        std::size_t best = values.size();
        for (std::size_t i = 0; i < values.size(); ++i)
            if (std::isfinite(grid_numbers[i]) &&
                (best == values.size() || grid_numbers[i] > grid_numbers[best]))
                best = i;
        const std::string name = rows.columns()[refine_at].name;
        refined = {{"column", name}, {"max_points", w.refine_max}};
        if (best == values.size()) {
            refined["bracketed"] = false;
            refined["reason"] = "no point of the grid has a finite " + name;
        } else if (best == 0 || best + 1 == values.size() ||
                   !std::isfinite(grid_numbers[best - 1]) ||
                   !std::isfinite(grid_numbers[best + 1])) {
            refined["bracketed"] = false;
            refined["reason"] = "the grid's largest " + name + " (" +
                                number_text(grid_numbers[best]) + " at " + w.over + " = " +
                                number_text(values[best]) +
                                ") lies at the grid's end or beside a point without a value "
                                "(failed, or no " +
                                name + " there): widen or move --values to bracket it";
        } else {
            const double h =
                std::min(values[best] - values[best - 1], values[best + 1] - values[best]);
            const double tol = w.refine_tol > 0.0 ? w.refine_tol : h / 1000.0;
            const int dg = rows.value_digits();
            std::printf("refine %s: the grid's largest is %.6g at %s = %.*g; golden-section "
                        "steps inside [%.*g, %.*g] to a bracket of %.3g, at most %d points\n",
                        name.c_str(), grid_numbers[best], w.over.c_str(), dg, values[best], dg,
                        values[best - 1], dg, values[best + 1], tol, w.refine_max);
            const auto r0 = std::chrono::steady_clock::now();
            auto elapsed = [&r0] {
                return std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
            };
            // Every measured (x, value), for the location's uncertainty from the value's error.
            std::vector<std::pair<double, double>> measured;
            for (std::size_t i = 0; i < values.size(); ++i)
                measured.emplace_back(values[i], grid_numbers[i]);
            // The error of the chosen column at a measured x (NAN where the column has none).
            const SweepColumn& col = rows.columns()[refine_at];
            auto error_at = [&](double x) {
                if (!col.error.empty())
                    for (const nlohmann::json& p : rows.ok_points())
                        if (p["value"].get<double>() == x)
                            for (const SweepColumn& c : rows.columns())
                                if (c.name == col.error && c.value)
                                    return c.value(p);
                return static_cast<double>(NAN);
            };
            // The uncertainty the values' error gives the location of the bracket's best point
            // (location_from_error's dx), NAN where the column has no error or it is not known.
            auto dx_from_error = [&](const Bracket& br) {
                const double sigma = error_at(br.m);
                if (!(sigma > 0.0))
                    return static_cast<double>(NAN);
                const LocationFromError le = location_from_error(measured, br.m, sigma);
                return le.ok ? le.dx : static_cast<double>(NAN);
            };
            // The grid's progress bar has ended: each refinement point says on stderr where it
            // is, inside which bracket, and about how many remain (the count is an estimate:
            // the bracket shrinks by 0.618 per point once settled).
            int k = 0, expected = 0;
            auto before = [&](int n, double x, const Bracket& br) {
                k = n;
                // The bracket need only shrink to the tolerance, or to where the values' error
                // already places the maximum (the refinement stops there: `enough` below).
                const double dx = dx_from_error(br);
                const double target = dx > 0.0 ? std::max(tol, dx / 0.618) : tol;
                expected = std::min(w.refine_max, n - 1 + golden_points_left(br.b - br.a, target));
                expected = std::max(expected, n);
                if (!partition::is_root() || !progress_shown())
                    return;
                const double el = elapsed();
                std::fprintf(stderr,
                             "sweep: refine %s: point %d of about %d (at most %d): %s = %.*g "
                             "inside [%.*g, %.*g] (width %.3g, to reach %.3g); %.1fs elapsed",
                             name.c_str(), n, expected, w.refine_max, w.over.c_str(), dg, x, dg,
                             br.a, dg, br.b, br.b - br.a, tol, el);
                if (n > 1)
                    std::fprintf(stderr, ", ETA %.1fs", el / (n - 1) * (expected - n + 1));
                std::fprintf(stderr, "\n");
            };
            auto f = [&](double x) -> std::optional<double> {
                // Point k read back where an interrupted run measured it (the same x), else run
                // and kept at once.
                const std::size_t slot = values.size() + static_cast<std::size_t>(k - 1);
                std::vector<SweepPoint> one;
                const nlohmann::json* done = kept.finished(slot);
                const bool read_back =
                    done && done->contains("value") && (*done)["value"].get<double>() == x;
                if (read_back) {
                    nlohmann::json r = *done;
                    r.erase("value");
                    one.push_back({x, r});
                } else {
                    one = run_sweep(t.text, t.source, o.sets, w.over, {x}, o.threads, point, false);
                    if (!one.front().result.contains("error")) {
                        nlohmann::json r = one.front().result;
                        r["value"] = x;
                        kept.save(slot, r);
                    }
                }
                refine_points.push_back(one.front());
                char note[96];
                std::snprintf(note, sizeof note, "  (refine %d/%d)", k, w.refine_max);
                const double v = rows.add(one.front(), ref, true, note);
                // Progress (--quiet drops it), but a failed point is said all the same.
                if (partition::is_root() &&
                    (progress_shown() || one.front().result.contains("error"))) {
                    const nlohmann::json& res = one.front().result;
                    std::fprintf(
                        stderr, "sweep: refine %s: point %d of about %d %s: %s = %s\n",
                        name.c_str(), k, expected,
                        read_back ? "read back from the checkpoint" : "finished", w.over.c_str(),
                        res.contains("error")
                            ? (number_text(x) + " failed: " + res["error"].get<std::string>())
                                  .c_str()
                            : rows.line(x, res).c_str());
                }
                measured.emplace_back(x, v);
                if (!std::isfinite(v))
                    return std::nullopt;
                return v;
            };
            // Once the bracket places the maximum within the uncertainty the value's own error
            // gives it, more points narrow only the bracket, not the stated location error.
            auto enough = [&](const Bracket& br) -> std::string {
                const double dx = dx_from_error(br);
                const double bracket_error = std::max(br.m - br.a, br.b - br.m);
                if (!(dx > 0.0) || bracket_error > dx)
                    return "";
                char why[256];
                std::snprintf(why, sizeof why,
                              "the bracket places the maximum within %.2g, inside the %.2g the "
                              "%s %.3g gives its location: more points cannot place it better",
                              bracket_error, dx, col.error.c_str(), error_at(br.m));
                return why;
            };
            const RefinedMaximum r =
                refine_maximum(f,
                               {values[best - 1], values[best], values[best + 1],
                                grid_numbers[best - 1], grid_numbers[best], grid_numbers[best + 1]},
                               tol, w.refine_max, before, enough);
            const double rwall =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
            refined["bracketed"] = true;
            refined["tolerance"] = tol;
            refined["tolerance_default"] = !(w.refine_tol > 0.0);
            refined["points"] = r.points;
            refined["location"] = r.m;
            refined["value"] = r.fm;
            refined["bracket"] = {r.a, r.b};
            refined["width"] = r.b - r.a;
            refined["location_error"] = r.location_error;
            refined["bracket_location_error"] = r.location_error;
            refined["converged"] = r.converged;
            if (!r.stopped.empty())
                refined["stopped"] = r.stopped;
            refined["wall_seconds"] = rwall;
            // The best point's own error, where the column has one.
            std::string err_text;
            const double sigma = error_at(r.m);
            if (std::isfinite(sigma)) {
                refined["error"] = sigma;
                char b[48];
                std::snprintf(b, sizeof b, " +- %.3g", sigma);
                err_text = b;
            }
            // The headline gives the location with its uncertainty: the larger of the bracket's
            // and the one the value's error implies (the lines below say which is which).
            char line[512];
            std::string details;
            std::snprintf(line, sizeof line,
                          "  bracket [%.*g, %.*g], width %.3g %s tolerance %.3g: where this run's "
                          "curve peaks (within %.2g of %.*g, bracket_location_error)\n",
                          dg, r.a, dg, r.b, r.b - r.a, r.converged ? "<=" : ">", tol,
                          r.location_error, dg, r.m);
            details += line;
            double location_error = r.location_error;
            // The bracket is of the measured curve: the values' own error moves the maximum
            // further than the bracket's width once the curve is flat within that error.
            if (std::isfinite(sigma)) {
                const LocationFromError le = location_from_error(measured, r.m, sigma);
                nlohmann::json j = {{"sigma", sigma}, {"ok", le.ok}};
                if (le.ok) {
                    j["dx"] = le.dx;
                    j["curvature"] = le.curvature;
                    j["vertex"] = le.vertex;
                    j["points"] = {{le.x[0], le.f[0]}, {le.x[1], le.f[1]}, {le.x[2], le.f[2]}};
                    j["how"] = "dx = sqrt(2 sigma / |f''|), f'' of the parabola through the best "
                               "point and its nearest measured neighbour on each side; sigma the "
                               "best point's " +
                               col.error;
                    std::snprintf(line, sizeof line,
                                  "  from the error: %s = %.*g +- %.2g, "
                                  "location_error_from_value: the %s %.3g over the curvature "
                                  "f'' = %.3g of the parabola through the best three points, "
                                  "dx = sqrt(2 sigma / |f''|)\n",
                                  w.over.c_str(), dg, r.m, le.dx, col.error.c_str(), sigma,
                                  le.curvature);
                    details += line;
                    location_error = std::max(location_error, le.dx);
                } else {
                    j["why"] = le.why;
                    details += "  from the error: not estimated (" + le.why + ")\n";
                }
                refined["location_error_from_value"] = j;
            }
            std::printf("refine %s: maximum %.7g%s at %s = %.*g +- %.2g after %d extra points in "
                        "%.2f s%s%s\n%s",
                        name.c_str(), r.fm, err_text.c_str(), w.over.c_str(), dg, r.m,
                        location_error, r.points, rwall,
                        r.stopped.empty() ? "" : "; stopped: ", r.stopped.c_str(), details.c_str());
            // The peak refined is the grid's best point's: one narrower than the grid's spacing
            // between two other points, or beyond the grid, is not looked for.
            std::printf("  the largest on this grid, %s in [%s, %s]: a peak narrower than its "
                        "spacing elsewhere, or outside it, is not searched\n",
                        w.over.c_str(), number_text(values.front()).c_str(),
                        number_text(values.back()).c_str());
            // A maximum whose error is not below it, or whose location the data place only
            // beyond the grid, is no measured peak, whatever its digits say.
            const bool unresolved = std::isfinite(sigma) && !(sigma < std::abs(r.fm));
            const bool past_grid =
                r.m - location_error < values.front() || r.m + location_error > values.back();
            refined["resolved"] = !unresolved && !past_grid;
            std::fflush(stdout); // the warning after the result it is about
            if (partition::is_root() && (unresolved || past_grid))
                std::fprintf(
                    stderr,
                    "grains: warning: refine %s: no maximum is resolved: %s; measure "
                    "longer (an MD gain: gain.periods) or on a wider grid before "
                    "reading its location\n",
                    name.c_str(),
                    unresolved ? ("its error " + number_text(sigma) + " is not below its value " +
                                  number_text(r.fm))
                                     .c_str()
                               : ("its location's uncertainty (+- " + number_text(location_error) +
                                  ") reaches past the grid [" + number_text(values.front()) + ", " +
                                  number_text(values.back()) + "]")
                                     .c_str());
        }
        if (!refined["bracketed"].get<bool>())
            std::printf("refine %s: not refined: %s\n", name.c_str(),
                        refined["reason"].get<std::string>().c_str());
    }
    kept.disarm();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json summary = {{"version", GRAINS_VERSION},
                              {"over", w.over},
                              {"measure", w.measure},
                              {"wall_seconds", wall},
                              {"sets", o.sets}};
    summary["x_axis"] = axis_json(w.over);           // the plot's label and unit of the swept key
    nlohmann::json units = nlohmann::json::object(); // sweep.csv's columns, in schema words
    for (const SweepColumn& c : rows.columns())
        units[c.name] = sweep_column_unit(c.name).value_or("");
    summary["column_units"] = units;
    summary.update(table.summary_fields(base));
    summary.update(extra);
    if (table.network)
        summary["network_reference"] = ref.network.is_null() ? "none: no point relaxed" : ref.what;
    summary["points"] = rows.points();
    if (refine)
        summary["refine"] = refined;
    if (table.finish)
        table.finish(w.over, rows.ok_points());
    // The closing line, then sweep.csv (and the further tables), summary.json and the figure.
    // A sweep with failed points writes them as rows too, then exits non-zero naming them.
    // A key the measurement reads only for its refusals (the time step of a spectrum) or not
    // in this scene (gain.periods under linear response) passes the check above: say so.
    if (rows.every_point_the_same()) {
        summary["every_point_the_same"] = true;
        if (partition::is_root())
            std::fprintf(stderr,
                         "grains: warning: sweep --over %s: every point gave the same result, to "
                         "the last digit of every column but the run time: this key changes "
                         "nothing the %s measurement reports for this scene\n",
                         w.over.c_str(), m.name.c_str());
    }
    const std::size_t n_points = pts.size() + refine_points.size();
    // Points read back from a checkpoint cost this run nothing: the time is the others'.
    const std::size_t read_back = kept.resumed();
    if (read_back == 0)
        std::printf("sweep: %zu point%s in %.2f s on %d thread(s)\n", n_points,
                    n_points == 1 ? "" : "s", wall, o.threads);
    else if (read_back >= n_points)
        std::printf("sweep: %zu points, all read back from the checkpoint (%.2f s)\n", n_points,
                    wall);
    else
        std::printf("sweep: %zu points (%zu read back from the checkpoint), the others in %.2f "
                    "s on %d thread(s)\n",
                    n_points, read_back, wall, o.threads);
    if (!o.out.empty()) {
        open_out_dir(o.out);
        if (partition::is_root())
            kept.keep_files();
        write_csv(o.out + "/sweep.csv", rows.header(), rows.sorted_cells());
        for (const CsvTable& c : rows.more().more)
            write_csv(o.out + "/" + c.name, c.header, c.rows);
        write_summary(o.out, summary);
        if (!table.plot.empty())
            plot(table.plot, o.out);
    }
    std::vector<SweepPoint> all = pts;
    all.insert(all.end(), refine_points.begin(), refine_points.end());
    require_all_points(all, w.over);
    return 0;
}

} // namespace grains
