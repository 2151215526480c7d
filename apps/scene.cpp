#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include <unistd.h>

#include "model/contacts.hpp"
#include "scene_device.hpp" // generated from scenes/device.toml

namespace grains {

const char* builtin_device_scene() {
    return kDeviceSceneToml;
}

double estimated_bytes(std::int64_t n_grains) {
    return kBytesPerGrain * static_cast<double>(n_grains);
}

double machine_bytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 1e12;
}

namespace {

std::string fmt(double v) {
    std::ostringstream o;
    o.precision(12);
    o << v;
    return o.str();
}

std::string gib(double bytes) {
    std::ostringstream o;
    o.precision(3);
    o << bytes / (1024.0 * 1024.0 * 1024.0) << " GiB";
    return o.str();
}

// Reads typed keys by dotted path, fills defaults into the table, remembers what it consumed.
class Reader {
  public:
    Reader(toml::table& root, std::string source) : root_(root), source_(std::move(source)) {}

    [[noreturn]] void fail(const std::string& key, const std::string& what) const {
        throw SceneError(source_ + ": key '" + key + "' " + what);
    }

    double number(const std::string& key, double def) {
        toml::node* n = find(key);
        if (!n) {
            put(key, def);
            return def;
        }
        if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer()))
            return *v;
        fail(key, "must be a number, got " + type_name(*n));
    }
    // An integer in [lo, hi], checked on the 64-bit value before any narrowing.
    std::int64_t integer(const std::string& key, std::int64_t def, std::int64_t lo,
                         std::int64_t hi) {
        toml::node* n = find(key);
        std::int64_t v = def;
        if (!n)
            put(key, def);
        else if (n->is_integer())
            v = *n->value<std::int64_t>();
        else
            fail(key, "must be an integer, got " + type_name(*n));
        if (v < lo || v > hi)
            fail(key, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                          "], got " + std::to_string(v));
        return v;
    }
    bool boolean(const std::string& key, bool def) {
        toml::node* n = find(key);
        if (!n) {
            put(key, def);
            return def;
        }
        if (n->is_boolean())
            return *n->value<bool>();
        fail(key, "must be true or false, got " + type_name(*n));
    }
    std::string string(const std::string& key, const std::string& def,
                       const std::vector<std::string>& allowed = {}) {
        toml::node* n = find(key);
        std::string v = def;
        if (!n)
            put(key, def);
        else if (n->is_string())
            v = *n->value<std::string>();
        else
            fail(key, "must be a string, got " + type_name(*n));
        if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
            std::string list;
            for (const auto& a : allowed)
                list += (list.empty() ? "" : ", ") + ("\"" + a + "\"");
            fail(key, "must be one of " + list + ", got \"" + v + "\"");
        }
        return v;
    }
    std::vector<double> numbers(const std::string& key) {
        toml::node* n = find(key);
        std::vector<double> out;
        if (!n)
            return out;
        const toml::array* a = n->as_array();
        if (!a)
            fail(key, "must be an array of numbers, got " + type_name(*n));
        for (const toml::node& e : *a) {
            if (!(e.is_floating_point() || e.is_integer()))
                fail(key, "must be an array of numbers, got an element of type " + type_name(e));
            out.push_back(*e.value<double>());
        }
        return out;
    }

    std::vector<std::string> strings(const std::string& key) {
        toml::node* n = find(key);
        std::vector<std::string> out;
        if (!n)
            return out;
        const toml::array* a = n->as_array();
        if (!a)
            fail(key, "must be an array of strings");
        for (const toml::node& e : *a) {
            if (!e.is_string())
                fail(key, "must be an array of strings, got an element of type " + type_name(e));
            out.push_back(*e.value<std::string>());
        }
        return out;
    }
    std::vector<std::vector<std::string>> string_lists(const std::string& key) {
        toml::node* n = find(key);
        std::vector<std::vector<std::string>> out;
        if (!n)
            return out;
        const toml::array* a = n->as_array();
        if (!a)
            fail(key, "must be an array of arrays of strings");
        for (const toml::node& e : *a) {
            const toml::array* inner = e.as_array();
            if (!inner)
                fail(key, "must be an array of arrays of strings");
            std::vector<std::string> v;
            for (const toml::node& x : *inner) {
                if (!x.is_string())
                    fail(key, "must be an array of arrays of strings");
                v.push_back(*x.value<std::string>());
            }
            out.push_back(v);
        }
        return out;
    }

    double positive(const std::string& key, double def) {
        const double v = number(key, def);
        if (!(v > 0.0) || !std::isfinite(v))
            fail(key, "must be > 0 and finite, got " + fmt(v));
        return v;
    }
    double non_negative(const std::string& key, double def) {
        const double v = number(key, def);
        if (!(v >= 0.0) || !std::isfinite(v))
            fail(key, "must be >= 0 and finite, got " + fmt(v));
        return v;
    }

    // Every leaf of the table must have been read: anything else is an unknown key.
    void reject_unknown() const {
        std::function<void(const toml::table&, const std::string&)> walk =
            [&](const toml::table& t, const std::string& prefix) {
                for (const auto& [k, v] : t) {
                    const std::string key =
                        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
                    if (const toml::table* sub = v.as_table()) {
                        walk(*sub, key);
                    } else if (!used_.count(key)) {
                        throw SceneError(source_ + ": unknown key '" + key + "'");
                    }
                }
            };
        walk(root_, "");
    }

  private:
    static std::string type_name(const toml::node& n) {
        std::ostringstream o;
        o << n.type();
        return o.str();
    }
    toml::node* find(const std::string& key) {
        used_.insert(key);
        toml::node* cur = &root_;
        std::size_t start = 0;
        for (;;) {
            const std::size_t dot = key.find('.', start);
            const std::string part =
                key.substr(start, dot == std::string::npos ? dot : dot - start);
            toml::table* t = cur->as_table();
            if (!t)
                fail(key, "lies under a key that is not a table");
            cur = t->get(part);
            if (!cur)
                return nullptr;
            if (dot == std::string::npos)
                return cur;
            start = dot + 1;
        }
    }
    template <class V> void put(const std::string& key, V v) {
        toml::table* t = &root_;
        std::size_t start = 0;
        for (;;) {
            const std::size_t dot = key.find('.', start);
            if (dot == std::string::npos) {
                t->insert_or_assign(key.substr(start), v);
                return;
            }
            const std::string part = key.substr(start, dot - start);
            auto [it, ok] = t->insert(part, toml::table{});
            (void)ok;
            t = it->second.as_table();
            start = dot + 1;
        }
    }

    toml::table& root_;
    std::string source_;
    std::set<std::string> used_;
};

// Refuses a lattice too large for this machine before anything is allocated.
void check_memory(const Reader& rd, std::int64_t n) {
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
    Reader rd(sc.resolved, source);

    sc.name = rd.string("name", "scene");
    sc.description = rd.string("description", "");
    rd.string("model.law", "linear_spring", {"linear_spring"});
    sc.law.eps = rd.positive("model.eps", 1.0);
    if (sc.law.eps < kMinEps || sc.law.eps > kMaxEps)
        rd.fail("model.eps",
                "must lie in [" + fmt(kMinEps) + ", " + fmt(kMaxEps) + "], got " + fmt(sc.law.eps));

    sc.lattice.nx = static_cast<int>(rd.integer("lattice.nx", 6, 1, kMaxLatticeSide));
    sc.lattice.ny = static_cast<int>(rd.integer("lattice.ny", 5, 1, kMaxLatticeSide));
    const std::int64_t n = static_cast<std::int64_t>(sc.lattice.nx) * sc.lattice.ny;
    check_memory(rd, n);
    sc.lattice.sigma = rd.positive("lattice.sigma", 1.0);
    if (sc.lattice.sigma < 1e-6 || sc.lattice.sigma > 1e6)
        rd.fail("lattice.sigma", "must lie in [1e-06, 1e+06], got " + fmt(sc.lattice.sigma));
    sc.lattice.walls = rd.string("lattice.boundary", "walls", {"walls", "periodic"}) == "walls";
    if (!sc.lattice.walls && sc.lattice.ny % 2 != 0)
        rd.fail("lattice.ny", "must be even for a fully periodic hexagonal lattice, got " +
                                  std::to_string(sc.lattice.ny));
    sc.lx = rd.non_negative("lattice.lx", 0.0);
    sc.ly = rd.non_negative("lattice.ly", 0.0);
    // A cell far larger than the lattice only loses the overlaps in the coordinates' rounding.
    if (sc.lx > 100.0 * sc.lattice.nx * sc.lattice.sigma)
        rd.fail("lattice.lx", "= " + fmt(sc.lx) + " is above 100 x the lattice width " +
                                  fmt(sc.lattice.nx * sc.lattice.sigma));
    if (sc.ly > 100.0 * (sc.lattice.ny + 1) * sc.lattice.sigma)
        rd.fail("lattice.ly", "= " + fmt(sc.ly) + " is above 100 x the lattice height " +
                                  fmt((sc.lattice.ny + 1) * sc.lattice.sigma));
    sc.max_wall_overlap = rd.non_negative("lattice.max_wall_overlap", 1e-12);

    sc.masses.pattern =
        pattern_of(rd.string("masses.pattern", "uniform", {"uniform", "b", "c", "d", "list"}));
    sc.masses.m_small = rd.positive("masses.m_small", 1.0);
    if (sc.masses.m_small < 1e-100 || sc.masses.m_small > 1e100)
        rd.fail("masses.m_small", "must lie in [1e-100, 1e+100], got " + fmt(sc.masses.m_small));
    sc.masses.ratio = rd.positive("masses.ratio", 1.0);
    if (sc.masses.ratio < 1e-8 || sc.masses.ratio > 1e8)
        rd.fail("masses.ratio", "must lie in [1e-08, 1e+08], got " + fmt(sc.masses.ratio));
    sc.masses.n_large = static_cast<int>(rd.integer("masses.n_large", 0, 0, n));
    sc.masses.seed = static_cast<std::uint64_t>(rd.integer("masses.seed", 1, 0, kMaxInt64));
    sc.masses.alternate_even_rows =
        rd.string("masses.alternate_rows", "odd", {"odd", "even"}) == "even";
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
                rd.fail("masses.list", "must hold masses > 0 in [1e-100, 1e+100], got " + fmt(m));
    }

    // Ports 1 and 3 are a column of the top and bottom rows; port 2 may also be -1 (central).
    sc.ports.input_column =
        static_cast<int>(rd.integer("ports.input_column", 0, 0, sc.lattice.nx - 1));
    sc.ports.output_column =
        static_cast<int>(rd.integer("ports.output_column", 0, 0, sc.lattice.nx - 1));
    sc.ports.control_column =
        static_cast<int>(rd.integer("ports.control_column", -1, -1, sc.lattice.nx - 1));
    sc.ports.control_row =
        static_cast<int>(rd.integer("ports.control_row", -1, -1, sc.lattice.ny - 1));

    sc.pressure.target = rd.non_negative("pressure.target", 0.0);
    if (sc.pressure.target > 0.0) {
        // p ~ sqrt(3) Delta eps / sigma^2: inflation stops at Delta = 1 (relax_to_pressure),
        // and a Delta below 1e-13 is lost in the rounding of the coordinates.
        const double unit = sc.law.eps / (sc.lattice.sigma * sc.lattice.sigma);
        const double delta = sc.pressure.target / (std::sqrt(3.0) * unit);
        if (delta > 1.0)
            rd.fail("pressure.target",
                    "= " + fmt(sc.pressure.target) +
                        " is not reached by inflating the grains: Delta sigma/sigma <= 1 caps "
                        "p near sqrt(3) eps/sigma^2 = " +
                        fmt(std::sqrt(3.0) * unit) + " (model.eps, lattice.sigma)");
        if (delta < 1e-13)
            rd.fail("pressure.target",
                    "= " + fmt(sc.pressure.target) + " asks for Delta sigma/sigma = " + fmt(delta) +
                        ", below 1e-13 (rounding of the coordinates): use p >= " +
                        fmt(1e-13 * std::sqrt(3.0) * unit) +
                        " at this model.eps and lattice.sigma");
    }
    sc.pressure.include_walls = rd.boolean("pressure.include_walls", true);
    sc.pressure.control = rd.string("pressure.control", "all", {"all", "single"});
    sc.pressure.control_delta = rd.number("pressure.control_delta", 0.0);
    if (!(sc.pressure.control_delta > -0.5 && sc.pressure.control_delta < 0.5))
        rd.fail("pressure.control_delta", "must lie in (-0.5, 0.5)");

    sc.dynamics.dt = rd.non_negative("dynamics.dt", 0.0);
    sc.dynamics.dt_safety = rd.positive("dynamics.dt_safety", 0.1);
    if (sc.dynamics.dt_safety >= 1.0)
        rd.fail("dynamics.dt_safety", "must be < 1 (a fraction of the stability limit), got " +
                                          fmt(sc.dynamics.dt_safety));
    sc.dynamics.steps_per_period =
        static_cast<int>(rd.integer("dynamics.steps_per_period", 256, 8, 1000000));
    sc.dynamics.damping = rd.non_negative("dynamics.damping", 0.0);
    sc.dynamics.skin = rd.positive("dynamics.skin", 0.3);
    if (sc.dynamics.skin > 10.0)
        rd.fail("dynamics.skin",
                "must lie in (0, 10] (units of lattice.sigma), got " + fmt(sc.dynamics.skin));

    sc.drive.enabled = rd.boolean("drive.enabled", false);
    sc.drive.amplitude = rd.non_negative("drive.amplitude", 0.0);
    sc.drive.omega = rd.non_negative("drive.omega", 0.0);
    sc.drive.hold_y = rd.boolean("drive.hold_y", false);
    if (sc.drive.enabled && !(sc.drive.omega > 0.0))
        rd.fail("drive.omega", "must be > 0 when drive.enabled, got " + fmt(sc.drive.omega));

    sc.run.periods = rd.non_negative("run.periods", 0.0);
    sc.run.duration = rd.non_negative("run.duration", 0.0);
    sc.run.sample_every = rd.integer("run.sample_every", 0, 0, kMaxSteps);
    sc.run.trajectory_every = rd.integer("run.trajectory_every", 0, 0, kMaxSteps);
    if (sc.run.periods > 0.0 && !sc.drive.enabled)
        rd.fail("run.periods", "needs a drive (drive.enabled = true); use run.duration");

    sc.analysis.method = rd.string("analysis.method", "auto", {"auto", "dense", "partial"});
    sc.analysis.target_omega = rd.non_negative("analysis.target_omega", sc.drive.omega);
    sc.analysis.gap_threshold = rd.non_negative("analysis.gap_threshold", 1.0);
    sc.analysis.partial_modes =
        static_cast<int>(rd.integer("analysis.partial_modes", 20, 1, 100000));
    if (sc.analysis.method == "partial" && !(sc.analysis.target_omega > 0.0))
        rd.fail("analysis.target_omega", "must be > 0 for analysis.method = \"partial\"");

    sc.gain.method = rd.string("gain.method", "md", {"md", "linear"});
    sc.gain.periods = rd.positive("gain.periods", 5.9e4);
    sc.gain.sample_every = rd.integer("gain.sample_every", 1, 1, kMaxSteps);
    sc.gain.fixed_network = rd.boolean("gain.fixed_network", true);
    sc.gain.record = rd.boolean("gain.record", false);
    sc.gain.p_off = rd.non_negative("gain.p_off", 0.0);

    sc.switching.mode = rd.string("switch.mode", "step", {"step", "square"});
    sc.switching.before_periods = rd.positive("switch.before_periods", 2000);
    sc.switching.after_periods = rd.positive("switch.after_periods", 3000);
    sc.switching.half_periods = rd.positive("switch.half_periods", 1000);
    sc.switching.cycles = static_cast<int>(rd.integer("switch.cycles", 3, 1, 100000));
    sc.switching.window_periods = rd.positive("switch.window_periods", 10);
    sc.switching.hop_periods = rd.positive("switch.hop_periods", 2);

    sc.vacf.k0_per_n = rd.numbers("vacf.k0_per_n");
    for (double k : sc.vacf.k0_per_n)
        if (!(k > 0.0) || !std::isfinite(k))
            rd.fail("vacf.k0_per_n", "must hold energies > 0 and finite, got " + fmt(k));
    sc.vacf.duration = rd.positive("vacf.duration", 200.0);
    sc.vacf.sample_every = rd.integer("vacf.sample_every", 4, 1, kMaxSteps);
    sc.vacf.seed = rd.integer("vacf.seed", 1, 0, kMaxInt64);

    sc.figure.kind = rd.string(
        "figure.kind", "",
        {"", "spectra", "sweep", "gain_sweep", "gain", "switch", "switch_sweep", "vacf", "parts"});
    sc.figure.variants = rd.string_lists("figure.variants");
    sc.figure.labels = rd.strings("figure.labels");
    sc.figure.over = rd.string("figure.over", "");
    sc.figure.values = rd.string("figure.values", "");
    sc.figure.lines = rd.numbers("figure.lines");
    sc.figure.parts = rd.strings("figure.parts");
    sc.figure.title = rd.string("figure.title", "");
    sc.figure.plot =
        rd.string("figure.plot", "", {"", "gain_curves", "gain_ratio", "gain_ratio_pon"});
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

Snapshot build_snapshot(const Scene& sc) {
    Snapshot s = hexagonal_lattice(sc.lattice);
    s.eps = sc.law.eps;
    assign_masses(s, sc.lattice, sc.masses);
    const double sigma = sc.lattice.sigma;
    if (sc.lx > 0.0) {
        // Grains of one row sit sigma apart: a shorter cell would overlap them.
        if (sc.lx < sc.lattice.nx * sigma * (1.0 - 1e-12))
            throw SceneError(sc.source + ": key 'lattice.lx' = " + fmt(sc.lx) +
                             " is below the lattice width nx * sigma = " +
                             fmt(sc.lattice.nx * sigma) + ": the lattice does not fit");
        s.box.Lx = sc.lx;
    }
    if (sc.ly > 0.0) {
        const double need = s.box.Ly;
        if (sc.lattice.walls) {
            const double overlap = (need - sc.ly) / sigma; // each wall overlaps by half of this
            if (overlap > 2.0 * sc.max_wall_overlap)
                throw SceneError(
                    sc.source + ": key 'lattice.ly' = " + fmt(sc.ly) +
                    " makes the walls overlap the first and last rows by " + fmt(0.5 * overlap) +
                    " sigma, above lattice.max_wall_overlap = " + fmt(sc.max_wall_overlap));
            // Centre the rows between the walls.
            for (double& y : s.y)
                y += 0.5 * (sc.ly - need);
        } else if (sc.ly < need * (1.0 - 1e-12)) {
            throw SceneError(sc.source + ": key 'lattice.ly' = " + fmt(sc.ly) +
                             " is below the lattice height " + fmt(need) +
                             ": the lattice does not fit");
        }
        s.box.Ly = sc.ly;
    }
    // The cell grid's minimum image needs every periodic side above twice the neighbour range
    // (the largest inflated diameter plus the skin).
    const double range = sigma * (1.0 + expected_delta(sc)) + scene_skin(sc);
    auto side_check = [&](double side, const char* key, const std::string& what) {
        if (side < 2.0 * range)
            throw SceneError(
                sc.source + ": key '" + key + "' gives a periodic " + what + " of " + fmt(side) +
                ", below twice the neighbour range 2 (sigma (1 + Delta) "
                "+ skin) = " +
                fmt(2.0 * range) + " (Delta = " + fmt(expected_delta(sc)) +
                " from pressure.target, skin = " + fmt(scene_skin(sc)) + "): enlarge the lattice");
    };
    if (s.box.periodic_x)
        side_check(s.box.Lx, sc.lx > 0.0 ? "lattice.lx" : "lattice.nx", "width");
    if (s.box.periodic_y)
        side_check(s.box.Ly, sc.ly > 0.0 ? "lattice.ly" : "lattice.ny", "height");
    const LatticeSpec& l = sc.lattice;
    s.ports.input = lattice_index(l, 0, sc.ports.input_column);
    s.ports.output = lattice_index(l, l.ny - 1, sc.ports.output_column);
    const int crow = sc.ports.control_row >= 0 ? sc.ports.control_row : l.ny / 2;
    const int ccol = sc.ports.control_column >= 0 ? sc.ports.control_column : l.nx / 2;
    s.ports.control = lattice_index(l, crow, ccol);
    return s;
}

std::string dt_limit_error(const Scene& sc, const TimeStepChoice& c) {
    return sc.source + ": key 'dynamics.dt' = " + fmt(c.dt) +
           (sc.dynamics.dt > 0.0 ? "" : " (automatic, dynamics.dt_safety)") +
           " is above the stability limit 2/omega_max = " + fmt(c.dt_limit) +
           " (omega_max estimate " + fmt(c.omega_max_estimate) +
           ", the smaller of the lattice's and the relaxed packing's)";
}

double expected_delta(const Scene& sc) {
    const double unit = sc.law.eps / (sc.lattice.sigma * sc.lattice.sigma);
    const double n =
        sc.pressure.control == "single" ? static_cast<double>(sc.lattice.nx) * sc.lattice.ny : 1.0;
    return std::min(1.0, n * sc.pressure.target / (std::sqrt(3.0) * unit));
}

TimeStepChoice choose_time_step(const Scene& sc, const Snapshot& s) {
    TimeStepParams p;
    p.dt = sc.dynamics.dt;
    p.dt_safety = sc.dynamics.dt_safety;
    p.damping = sc.dynamics.damping;
    p.drive = sc.drive.enabled;
    p.omega = sc.drive.omega;
    p.steps_per_period = sc.dynamics.steps_per_period;
    const TimeStepResult r = choose_time_step(p, s, sc.law);
    const TimeStepRefusal& f = r.refusal;
    using Reason = TimeStepRefusal::Reason;
    switch (f.reason) {
    case Reason::none:
        break;
    case Reason::overdamped:
        throw SceneError(
            sc.source + ": key 'dynamics.dt' = " + fmt(f.dt) +
            " with dynamics.damping = " + fmt(p.damping) + " gives (b/m_min) dt = " + fmt(f.ratio) +
            ", above 2: the overdamped motion would be wrong; use dt <= " + fmt(f.bound));
    case Reason::above_limit:
        throw SceneError(dt_limit_error(sc, r.choice));
    case Reason::damping_too_strong:
        throw SceneError(sc.source + ": key 'dynamics.damping' = " + fmt(p.damping) +
                         " needs dt <= m_min / (2 b) = " + fmt(f.bound) +
                         ", below 1e-9 of the stability limit or drive period " + fmt(f.scale));
    case Reason::unusable:
        throw SceneError(sc.source + ": key 'drive.omega' = " + fmt(sc.drive.omega) +
                         " gives the time step " + fmt(f.dt) + ", not a usable number");
    }
    return r.choice;
}

} // namespace grains
