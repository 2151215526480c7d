#include "measurements/measurements.hpp"
#include "io/scene_file.hpp"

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
