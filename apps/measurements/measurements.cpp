#include "measurements/measurements.hpp"
#include "io/scene_file.hpp"
#include "model/contacts.hpp"

#include <algorithm>
#include <cstdint>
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

nlohmann::json SharedResults::get(const std::string& key,
                                  const std::function<nlohmann::json()>& compute) {
    std::promise<nlohmann::json> mine;
    std::shared_future<nlohmann::json> f;
    bool ours = false;
    {
        std::lock_guard<std::mutex> g(mu_);
        const auto it = done_.find(key);
        if (it != done_.end()) {
            f = it->second;
        } else {
            f = mine.get_future().share();
            done_.emplace(key, f);
            ours = true;
        }
    }
    if (ours) {
        try {
            mine.set_value(compute());
        } catch (...) {
            mine.set_exception(std::current_exception());
        }
    }
    return f.get();
}

std::optional<std::string> sweep_column_unit(const std::string& name) {
    static const std::pair<const char*, std::vector<const char*>> units[] = {
        {"eps / sigma^2", {"pressure", "off_pressure", "pressure_before_control"}},
        {"1 / time",
         {"omega_max", "gap_width", "gap_low", "gap_high", "target_gap_low", "target_gap_high",
          "mean_w", "std_w"}},
        {"length", {"F1_on", "F1_off", "a0_break"}},
        {"energy", {"onset_k0_per_n"}},
        {"drive periods",
         {"t_s1_periods", "t_s1_error_periods", "t_s1_error_lower_periods",
          "t_s1_error_upper_periods", "t_s2_periods", "t_s2_error_periods",
          "t_s2_error_lower_periods", "t_s2_error_upper_periods"}},
        {"s", {"wall_seconds"}},
        {"", // ratios, counts and flags
         {"gain",
          "error_estimate",
          "gain_linear",
          "run_contacts_changed",
          "determined",
          "off_determined",
          "ratio_determined",
          "off_gain",
          "off_error_estimate",
          "off_gain_linear",
          "off_run_contacts_changed",
          "gain_ratio",
          "gain_ratio_error",
          "gap_modes_below",
          "target_in_gap",
          "n_contacts",
          "control_grain_contacts",
          "steady_state_passed",
          "switches",
          "switching_times_defined",
          "levels_resolved",
          "t_s1_resolved",
          "t_s2_resolved",
          "t_s1_loose",
          "t_s2_loose",
          "control_pressure_drop",
          "extended",
          "n_kk",
          "liquid_nkk_over_n",
          "liquid_stderr",
          "final_nkk_over_n",
          "final_stderr",
          "random_final_nkk_over_n",
          "final_packing_fraction",
          "final_packing_fraction_stderr",
          "cold_over_final_packing_fraction",
          "cold_over_final_stderr",
          "cold_within_10_percent",
          "cold_of"}}};
    for (const auto& [unit, names] : units)
        for (const char* n : names)
            if (name == n)
                return std::string(unit);
    return std::nullopt;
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

std::vector<SweepColumn> SweepTable::columns_for(const std::vector<Scene>& points) const {
    std::vector<SweepColumn> out;
    for (const SweepColumn& c : columns)
        if (!c.present || std::any_of(points.begin(), points.end(), c.present))
            out.push_back(c);
    return out;
}

std::size_t SweepTable::index_of(const std::string& column) const {
    for (std::size_t k = 0; k < columns.size(); ++k)
        if (columns[k].name == column)
            return k;
    throw std::logic_error("sweep table: no column '" + column + "'");
}

std::vector<std::string> device_keys() {
    return {"model.", "lattice.", "masses.", "ports.", "pressure.", "dynamics."};
}

bool reads_key(const MeasurementEntry& m, const std::string& key) {
    return std::any_of(m.reads.begin(), m.reads.end(), [&](const std::string& r) {
        return r.back() == '.' ? key.rfind(r, 0) == 0 : key == r;
    });
}

void check_sweep_key(const MeasurementEntry& m, const std::string& key) {
    // An unknown key is --over's error, not a --set's ("<built-in device> with --set
    // drive.omga=1: unknown key" named an option the user never typed).
    if (!find_schema_key(key))
        throw UsageError("sweep --over '" + key + "': unknown key" + nearest_keys(key));
    if (reads_key(m, key))
        return;
    std::string reads;
    for (const std::string& r : m.reads)
        reads += (reads.empty() ? "" : ", ") + (r.back() == '.' ? r + "*" : r);
    throw SceneError("sweep --over '" + key + "': the " + m.name +
                     " measurement does not read this key, so every point would repeat one "
                     "result; " +
                     m.name + " reads " + reads);
}

nlohmann::json contact_network(const Snapshot& relaxed) {
    Snapshot t = relaxed;
    for (double& d : t.diameter)
        d *= 1.0 + 1e-9;
    const auto n = static_cast<std::int64_t>(t.size());
    std::vector<std::int64_t> c;
    for_each_pair_contact(t, [&](const PairContact& p) {
        c.push_back(static_cast<std::int64_t>(p.i) * n + static_cast<std::int64_t>(p.j));
    });
    for_each_wall_contact(t, [&](std::size_t i, const WallContact& w) {
        c.push_back(-(2 * static_cast<std::int64_t>(i) + (w.normal > 0 ? 1 : 2)));
    });
    std::sort(c.begin(), c.end());
    return nlohmann::json{{"grains", n}, {"contacts", c}};
}

Scene off_state_scene(const SceneText& t, const std::vector<std::string>& on_sets,
                      const Scene& on) {
    std::ostringstream s;
    s.precision(17);
    s << "pressure.target=" << on.gain.p_off;
    std::vector<std::string> off = on_sets;
    off.push_back(s.str());
    return as_off_state([&] {
        Scene sc = parse_scene(t.text, t.source, off);
        sc.overrides_named = on_sets.size();
        sc.label_note = "its off state";
        return sc;
    });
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
