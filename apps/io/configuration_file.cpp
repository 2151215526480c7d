#include "io/configuration_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/output.hpp"
#include "model/knobbed_body.hpp"
#include "parallel/partition.hpp"
#include "protocols/number_text.hpp"

namespace grains {

namespace {

// "type" names the grain's kind for OVITO (its Particle Type) and ASE (which reads "species" as
// chemical symbols and refuses S, L, K), "masses" is the column ASE takes its masses from (OVITO
// keeps it as a property); files of earlier versions call them "species" and "mass".
constexpr const char* kProperties = "type:S:1:pos:R:3:diameter:R:1:radius:R:1:masses:R:1:"
                                    "theta:R:1:knobs:I:1";
constexpr std::size_t kFields = 9; // species, x, y, z, diameter, radius, mass, theta, knobs

// Where a file's Properties put the nine fields grains reads (in the order above), and how many
// fields a row has. Any order and extra columns are read, as ASE writes a file back (it puts
// its own species:S:1 first); the kind is `type`, else `species` (files of earlier versions).
struct Columns {
    std::size_t at[kFields] = {};
    std::size_t fields = 0;
};

std::optional<Columns> columns_of(const std::string& properties, std::string& why) {
    std::vector<std::string> parts;
    for (std::size_t a = 0;;) {
        const std::size_t b = properties.find(':', a);
        parts.push_back(properties.substr(a, b == std::string::npos ? b : b - a));
        if (b == std::string::npos)
            break;
        a = b + 1;
    }
    if (parts.size() % 3 != 0) {
        why = "Properties must be name:type:count triples";
        return std::nullopt;
    }
    struct Column {
        std::string type;
        std::size_t first = 0, count = 0;
    };
    std::map<std::string, Column> by_name;
    Columns c;
    for (std::size_t k = 0; k < parts.size(); k += 3) {
        const std::string& count = parts[k + 2];
        if (count.empty() || count.size() > 2 ||
            count.find_first_not_of("0123456789") != std::string::npos || count == "0") {
            why = "Properties: the count of '" + parts[k] + "' is not a number of columns";
            return std::nullopt;
        }
        const std::size_t n = std::stoul(count);
        if (!by_name.emplace(parts[k], Column{parts[k + 1], c.fields, n}).second) {
            why = "Properties: '" + parts[k] + "' twice";
            return std::nullopt;
        }
        c.fields += n;
    }
    const auto take = [&](std::initializer_list<const char*> names, const char* type,
                          std::size_t count, std::size_t slot) {
        for (const char* name : names)
            if (const auto it = by_name.find(name);
                it != by_name.end() && it->second.type == type && it->second.count == count) {
                for (std::size_t i = 0; i < count; ++i)
                    c.at[slot + i] = it->second.first + i;
                return true;
            }
        return false;
    };
    if (!(take({"type", "species"}, "S", 1, 0) && take({"pos"}, "R", 3, 1) &&
          take({"diameter"}, "R", 1, 4) && take({"radius"}, "R", 1, 5) &&
          take({"masses", "mass"}, "R", 1, 6) && take({"theta"}, "R", 1, 7) &&
          take({"knobs"}, "I", 1, 8))) {
        why = std::string("Properties must hold ") + kProperties +
              " (any order, other columns ignored; species for type and mass for masses as "
              "earlier versions wrote)";
        return std::nullopt;
    }
    return c;
}

constexpr const char* kKnobSpecies = "knob";

// The relative agreement asked of what a row repeats (a radius, a knob's place): grains writes
// every digit, ASE writing a file back 8 decimals; an edited pose misplaces a knob far more.
constexpr double kWrittenDigits = 1e-7;

// A knob row: a knob site of the grain before it, where the grain's pose puts it.
struct KnobRow {
    double x = 0.0, y = 0.0, diameter = 0.0;
};

std::vector<KnobRow> knob_rows(const Configuration& c, const ConfiguredGrain& g) {
    std::vector<KnobRow> rows;
    if (g.knobs == 0)
        return rows;
    const BodySites sites =
        body_sites(KnobGeometry{g.knobs, g.diameter, c.knob_offset}, g.x, g.y, g.theta);
    for (std::size_t k = 1; k < sites.count; ++k)
        rows.push_back(
            {c.box.wrap_x(sites.site[k].x), c.box.wrap_y(sites.site[k].y), sites.site[k].diameter});
    return rows;
}

std::string walls_of(const Box& b) {
    if (b.periodic_x && b.periodic_y)
        return "none";
    if (b.periodic_x)
        return "y";
    if (b.periodic_y)
        return "x";
    return "x y";
}

class Parser {
  public:
    explicit Parser(const std::string& source) : source_(shown(source, 200)) {}

    // A file that ends inside its last line (no newline: a copy cut short, `head -c`) is said
    // where that line is refused for what a cut leaves (too few fields, a number cut to no
    // number): its fault is the cut, not the field it breaks.
    void set_cut_line(std::size_t line) { cut_line_ = line; }

    [[noreturn]] void fail(std::size_t line, const std::string& what) const {
        throw ConfigurationError(source_ + ":" + std::to_string(line) + ": " + what);
    }
    [[noreturn]] void fail_cut(std::size_t line, const std::string& what) const {
        fail(line, what + (line == cut_line_ ? " (the file ends inside this line, without a "
                                               "newline: was it cut short?)"
                                             : ""));
    }

    double number(const std::string& s, std::size_t line, const std::string& field) const {
        errno = 0;
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || end != s.c_str() + s.size())
            fail_cut(line, field + " is not a number: '" + shown(s) + "'");
        if (!std::isfinite(v))
            fail(line, field + " must be finite, got " + shown(s));
        return v;
    }

    long integer(const std::string& s, std::size_t line, const std::string& field) const {
        errno = 0;
        char* end = nullptr;
        const long v = std::strtol(s.c_str(), &end, 10);
        if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
            fail(line, field + " is not an integer: '" + shown(s) + "'");
        return v;
    }

    // key=value and key="quoted value" pairs of an extended-XYZ comment line.
    std::map<std::string, std::string> header(const std::string& l, std::size_t line) const {
        std::map<std::string, std::string> kv;
        std::size_t i = 0;
        while (i < l.size()) {
            while (i < l.size() && (l[i] == ' ' || l[i] == '\t'))
                ++i;
            if (i >= l.size())
                break;
            const std::size_t eq = l.find('=', i);
            const std::size_t sp = l.find_first_of(" \t", i);
            if (eq == std::string::npos || (sp != std::string::npos && sp < eq))
                fail_cut(line, "header field '" +
                                   shown(l.substr(i, sp == std::string::npos ? sp : sp - i)) +
                                   "' is not key=value");
            const std::string key = l.substr(i, eq - i);
            i = eq + 1;
            std::string value;
            if (i < l.size() && l[i] == '"') {
                const std::size_t close = l.find('"', i + 1);
                if (close == std::string::npos)
                    fail_cut(line, "header field " + shown(key) + " has no closing quote");
                value = l.substr(i + 1, close - i - 1);
                i = close + 1;
            } else {
                const std::size_t e = l.find_first_of(" \t", i);
                value = l.substr(i, e == std::string::npos ? e : e - i);
                i = e == std::string::npos ? l.size() : e;
            }
            if (!kv.emplace(key, value).second)
                fail(line, "header field " + shown(key) + " is given twice");
        }
        return kv;
    }

  private:
    std::string source_;
    std::size_t cut_line_ = 0; // 0: the file ends with a newline
};

std::vector<std::string> split(const std::string& s) {
    std::istringstream in(s);
    std::vector<std::string> out;
    for (std::string w; in >> w;)
        out.push_back(w);
    return out;
}

bool blank(const std::string& s) {
    return s.find_first_not_of(" \t\r") == std::string::npos;
}

} // namespace

std::string shown(const std::string& s, std::size_t max_chars) {
    std::string out;
    std::size_t i = 0;
    for (; i < s.size() && out.size() < max_chars; ++i) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        if (c >= 0x20 && c < 0x7f) {
            out += static_cast<char>(c);
        } else {
            char b[8];
            std::snprintf(b, sizeof b, "\\x%02x", c);
            out += b;
        }
    }
    if (i < s.size())
        out += "...";
    return out;
}

double wrapped_angle(double theta) {
    const double a = std::remainder(theta, 2.0 * std::numbers::pi);
    return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

double species_mass_split(const Scene& sc) {
    return sc.masses.m_small * std::sqrt(std::max(1.0, sc.masses.ratio));
}

std::vector<bool> Configuration::knobbed() const {
    std::vector<bool> k;
    for (const ConfiguredGrain& g : grains)
        k.push_back(g.knobs > 0);
    return k;
}

std::vector<double> Configuration::xs() const {
    std::vector<double> v;
    for (const ConfiguredGrain& g : grains)
        v.push_back(g.x);
    return v;
}

std::vector<double> Configuration::ys() const {
    std::vector<double> v;
    for (const ConfiguredGrain& g : grains)
        v.push_back(g.y);
    return v;
}

Configuration configuration_of(const State& st, double mass_split) {
    Configuration c;
    c.box = st.box;
    const RigidBodies& rb = st.bodies;
    std::vector<int> body_at(st.size(), -1); // composite body whose core is this site
    std::vector<bool> knob_site(st.size(), false);
    for (std::size_t b = 0; b < rb.size(); ++b) {
        body_at[rb.first[b]] = static_cast<int>(b);
        for (std::uint32_t k = 1; k < rb.count[b]; ++k)
            knob_site[rb.first[b] + k] = true;
    }
    bool have_offset = false;
    for (std::size_t i = 0; i < st.size(); ++i) {
        if (knob_site[i])
            continue;
        ConfiguredGrain g;
        g.x = st.box.wrap_x(st.xr[i] + st.ux[i]);
        g.y = st.box.wrap_y(st.yr[i] + st.uy[i]);
        g.diameter = st.diameter[i];
        g.mass = 1.0 / st.inv_mass[i];
        if (const int b = body_at[i]; b >= 0) {
            g.theta = wrapped_angle(rb.theta[b]);
            g.knobs = static_cast<int>(rb.count[b]) - 1;
            // Knob 1 sits at body-frame angle 0: its x offset is the offset length itself.
            const double off = rb.ox[i + 1] / g.diameter;
            if (!have_offset) {
                c.knob_offset = off;
                have_offset = true;
            } else if (std::abs(off - c.knob_offset) > 1e-12 * std::max(1.0, off)) {
                throw std::invalid_argument("a configuration file holds one knob offset; body at "
                                            "site " +
                                            std::to_string(i) + " has " + exact_text(off) +
                                            ", not " + exact_text(c.knob_offset));
            }
        }
        g.species.assign(1, g.knobs > 0 ? 'K' : g.mass > mass_split ? 'L' : 'S');
        c.grains.push_back(g);
    }
    return c;
}

std::string format_configuration(const Configuration& c) {
    std::size_t rows = 0;
    for (const ConfiguredGrain& g : c.grains)
        rows += 1 + static_cast<std::size_t>(g.knobs);
    std::string out = std::to_string(rows) + "\n";
    out += "Lattice=\"" + exact_text(c.box.Lx) + " 0 0 0 " + exact_text(c.box.Ly) +
           " 0 0 0 1\" Properties=" + kProperties + " pbc=\"" + xyz_pbc(c.box) + "\" walls=\"" +
           walls_of(c.box) + "\" knob_offset=" + exact_text(c.knob_offset) +
           (std::isfinite(c.time) ? " Time=" + exact_text(c.time) : std::string()) +
           (std::isfinite(c.temperature) ? " Temperature=" + exact_text(c.temperature)
                                         : std::string()) +
           "\n";
    for (const ConfiguredGrain& g : c.grains) {
        const double theta = wrapped_angle(g.theta);
        out += g.species + " " + exact_text(g.x) + " " + exact_text(g.y) + " 0 " +
               exact_text(g.diameter) + " " + exact_text(0.5 * g.diameter) + " " +
               exact_text(g.mass) + " " + exact_text(theta) + " " + std::to_string(g.knobs) + "\n";
        // Its knobs follow as particles of their own, so a viewer draws them: massless, wrapped
        // into a periodic box like the centre.
        for (const KnobRow& k : knob_rows(c, g))
            out += std::string(kKnobSpecies) + " " + exact_text(k.x) + " " + exact_text(k.y) +
                   " 0 " + exact_text(k.diameter) + " " + exact_text(0.5 * k.diameter) + " 0 " +
                   exact_text(theta) + " 0\n";
    }
    return out;
}

void write_configuration(const std::string& path, const Configuration& c) {
    if (!partition::is_root())
        return;
    const std::string text = format_configuration(c);
    AtomicFile f(path);
    f.write(text);
    f.commit();
}

void write_configuration(const std::string& path, const State& st, double mass_split) {
    write_configuration(path, configuration_of(st, mass_split));
}

namespace {

// One grain's row (fields split, count checked).
ConfiguredGrain read_grain_row(const Parser& p, const Configuration& c,
                               const std::vector<std::string>& f, std::size_t ln, bool& wrapped) {
    ConfiguredGrain g;
    g.species = f[0];
    g.x = p.number(f[1], ln, "x");
    g.y = p.number(f[2], ln, "y");
    if (p.number(f[3], ln, "z") != 0.0)
        p.fail(ln, "z must be 0 (a 2D configuration), got " + shown(f[3]));
    g.diameter = p.number(f[4], ln, "diameter");
    const double radius = p.number(f[5], ln, "radius");
    g.mass = p.number(f[6], ln, "mass");
    g.theta = p.number(f[7], ln, "theta");
    const long k = p.integer(f[8], ln, "knobs");
    if (g.diameter <= 0.0)
        p.fail(ln, "diameter must be > 0, got " + shown(f[4]));
    if (!(std::abs(radius - 0.5 * g.diameter) <= kWrittenDigits * g.diameter))
        p.fail(ln, "radius must be half the diameter (" + exact_text(0.5 * g.diameter) + "), got " +
                       shown(f[5]));
    if (g.mass <= 0.0)
        p.fail(ln, "mass must be > 0, got " + shown(f[6]));
    if (k != 0 && k != 3 && k != 6)
        p.fail(ln, "knobs must be 0, 3 or 6, got " + shown(f[8]));
    g.knobs = static_cast<int>(k);
    if (!c.box.periodic_x && !(g.x > 0.0 && g.x < c.box.Lx))
        p.fail(ln,
               "x = " + shown(f[1]) + " lies outside the walls at 0 and " + exact_text(c.box.Lx));
    if (!c.box.periodic_y && !(g.y > 0.0 && g.y < c.box.Ly))
        p.fail(ln,
               "y = " + shown(f[2]) + " lies outside the walls at 0 and " + exact_text(c.box.Ly));
    // grains writes centres wrapped into the box; a file shifted by whole box lengths (ASE,
    // an editor) is the same configuration and is wrapped here. Beyond kMostBoxLengths the
    // wrap would cost digits that place the grain (a millionth of the box's digits at most).
    constexpr double kMostBoxLengths = 1e6;
    const auto wrap = [&](double& v, double L, const std::string& cell, const char* axis) {
        if (!(std::abs(v) <= kMostBoxLengths * L))
            p.fail(ln, std::string(axis) + " = " + cell +
                           " lies more than a million box lengths outside [0, " + exact_text(L) +
                           "): wrap it into the box (ASE: atoms.wrap())");
        if (v < 0.0 || v >= L) {
            v -= L * std::floor(v / L);
            v = v >= L ? 0.0 : v; // -1e-17 wraps to L itself in floating point
            wrapped = true;
        }
    };
    if (c.box.periodic_x)
        wrap(g.x, c.box.Lx, shown(f[1]), "x");
    if (c.box.periodic_y)
        wrap(g.y, c.box.Ly, shown(f[2]), "y");
    return g;
}

// A knob row: for viewers only (the grain's pose places its knobs), so it must sit where that
// pose puts the next knob of the grain before it, with the knob's diameter, mass 0, knobs 0.
void read_knob_row(const Parser& p, const Configuration& c, const std::vector<std::string>& f,
                   std::size_t ln, const std::vector<KnobRow>& due, std::size_t& read) {
    if (read >= due.size())
        p.fail(ln, due.empty() ? "a knob row must follow a grain with knobs (or its other knobs)"
                               : "more knob rows than the " + std::to_string(due.size()) +
                                     " knobs of the grain before them");
    const KnobRow& k = due[read];
    const double x = p.number(f[1], ln, "x"), y = p.number(f[2], ln, "y");
    const double d = p.number(f[4], ln, "diameter"), radius = p.number(f[5], ln, "radius");
    (void)p.number(f[7], ln, "theta");
    if (p.number(f[3], ln, "z") != 0.0 || p.number(f[6], ln, "mass") != 0.0 ||
        p.integer(f[8], ln, "knobs") != 0)
        p.fail(ln, "a knob row has z = 0, mass = 0 and knobs = 0");
    if (!(std::abs(d - k.diameter) <= kWrittenDigits * k.diameter) ||
        !(std::abs(radius - 0.5 * d) <= kWrittenDigits * d))
        p.fail(ln, "a knob's diameter is " + exact_text(k.diameter) + " (radius half of it), got " +
                       shown(f[4]));
    double dx = x - k.x, dy = y - k.y;
    if (c.box.periodic_x)
        dx -= c.box.Lx * std::round(dx / c.box.Lx);
    if (c.box.periodic_y)
        dy -= c.box.Ly * std::round(dy / c.box.Ly);
    const double tol = kWrittenDigits * std::max({1.0, c.box.Lx, c.box.Ly});
    if (!(std::hypot(dx, dy) <= tol))
        p.fail(ln, "knob " + std::to_string(read + 1) + " of the grain before it lies at (" +
                       shown(f[1]) + ", " + shown(f[2]) + "), but that grain's centre, theta and " +
                       "knob_offset put it at (" + exact_text(k.x) + ", " + exact_text(k.y) + ")");
    ++read;
}

// The frame whose count line is lines[at]; `next` gets the line after its last row.
Configuration parse_frame(const Parser& p, const std::vector<std::string>& lines, std::size_t at,
                          std::size_t& next) {
    if (at >= lines.size() || blank(lines[at]))
        p.fail(at + 1, "empty: the first line must be the number of grains");
    const std::vector<std::string> first = split(lines[at]);
    if (first.size() != 1)
        p.fail(at + 1,
               "the first line must be the number of grains alone, got '" + shown(lines[at]) + "'");
    const long n = p.integer(first[0], at + 1, "the number of grains");
    if (n < 1)
        p.fail(at + 1, "the number of grains must be >= 1, got " + shown(first[0]));
    const std::size_t hl = at + 2; // the header's line number
    if (lines.size() < at + 2)
        p.fail_cut(hl, "missing header line (Lattice=..., Properties=..., pbc=...)");
    const auto kv = p.header(lines[at + 1], hl);
    auto need = [&](const char* key) -> const std::string& {
        const auto it = kv.find(key);
        if (it == kv.end())
            p.fail_cut(hl, std::string("header has no ") + key + "=");
        return it->second;
    };
    Configuration c;
    if (const auto t = kv.find("Time"); t != kv.end())
        c.time = p.number(t->second, hl, "Time");
    if (const auto t = kv.find("Temperature"); t != kv.end())
        c.temperature = p.number(t->second, hl, "Temperature");
    const std::vector<std::string> lat = split(need("Lattice"));
    if (lat.size() != 9)
        p.fail_cut(hl, "Lattice must hold 9 numbers (3 cell vectors), got " +
                           std::to_string(lat.size()));
    double m[9];
    for (int k = 0; k < 9; ++k)
        m[k] = p.number(lat[k], hl, "Lattice entry " + std::to_string(k + 1));
    if (m[1] != 0.0 || m[2] != 0.0 || m[3] != 0.0 || m[5] != 0.0 || m[6] != 0.0 || m[7] != 0.0)
        p.fail_cut(hl, "Lattice must be a rectangle (off-diagonal entries 0)");
    if (!(m[0] > 0.0) || !(m[4] > 0.0) || !(m[8] > 0.0))
        p.fail_cut(hl, "Lattice lengths must be > 0");
    c.box.Lx = m[0];
    c.box.Ly = m[4];
    std::string why;
    const std::optional<Columns> cols = columns_of(need("Properties"), why);
    if (!cols)
        p.fail_cut(hl, why + ", got " + shown(need("Properties")));
    const std::vector<std::string> pbc = split(need("pbc"));
    auto flag = [&](const std::string& s) {
        if (s != "T" && s != "F")
            p.fail_cut(hl, "pbc entries must be T or F, got '" + shown(s) + "'");
        return s == "T";
    };
    if (pbc.size() != 3)
        p.fail_cut(hl, "pbc must hold 3 entries, e.g. \"T F F\"");
    c.box.periodic_x = flag(pbc[0]);
    c.box.periodic_y = flag(pbc[1]);
    if (flag(pbc[2]))
        p.fail_cut(hl, "pbc: z is never periodic (a 2D configuration)");
    if (need("walls") != walls_of(c.box))
        p.fail_cut(hl, "walls=\"" + shown(need("walls")) + "\" disagrees with pbc=\"" +
                           shown(need("pbc")) +
                           "\" (walls bound every direction that is not periodic: \"" +
                           walls_of(c.box) + "\")");
    c.knob_offset = p.number(need("knob_offset"), hl, "knob_offset");
    if (c.knob_offset < 0.0)
        p.fail_cut(hl, "knob_offset must be >= 0, got " + shown(need("knob_offset")));

    std::size_t row = at + 2, rows = 0;
    std::vector<KnobRow> knobs_due; // the last grain's knob rows not yet read
    std::size_t knobs_read = 0;
    auto close_grain = [&](std::size_t ln) {
        if (knobs_read > 0 && knobs_read < knobs_due.size())
            p.fail(ln, "grain " + std::to_string(c.grains.size()) + " has " +
                           std::to_string(knobs_due.size()) + " knobs but " +
                           std::to_string(knobs_read) +
                           " knob rows follow it (all of them or none)");
        knobs_due.clear();
        knobs_read = 0;
    };
    for (; row < lines.size() && rows < static_cast<std::size_t>(n); ++row, ++rows) {
        const std::size_t ln = row + 1;
        const std::vector<std::string> all = split(lines[row]);
        if (all.size() != cols->fields)
            p.fail_cut(ln, "expected " + std::to_string(cols->fields) + " fields (" +
                               (cols->fields == kFields
                                    ? std::string("type x y z diameter radius mass theta knobs")
                                    : std::string("as Properties lists them")) +
                               "), got " + std::to_string(all.size()));
        std::vector<std::string> f(kFields); // in grains' order
        for (std::size_t k = 0; k < kFields; ++k)
            f[k] = all[cols->at[k]];
        if (f[0] == kKnobSpecies) {
            read_knob_row(p, c, f, ln, knobs_due, knobs_read);
            continue;
        }
        close_grain(ln);
        bool wrapped = false;
        ConfiguredGrain g = read_grain_row(p, c, f, ln, wrapped);
        c.wrapped += wrapped ? 1 : 0;
        knobs_due = knob_rows(c, g);
        c.grains.push_back(g);
    }
    if (rows < static_cast<std::size_t>(n))
        p.fail(lines.size() + 1, "the count says " + std::to_string(n) + " rows, the file has " +
                                     std::to_string(rows));
    close_grain(row);
    next = row;
    return c;
}

} // namespace

Configuration parse_configuration(const std::string& text, const std::string& source) {
    Parser p(source);
    std::vector<std::string> lines;
    {
        std::istringstream in(text);
        for (std::string l; std::getline(in, l);) {
            if (!l.empty() && l.back() == '\r')
                l.pop_back();
            lines.push_back(l);
        }
    }
    if (!text.empty() && text.back() != '\n')
        p.set_cut_line(lines.size()); // lines are numbered from 1

    // A trajectory is frames one after another, each a whole configuration: every frame is
    // checked, the last is the configuration.
    std::size_t at = 0, frames = 0;
    Configuration c;
    for (;;) {
        std::size_t next = 0;
        c = parse_frame(p, lines, at, next);
        ++frames;
        while (next < lines.size() && blank(lines[next]))
            ++next;
        if (next >= lines.size())
            break;
        if (split(lines[next]).size() != 1) // not a count line: a row too many
            p.fail(next + 1, "more rows than the count of " + std::to_string(c.size()) +
                                 " grains (a next frame starts with its own count line), got '" +
                                 shown(lines[next]) + "'");
        at = next;
    }
    c.frames = frames;
    return c;
}

Configuration read_configuration(const std::string& path) {
    // A regular file only, opened without blocking (a FIFO opened for reading would wait for a
    // writer) and checked again once open, and read up to kMaxConfigurationBytes: a device such
    // as /dev/zero or a file that grows is never read without end.
    const std::string name = shown(path, 200);
    auto refuse = [&](const std::string& why) {
        throw ConfigurationError("cannot read configuration " + name + ": " + why);
    };
    if (path.empty())
        refuse("the path is empty");
    struct stat st = {};
    if (::stat(path.c_str(), &st) != 0)
        refuse(errno == ENOENT ? "no such file" : std::strerror(errno));
    if (S_ISDIR(st.st_mode))
        refuse("it is a directory");
    if (!S_ISREG(st.st_mode))
        refuse("not a regular file (a FIFO, device or socket is never read)");
    const std::string limit = std::to_string(kMaxConfigurationBytes >> 20) + " MiB";
    if (static_cast<std::uint64_t>(st.st_size) > kMaxConfigurationBytes)
        refuse("configuration files are limited to " + limit + ", this one has " +
               std::to_string(st.st_size) + " bytes");
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        refuse(errno == EACCES ? "not readable" : std::strerror(errno));
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
        refuse("not a regular file (a FIFO, device or socket is never read)");
    std::string text;
    char buf[1 << 16];
    for (;;) {
        const ssize_t got = ::read(fd, buf, sizeof buf);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0)
            refuse(std::strerror(errno));
        if (got == 0)
            break;
        text.append(buf, static_cast<std::size_t>(got));
        if (text.size() > kMaxConfigurationBytes) // grew while we read it
            refuse("configuration files are limited to " + limit);
    }
    return parse_configuration(text, path);
}

std::vector<BodySpec> bodies_of(const Configuration& c) {
    std::vector<BodySpec> b(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
        const ConfiguredGrain& g = c.grains[i];
        b[i].x = g.x;
        b[i].y = g.y;
        b[i].theta = g.theta;
        b[i].mass = g.mass;
        b[i].geometry = KnobGeometry{g.knobs, g.diameter, c.knob_offset};
    }
    return b;
}

} // namespace grains
