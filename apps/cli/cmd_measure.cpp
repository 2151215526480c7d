// The single commands of the registry's measurements (grains spectrum, gain, switch, vacf,
// crystallize: every entry with a help line): one scene, one run, the report on stdout,
// summary.json and the measurement's CSVs and plot.
#include "cli/commands.hpp"
#include "io/checks.hpp"
#include "io/interrupt_notice.hpp"
#include "io/output.hpp"
#include "io/output_folder.hpp"
#include "io/scene_file.hpp"
#include "measurements/measurements.hpp"

#include <optional>

#include <toml++/toml.h>

namespace grains {

namespace {

// The dotted leaf keys of a table ("gain.method"), found depth first.
void leaf_keys(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) {
    for (const auto& [k, v] : t) {
        const std::string key = prefix + std::string(k.str());
        if (const toml::table* inner = v.as_table())
            leaf_keys(*inner, key + ".", out);
        else
            out.push_back(key);
    }
}

} // namespace

std::vector<std::string> keys_set_by(const std::string& kv) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
        return {};
    // As the scene reads it (TOML, else a bare word), so that an inline table or a quoted key
    // names the keys it really sets; text TOML cannot read is left to the scene's own error.
    for (const std::string& value : {kv.substr(eq + 1), std::string("\"\"")})
        try {
            const toml::table t = toml::parse(kv.substr(0, eq) + " = " + value);
            std::vector<std::string> keys;
            leaf_keys(t, "", keys);
            return keys;
        } catch (const toml::parse_error&) {
        }
    return {};
}

std::string unknown_set_error(const CommonOptions& o) {
    // A table's name (`--set gain=1`) is known: the scene says what it must be.
    const auto is_table = [](const std::string& key) {
        for (const SchemaKey& k : scene_schema())
            if (std::string_view(k.key).starts_with(key + "."))
                return true;
        return false;
    };
    for (const std::string& kv : o.sets)
        for (const std::string& key : keys_set_by(kv))
            if (!find_schema_key(key) && !is_table(key))
                return "--set " + kv + ": unknown key '" + key + "'" + nearest_keys(key);
    return "";
}

std::string unread_set_error(const MeasurementEntry& m, const CommonOptions& o,
                             const std::string& command) {
    for (const std::string& kv : o.sets)
        for (const std::string& key : keys_set_by(kv)) {
            // A key outside the schema is the scene's to refuse, with its nearest key; the
            // scene's labels (name, description) name every result, whatever it measures.
            if (!find_schema_key(key) || reads_key(m, key) || key == "name" || key == "description")
                continue;
            // A value the scene refuses is named by the scene first (SceneError): what is wrong
            // with it matters more than that it would not be read.
            const SceneText t = read_scene_text(o);
            (void)parse_scene(t.text, t.source, o.sets);
            std::string reads;
            for (const std::string& r : m.reads)
                reads += (reads.empty() ? "" : ", ") + (r.back() == '.' ? r + "*" : r);
            return command + ": --set " + key + ": the " + m.name +
                   " measurement does not read this key, so it would change nothing; " + m.name +
                   " reads " + reads;
        }
    return "";
}

std::string option_set_conflict(const std::vector<std::string>& sets, const std::string& flag,
                                const std::string& value, const std::string& key) {
    for (const std::string& kv : sets)
        for (const std::string& k : keys_set_by(kv))
            if (k == key)
                return flag + " " + value + " and --set " + kv + " both set " + key +
                       "; give one of them";
    return "";
}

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
    // A measurement made in one piece has nothing finished to keep: an interrupt says so, and
    // leaves no folder or lock behind (one that keeps parts says how to resume, itself).
    std::optional<InterruptNotice> notice;
    if (!m.resumable && !m.keeps_parts)
        notice.emplace("interrupted: grains " + name +
                           " measures in one piece and has no finished parts to keep, so nothing "
                           "was written; run the command again to measure",
                       [](int) { abandon_outputs(); });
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
