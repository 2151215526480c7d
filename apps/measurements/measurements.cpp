#include "measurements/measurements.hpp"
#include "io/scene_file.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace grains {

const std::vector<MeasurementEntry>& measurements() {
    static const std::vector<MeasurementEntry> all = {
        spectrum_measurement(), gain_measurement(),       switch_measurement(),
        vacf_measurement(),     band_knobs_measurement(), crystallize_measurement()};
    return all;
}

std::vector<std::string> measurement_names() {
    std::vector<std::string> n;
    for (const MeasurementEntry& m : measurements())
        n.push_back(m.name);
    return n;
}

const MeasurementEntry& find_measurement(const std::string& name) {
    std::string known;
    for (const MeasurementEntry& m : measurements()) {
        if (m.name == name)
            return m;
        known += (known.empty() ? "" : ", ") + m.name;
    }
    throw std::invalid_argument("unknown measurement '" + name + "'; the measurements are " +
                                known);
}

std::string SweepTable::csv_header() const {
    std::string h = "value";
    for (const SweepColumn& c : columns)
        h.append(",").append(c.name);
    return h;
}

namespace {

// The width of a printf cell format ("%-12.6g": 12; "%.2f": 0).
int cell_width(const std::string& format) {
    const std::size_t at = format.find_first_of("0123456789", format.find('%'));
    if (at == std::string::npos || format.find('.') < at)
        return 0;
    return std::stoi(format.substr(at));
}

} // namespace

void SweepTable::print_header(const std::string& over) const {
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
}

nlohmann::json SweepTable::add_point(double value, nlohmann::json r, SweepOutput& out) const {
    r["value"] = value;
    std::vector<double> row{value};
    char cell[64];
    std::snprintf(cell, sizeof cell, "%-14.6g", value);
    std::string line = cell;
    for (const SweepColumn& c : columns) {
        const double v = c.value ? c.value(r) : 0.0;
        row.push_back(v);
        if (c.label.empty())
            continue;
        std::snprintf(cell, sizeof cell, c.format.c_str(), v);
        line.append(" ").append(cell);
    }
    out.rows.push_back(std::move(row));
    std::printf("%s%s\n", line.c_str(), note ? note(r).c_str() : "");
    if (extra)
        extra(value, r, out);
    return r;
}

std::size_t SweepTable::index_of(const std::string& column) const {
    for (std::size_t k = 0; k < columns.size(); ++k)
        if (columns[k].name == column)
            return k + 1;
    throw std::logic_error("sweep table: no column '" + column + "'");
}

Scene off_state_scene(const SceneText& t, const std::vector<std::string>& on_sets,
                      const Scene& on) {
    std::ostringstream s;
    s.precision(17);
    s << "pressure.target=" << on.gain.p_off;
    std::vector<std::string> off = on_sets;
    off.push_back(s.str());
    return as_off_state([&] { return parse_scene(t.text, t.source, off); });
}

std::string off_state_error(const std::string& what) {
    const std::string from = "pressure.target", to = "gain.p_off";
    std::string s = what;
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
    const std::string key = "key '" + to + "'";
    if (const std::size_t at = s.find(key); at != std::string::npos)
        s.insert(at + key.size(), " (the off state's pressure)");
    return s;
}

} // namespace grains
