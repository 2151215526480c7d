#include "io/scene_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/scene_device.hpp" // generated from scenes/device.toml
#include "io/scene_schema.hpp"
#include "model/contacts.hpp"
#include "protocols/number_text.hpp"

namespace grains {

const char* builtin_device_scene() {
    return kDeviceSceneToml;
}

namespace {

std::string gib(double bytes) {
    std::ostringstream o;
    o.precision(3);
    o << bytes / (1024.0 * 1024.0 * 1024.0) << " GiB";
    return o.str();
}

// Refuses a lattice too large for this machine before anything is allocated.
void check_memory(const SchemaReader& rd, std::int64_t n) {
    if (n > kMaxGrains)
        rd.fail("lattice.nx", "x lattice.ny = " + std::to_string(n) + " grains, above the limit " +
                                  std::to_string(kMaxGrains));
    const double need = estimated_bytes(n), have = machine_bytes();
    if (need > 0.5 * have)
        rd.fail("lattice.nx", "x lattice.ny = " + std::to_string(n) + " grains need about " +
                                  gib(need) + ", above half of this machine's memory (" +
                                  gib(have) + ")");
}

void merge_into(toml::table& dst, const toml::table& src) {
    for (const auto& [k, v] : src) {
        toml::table* d = dst.get_as<toml::table>(k);
        if (d && v.is_table())
            merge_into(*d, *v.as_table());
        else
            dst.insert_or_assign(k, v);
    }
}

void apply_override(toml::table& root, const std::string& source, const std::string& kv) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
        throw SceneError(source + ": --set '" + kv + "' must look like key=value");
    const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
    toml::table t;
    try {
        t = toml::parse(key + " = " + value);
    } catch (const toml::parse_error&) {
        // A number TOML cannot hold (an integer beyond 64 bits, a float beyond 1.8e308) is a
        // number out of range, not a word.
        char* end = nullptr;
        (void)std::strtod(value.c_str(), &end);
        if (!value.empty() && end == value.c_str() + value.size() &&
            !std::isspace(static_cast<unsigned char>(value[0])))
            throw SceneError(source + ": --set '" + kv + "': " + value.substr(0, 40) +
                             " is a number out of range (integers fit in 64 bits, floats within "
                             "1.8e308; write 1e20 for a large float)");
        try { // a bare word: take it as a string
            t = toml::parse(key + " = \"" + value + "\"");
        } catch (const toml::parse_error&) {
            throw SceneError(source + ": --set '" + kv + "' is not a valid key=value");
        }
    }
    merge_into(root, t);
}

MassPattern pattern_of(const std::string& s) {
    if (s == "uniform")
        return MassPattern::uniform;
    if (s == "b")
        return MassPattern::b;
    if (s == "c")
        return MassPattern::c;
    if (s == "d")
        return MassPattern::d;
    return MassPattern::list;
}

} // namespace

Scene parse_scene(const std::string& text, const std::string& source,
                  const std::vector<std::string>& overrides) {
    Scene sc;
    sc.source = source;
    try {
        sc.resolved = toml::parse(text, source);
    } catch (const toml::parse_error& e) {
        std::ostringstream o;
        o << source << ":" << e.source().begin.line << ": " << e.description();
        throw SceneError(o.str());
    }
    for (const std::string& kv : overrides)
        apply_override(sc.resolved, source, kv);
    // Each key's type, default and limits come from its schema entry (scene_schema.cpp); the
    // checks that tie keys together follow the keys they need, so the first error is the same.
    SchemaReader rd(sc.resolved, source);

    sc.name = rd.string("name");
    sc.description = rd.string("description");
    rd.string("model.law");
    sc.law.eps = rd.number("model.eps");

    sc.lattice.nx = static_cast<int>(rd.integer("lattice.nx"));
    sc.lattice.ny = static_cast<int>(rd.integer("lattice.ny"));
    const std::int64_t n = static_cast<std::int64_t>(sc.lattice.nx) * sc.lattice.ny;
    check_memory(rd, n);
    sc.lattice.sigma = rd.number("lattice.sigma");
    sc.lattice.walls = rd.string("lattice.boundary") == "walls";
    if (!sc.lattice.walls && sc.lattice.ny % 2 != 0)
        rd.fail("lattice.ny", "must be even for a fully periodic hexagonal lattice, got " +
                                  std::to_string(sc.lattice.ny));
    sc.lx = rd.number("lattice.lx");
    sc.ly = rd.number("lattice.ly");
    // A cell far larger than the lattice only loses the overlaps in the coordinates' rounding.
    if (sc.lx > 100.0 * sc.lattice.nx * sc.lattice.sigma)
        rd.fail("lattice.lx", "= " + number_text12(sc.lx) + " is above 100 x the lattice width " +
                                  number_text12(sc.lattice.nx * sc.lattice.sigma));
    if (sc.ly > 100.0 * (sc.lattice.ny + 1) * sc.lattice.sigma)
        rd.fail("lattice.ly", "= " + number_text12(sc.ly) + " is above 100 x the lattice height " +
                                  number_text12((sc.lattice.ny + 1) * sc.lattice.sigma));
    sc.max_wall_overlap = rd.number("lattice.max_wall_overlap");

    sc.masses.pattern = pattern_of(rd.string("masses.pattern"));
    sc.masses.m_small = rd.number("masses.m_small");
    sc.masses.ratio = rd.number("masses.ratio");
    sc.masses.n_large = static_cast<int>(rd.integer("masses.n_large"));
    sc.masses.seed = static_cast<std::uint64_t>(rd.integer("masses.seed"));
    sc.masses.alternate_even_rows = rd.string("masses.alternate_rows") == "even";
    sc.masses.list = rd.numbers("masses.list");
    if ((sc.masses.pattern == MassPattern::b || sc.masses.pattern == MassPattern::d) &&
        sc.lattice.nx % 2 != 0)
        rd.fail("masses.pattern",
                "\"b\" and \"d\" need an even lattice.nx, got " + std::to_string(sc.lattice.nx));
    if (sc.masses.pattern == MassPattern::list) {
        if (static_cast<std::int64_t>(sc.masses.list.size()) != n)
            rd.fail("masses.list", "must have one mass per grain (" + std::to_string(n) +
                                       "), got " + std::to_string(sc.masses.list.size()));
        for (double m : sc.masses.list)
            if (!(m >= 1e-100 && m <= 1e100))
                rd.fail("masses.list",
                        "must hold masses > 0 in [1e-100, 1e+100], got " + number_text12(m));
    }

    // Ports 1 and 3 are a column of the top and bottom rows; port 2 may also be -1 (central).
    sc.ports.input_column = static_cast<int>(rd.integer("ports.input_column"));
    sc.ports.output_column = static_cast<int>(rd.integer("ports.output_column"));
    sc.ports.control_column = static_cast<int>(rd.integer("ports.control_column"));
    sc.ports.control_row = static_cast<int>(rd.integer("ports.control_row"));

    sc.pressure.target = rd.number("pressure.target");
    if (sc.pressure.target > 0.0) {
        // p ~ sqrt(3) Delta eps / sigma^2: inflation stops at Delta = 1 (relax_to_pressure),
        // and a Delta below 1e-13 is lost in the rounding of the coordinates.
        const double unit = sc.law.eps / (sc.lattice.sigma * sc.lattice.sigma);
        const double delta = sc.pressure.target / (std::sqrt(3.0) * unit);
        if (delta > 1.0)
            rd.fail("pressure.target",
                    "= " + number_text12(sc.pressure.target) +
                        " is not reached by inflating the grains: Delta sigma/sigma <= 1 caps "
                        "p near sqrt(3) eps/sigma^2 = " +
                        number_text12(std::sqrt(3.0) * unit) + " (model.eps, lattice.sigma)");
        if (delta < 1e-13)
            rd.fail("pressure.target",
                    "= " + number_text12(sc.pressure.target) +
                        " asks for Delta sigma/sigma = " + number_text12(delta) +
                        ", below 1e-13 (rounding of the coordinates): use pressure.target >= " +
                        number_text(1e-13 * std::sqrt(3.0) * unit * (1.0 + 1e-5)) +
                        " at this model.eps and lattice.sigma");
    }
    sc.pressure.include_walls = rd.boolean("pressure.include_walls");
    sc.pressure.control = rd.string("pressure.control");
    sc.pressure.control_delta = rd.number("pressure.control_delta");

    sc.dynamics.dt = rd.number("dynamics.dt");
    sc.dynamics.dt_safety = rd.number("dynamics.dt_safety");
    sc.dynamics.steps_per_period = static_cast<int>(rd.integer("dynamics.steps_per_period"));
    sc.dynamics.damping = rd.number("dynamics.damping");
    sc.dynamics.skin = rd.number("dynamics.skin");

    sc.drive.enabled = rd.boolean("drive.enabled");
    sc.drive.amplitude = rd.number("drive.amplitude");
    sc.drive.omega = rd.number("drive.omega");
    sc.drive.hold_y = rd.boolean("drive.hold_y");
    if (sc.drive.enabled && !(sc.drive.omega > 0.0))
        rd.fail("drive.omega",
                "must be > 0 when drive.enabled, got " + number_text12(sc.drive.omega));

    sc.run.periods = rd.number("run.periods");
    sc.run.duration = rd.number("run.duration");
    sc.run.sample_every = rd.integer("run.sample_every");
    sc.run.trajectory_every = rd.integer("run.trajectory_every");
    if (sc.run.periods > 0.0 && !sc.drive.enabled)
        rd.fail("run.periods", "needs a drive (drive.enabled = true); use run.duration");

    sc.analysis.method = rd.string("analysis.method");
    sc.analysis.target_omega = rd.number("analysis.target_omega");
    sc.analysis.gap_threshold = rd.number("analysis.gap_threshold");
    sc.analysis.partial_modes = static_cast<int>(rd.integer("analysis.partial_modes"));
    if (sc.analysis.method == "partial" && !(sc.analysis.target_omega > 0.0))
        rd.fail("analysis.target_omega", "must be > 0 for analysis.method = \"partial\"");

    sc.gain.method = rd.string("gain.method");
    sc.gain.periods = rd.number("gain.periods");
    sc.gain.sample_every = rd.integer("gain.sample_every");
    sc.gain.fixed_network = rd.boolean("gain.fixed_network");
    sc.gain.record = rd.boolean("gain.record");
    sc.gain.p_off = rd.number("gain.p_off");

    sc.switching.mode = rd.string("switch.mode");
    sc.switching.before_periods = rd.number("switch.before_periods");
    sc.switching.after_periods = rd.number("switch.after_periods");
    sc.switching.half_periods = rd.number("switch.half_periods");
    sc.switching.cycles = static_cast<int>(rd.integer("switch.cycles"));
    sc.switching.window_periods = rd.number("switch.window_periods");
    sc.switching.hop_periods = rd.number("switch.hop_periods");

    sc.vacf.k0_per_n = rd.numbers("vacf.k0_per_n");
    sc.vacf.duration = rd.number("vacf.duration");
    sc.vacf.sample_every = rd.integer("vacf.sample_every");
    sc.vacf.seed = rd.integer("vacf.seed");

    sc.band_knobs.n_knobbed = rd.integer("band_knobs.n_knobbed");
    sc.band_knobs.configurations = rd.integer("band_knobs.configurations");
    sc.band_knobs.nkk_max = rd.integer("band_knobs.nkk_max");
    sc.band_knobs.ratios = rd.numbers("band_knobs.ratios");
    sc.band_knobs.seed = rd.integer("band_knobs.seed");

    sc.knobs.n = static_cast<int>(rd.integer("knobs.n"));
    sc.knobs.count = rd.integer("knobs.count");
    sc.knobs.offset = rd.number("knobs.offset");
    sc.knobs.inertia = rd.number("knobs.inertia");

    sc.crystallize.initial_conditions = rd.integer("crystallize.initial_conditions");
    sc.crystallize.seed = rd.integer("crystallize.seed");
    sc.crystallize.start_temperature = rd.number("crystallize.start_temperature");
    sc.crystallize.melt_time = rd.number("crystallize.melt_time");
    sc.crystallize.damping = rd.number("crystallize.damping");
    const double b_rot = rd.number("crystallize.rotational_damping");
    sc.crystallize.rotational_damping = b_rot < 0.0 ? sc.crystallize.damping : b_rot;
    sc.crystallize.stop_temperature = rd.number("crystallize.stop_temperature");
    sc.crystallize.max_time = rd.number("crystallize.max_time");
    sc.crystallize.sample_every = rd.integer("crystallize.sample_every");
    sc.crystallize.constant_pressure = rd.string("crystallize.ensemble") == "constant_pressure";
    sc.crystallize.pressure = rd.number("crystallize.pressure");
    sc.crystallize.barostat_mass = rd.number("crystallize.barostat_mass");
    sc.crystallize.barostat_damping = rd.number("crystallize.barostat_damping");
    sc.crystallize.pressure_tolerance = rd.number("crystallize.pressure_tolerance");
    sc.crystallize.umbrella = rd.string("crystallize.method") == "umbrella";
    sc.crystallize.copies = rd.integer("crystallize.copies");
    sc.crystallize.delta_n = rd.number("crystallize.delta_n");
    sc.crystallize.round_time = rd.number("crystallize.round_time");
    sc.crystallize.watch_every = rd.integer("crystallize.watch_every");
    sc.crystallize.snapshot_nkk = rd.numbers("crystallize.snapshot_nkk");

    sc.figure.kind = rd.string("figure.kind");
    sc.figure.variants = rd.string_lists("figure.variants");
    sc.figure.labels = rd.strings("figure.labels");
    sc.figure.over = rd.string("figure.over");
    sc.figure.values = rd.string("figure.values");
    sc.figure.lines = rd.numbers("figure.lines");
    sc.figure.parts = rd.strings("figure.parts");
    sc.figure.title = rd.string("figure.title");
    sc.figure.plot = rd.string("figure.plot");
    sc.figure.p_on = rd.numbers("figure.p_on");
    sc.figure.expect_refused = rd.strings("figure.expect_refused");
    for (const std::string& l : sc.figure.expect_refused)
        if (std::find(sc.figure.labels.begin(), sc.figure.labels.end(), l) ==
            sc.figure.labels.end())
            rd.fail("figure.expect_refused", "names '" + l + "', which is not in figure.labels");
    if (sc.figure.kind == "spectra" && sc.figure.labels.size() != sc.figure.variants.size())
        rd.fail("figure.labels", "must have one label per entry of figure.variants");
    if (sc.figure.kind == "sweep" && (sc.figure.over.empty() || sc.figure.values.empty()))
        rd.fail("figure.over", "and figure.values are needed for figure.kind = \"sweep\"");

    rd.reject_unknown();
    return sc;
}

std::string read_scene_file(const std::string& path) {
    namespace fs = std::filesystem;
    if (path.empty())
        throw SceneError("the scene path is empty: give a scene file, or none for the built-in "
                         "device");
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (ec || !fs::exists(st))
        throw SceneError(path + ": cannot open the scene file (no such file)");
    if (fs::is_directory(st))
        throw SceneError(path + ": is a directory, not a scene file");
    if (!fs::is_regular_file(st))
        throw SceneError(path + ": is not a regular file (a scene is a TOML text file)");
    const auto size = fs::file_size(path, ec);
    if (ec || size > kMaxSceneBytes)
        throw SceneError(path + ": scene files are limited to " + std::to_string(kMaxSceneBytes) +
                         " bytes, this one has " + std::to_string(size));
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw SceneError(path + ": cannot open the scene file");
    std::string text(kMaxSceneBytes + 1, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxSceneBytes) // grew while we read it
        throw SceneError(path + ": scene files are limited to " + std::to_string(kMaxSceneBytes) +
                         " bytes");
    return text;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
    return parse_scene(read_scene_file(path), path, overrides);
}

} // namespace grains
