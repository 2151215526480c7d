#include "io/scene_schema.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "protocols/scene.hpp"

namespace grains {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr SchemaKey str(std::string_view key, std::string_view def, std::string_view meaning,
                        std::span<const std::string_view> allowed = {}) {
    SchemaKey k;
    k.key = key, k.type = KeyType::string, k.str_default = def, k.allowed = allowed;
    k.meaning = meaning;
    return k;
}
constexpr SchemaKey flag(std::string_view key, bool def, std::string_view meaning) {
    SchemaKey k;
    k.key = key, k.type = KeyType::boolean, k.bool_default = def, k.meaning = meaning;
    return k;
}
constexpr SchemaKey integer(std::string_view key, std::int64_t def, std::int64_t lo,
                            std::int64_t hi, std::string_view unit, std::string_view meaning) {
    SchemaKey k;
    k.key = key, k.type = KeyType::integer, k.int_default = def, k.int_lo = lo, k.int_hi = hi;
    k.unit = unit, k.meaning = meaning;
    return k;
}
constexpr SchemaKey number(std::string_view key, double def, Sign sign, std::string_view unit,
                           std::string_view meaning) {
    SchemaKey k;
    k.key = key, k.type = KeyType::number, k.num_default = def, k.sign = sign;
    k.unit = unit, k.meaning = meaning;
    return k;
}
constexpr SchemaKey list(std::string_view key, KeyType type, std::string_view unit,
                         std::string_view meaning) {
    SchemaKey k;
    k.key = key, k.type = type, k.unit = unit, k.meaning = meaning;
    return k;
}

constexpr Sign kPos = Sign::positive, kNonNeg = Sign::non_negative;

constexpr std::string_view kLaws[] = {"linear_spring"};
constexpr std::string_view kBoundaries[] = {"walls", "periodic"};
constexpr std::string_view kPatterns[] = {"uniform", "b", "c", "d", "list"};
constexpr std::string_view kRows[] = {"odd", "even"};
constexpr std::string_view kControls[] = {"all", "single"};
constexpr std::string_view kSpectrumMethods[] = {"auto", "dense", "partial"};
constexpr std::string_view kGainMethods[] = {"md", "linear"};
constexpr std::string_view kSwitchModes[] = {"step", "square"};
constexpr std::string_view kFigureKinds[] = {
    "",       "spectra",     "sweep",      "gain_sweep",  "gain",  "switch",   "switch_sweep",
    "vacf",   "parts",       "band_knobs", "crystallize", "knobs", "packings", "three_port",
    "nkkvst", "knobs_config"};
constexpr std::string_view kEnsembles[] = {"constant_volume", "constant_pressure"};
constexpr std::string_view kCrystallizeMethods[] = {"cooling", "umbrella"};
constexpr std::int64_t kKnobCounts[] = {0, 3, 6};
constexpr std::string_view kFigurePlots[] = {"", "gain_curves", "gain_ratio", "gain_ratio_pon"};

// Units: sigma, eps and the mass unit of docs/model.md; time is sqrt(m sigma^2 / eps).
constexpr SchemaKey kSchema[] = {
    str("name", "scene", "label"),
    str("description", "", "label"),
    str("model.law", "linear_spring", "pair law (the only one so far)", kLaws),
    number("model.eps", 1.0, kPos, "energy", "spring energy scale eps").within(kMinEps, kMaxEps),
    integer("lattice.nx", 6, 1, kMaxLatticeSide, "grains",
            "grains per row (hexagonal; odd rows shifted by sigma/2); nx * ny at most 1e8 "
            "grains and half of the machine's memory at about 2 KiB per grain"),
    integer("lattice.ny", 5, 1, kMaxLatticeSide, "grains",
            "rows; even for lattice.boundary = \"periodic\""),
    number("lattice.sigma", 1.0, kPos, "length", "grain diameter").within(1e-6, 1e6),
    str("lattice.boundary", "walls",
        "\"walls\": periodic x, flat walls at y = 0, Ly; \"periodic\": both directions",
        kBoundaries),
    number("lattice.lx", 0.0, kNonNeg, "length",
           "explicit cell width (0: from the lattice); refused if the lattice does not fit or "
           "above 100 x its width"),
    number("lattice.ly", 0.0, kNonNeg, "length",
           "explicit cell height (0: from the lattice); refused if the lattice does not fit or "
           "above 100 x its height"),
    number("lattice.max_wall_overlap", 1e-12, kNonNeg, "lattice.sigma",
           "allowed initial overlap of a row with a wall"),
    str("masses.pattern", "uniform",
        "\"uniform\", \"b\", \"c\" (random), \"d\" (every light grain caged by heavy ones), "
        "\"list\"; b and d need an even lattice.nx",
        kPatterns),
    number("masses.m_small", 1.0, kPos, "mass", "m_S").within(1e-100, 1e100),
    number("masses.ratio", 1.0, kPos, "", "m_L / m_S").within(1e-8, 1e8),
    integer("masses.n_large", 0, 0, 0, "grains", "pattern c: number of heavy grains")
        .upto(KeyRef::n_grains),
    integer("masses.seed", 1, 0, kMaxInt64, "", "pattern c: shuffle seed"),
    str("masses.alternate_rows", "odd",
        "which rows alternate light/heavy in b and d (the device: \"even\")", kRows),
    list("masses.list", KeyType::numbers, "mass",
         "pattern list: one mass per grain, each in [1e-100, 1e+100]"),
    integer("ports.input_column", 0, 0, 0, "", "port 3: column on the bottom row")
        .upto(KeyRef::nx_minus_1),
    integer("ports.output_column", 0, 0, 0, "", "port 1: column on the top row")
        .upto(KeyRef::nx_minus_1),
    integer("ports.control_column", -1, -1, 0, "", "port 2: column (-1: nx/2)")
        .upto(KeyRef::nx_minus_1),
    integer("ports.control_row", -1, -1, 0, "", "port 2: row (-1: the central row)")
        .upto(KeyRef::ny_minus_1),
    number("pressure.target", 0.0, kNonNeg, "eps / sigma^2",
           "relax to this pressure by inflating grains at fixed box (0: leave at contact); "
           "Delta sigma/sigma = p sigma^2 / (sqrt(3) eps) must lie in [1e-13, 1]"),
    flag("pressure.include_walls", true, "wall contacts in the virial"),
    str("pressure.control", "all",
        "inflate \"all\" grains or the \"single\" control grain to reach the target", kControls),
    number("pressure.control_delta", 0.0, Sign::any, "",
           "then resize the control grain alone by this Delta sigma/sigma and relax")
        .within(-0.5, 0.5, true, true)
        .quiet_range(),
    number("dynamics.dt", 0.0, kNonNeg, "time",
           "time step (0: automatic); refused at or above 2/omega_max, or with "
           "(b/m_min) dt > 2"),
    number("dynamics.dt_safety", 0.1, kPos, "",
           "automatic dt as a fraction of the stability limit (at least 1e-6: below, every run "
           "takes over a million steps per stability time and the step counts of the paper's "
           "runs pass the 1e12-step limit)")
        .within(1e-6, 1.0, false, true)
        .note("a fraction of the stability limit"),
    integer("dynamics.steps_per_period", 256, 8, 1000000, "steps",
            "at least this many steps per drive period (a whole number)"),
    number("dynamics.damping", 0.0, kNonNeg, "mass / time", "b in F = -b v on every grain"),
    number("dynamics.skin", 0.3, kPos, "lattice.sigma",
           "Verlet-list skin (at most 1: a longer one lists quadratically more neighbours, and "
           "the box barostat's largest pressure falls to 0 on the shipped periodic scene from "
           "about 1.5)")
        .within(1e-6, 1.0, false, false)
        .note("units of lattice.sigma"),
    flag("drive.enabled", false, "x_3(t) = x_3^0 + A0 sin(omega0 t) on port 3"),
    number("drive.amplitude", 0.0, kNonNeg, "length", "A0"),
    number("drive.omega", 0.0, kNonNeg, "1 / time", "omega0; > 0 when drive.enabled"),
    flag("drive.hold_y", false, "hold the driven grain's y"),
    number("run.periods", 0.0, kNonNeg, "drive periods",
           "length of `grains run` (needs drive.enabled)"),
    number("run.duration", 0.0, kNonNeg, "time", "length of `grains run` without a drive"),
    integer("run.sample_every", 0, 0, kMaxSteps, "steps", "sampling (0: automatic)"),
    integer("run.trajectory_every", 0, 0, kMaxSteps, "steps",
            "extended-XYZ frames (0: no trajectory)"),
    str("analysis.method", "auto",
        "spectra: \"dense\" (<= 3000 grains in auto), \"partial\" (Spectra, around "
        "analysis.target_omega, which must then be > 0)",
        kSpectrumMethods),
    number("analysis.target_omega", 0.0, kNonNeg, "1 / time", "frequency whose gap is reported")
        .defaults_to(KeyRef::drive_omega),
    number("analysis.gap_threshold", 1.0, kNonNeg, "1 / time",
           "a gap is wider than this; narrower is mode spacing in a band"),
    integer("analysis.partial_modes", 20, 1, 100000, "", "modes Spectra returns around the edges"),
    str("gain.method", "md", "\"md\" or \"linear\" (linear response)", kGainMethods),
    number("gain.periods", 5.9e4, kPos, "drive periods", "omega0 T / 2 pi (paper Appendix A)"),
    integer("gain.sample_every", 1, 1, kMaxSteps, "steps", "Delta: steps between samples"),
    flag("gain.fixed_network", true, "fixed contact list while no contact can change"),
    flag("gain.record", false, "keep the signals (F1(omega), F3(omega) by FFTW)"),
    number("gain.p_off", 0.0, kNonNeg, "eps / sigma^2",
           "> 0: `grains gain` also measures this off pressure; `grains switch` switches to it"),
    str("switch.mode", "step", "\"step\" (on->off and off->on at t*) or \"square\"", kSwitchModes),
    number("switch.before_periods", 2000, kPos, "drive periods", "before t* (the first switch)"),
    number("switch.after_periods", 3000, kPos, "drive periods", "step: after t*"),
    number("switch.half_periods", 1000, kPos, "drive periods", "square wave: Delta t"),
    integer("switch.cycles", 3, 1, 100000, "", "square wave: on/off cycles"),
    number("switch.window_periods", 10, kPos, "drive periods", "sliding DFT window"),
    number("switch.hop_periods", 2, kPos, "drive periods", "sliding DFT hop"),
    list("vacf.k0_per_n", KeyType::numbers, "energy",
         "kinetic energies per grain to run ([1e-10, 1e-8, 1e-6] in the built-in device)")
        .elements(kPos, "energies"),
    number("vacf.duration", 200.0, kPos, "time", "constant-energy MD time per point"),
    integer("vacf.sample_every", 4, 1, kMaxSteps, "steps", "steps between velocity samples"),
    integer("vacf.seed", 1, 0, kMaxInt64, "", "mode-sign seed"),
    integer("band_knobs.n_knobbed", 9, 0, 1000000, "grains",
            "band_knobs: grains with knobs (given the light mass m_S; the rest m_L); at most the "
            "number of grains"),
    integer("band_knobs.configurations", 50, 1, 100000, "", "band_knobs: placements per N_kk"),
    integer(
        "band_knobs.nkk_max", 12, 0, 100000, "pairs",
        "band_knobs: N_kk from 0 to this (values no placement reaches are reported and skipped)"),
    list("band_knobs.ratios", KeyType::numbers, "",
         "band_knobs: mass ratios m_L / m_S, one curve each")
        .elements(kPos, "ratios"),
    integer("band_knobs.seed", 1, 0, kMaxInt64, "",
            "band_knobs: seed of the placements' uniform draws"),
    integer("knobs.n", 3, 0, 6, "knobs",
            "knobs per knobbed grain (the knobs sit 2 pi / n apart; only these three counts are "
            "built: model/knobbed_body.hpp)")
        .only(kKnobCounts),
    integer("knobs.count", 9, 0, 1000000, "grains",
            "knobbed grains, chosen at random per initial condition; at most the number of grains"),
    number("knobs.offset", 0.5, kNonNeg, "sigma",
           "knob centre to grain centre (0.5: on the core's perimeter); between walls a long knob "
           "(offset + knob radius beyond the outer rows' room) is turned clear of the walls, "
           "which needs knobs.n = 3: with 6 knobs the reach must fit (refused naming the limit)")
        .within(0.0, 1.0),
    number(
        "knobs.inertia", 0.0, kNonNeg, "mass * length^2",
        "moment of inertia of a knobbed grain (knobs massless); 0: m sigma^2 / 8, a uniform core; "
        "crystallize: at least 1/100 of m sigma^2 / 8 of the lightest grain (the spin sets the "
        "time step)"),
    integer("crystallize.initial_conditions", 4, 1, 100000, "", "crystallize: independent runs"),
    integer("crystallize.seed", 1, 0, kMaxInt64, "",
            "crystallize: seed of the knob choice, orientations and velocities (stream per IC)"),
    number("crystallize.start_temperature", 1e-3, kPos, "eps",
           "crystallize: temperature of the initial thermal velocities; at most what the time "
           "step resolves (a grain 5 thermal widths fast moves < sigma / 50 per step) and, "
           "between walls, eps / 40 (a tenth of the wall's barrier eps / 4)"),
    number("crystallize.melt_time", 500.0, kNonNeg, "time",
           "crystallize: constant-energy time before the damping is switched on (the liquid)"),
    number("crystallize.damping", 0.05, kPos, "mass / time",
           "crystallize: damping b on translation while cooling (paper 0.05)"),
    number("crystallize.rotational_damping", -1.0, Sign::any, "mass * length^2 / time",
           "crystallize: damping of the spin while cooling; < 0: the same number as "
           "crystallize.damping"),
    number("crystallize.stop_temperature", 1e-6, kPos, "eps",
           "crystallize: cooling stops once the kinetic temperature falls below this"),
    number("crystallize.max_time", 5000.0, kPos, "time",
           "crystallize: budget of simulated time after the melt; a run that reaches it stops "
           "and says so"),
    integer("crystallize.sample_every", 200, 1, kMaxSteps, "steps",
            "crystallize: steps between N_kk / T samples"),
    str("crystallize.ensemble", "constant_volume",
        "crystallize: \"constant_volume\" or \"constant_pressure\" (periodic box: box barostat; "
        "walls: the top-wall piston), melt and cooling alike",
        kEnsembles),
    number("crystallize.pressure", 0.0, kNonNeg, "eps / sigma^2",
           "crystallize: target pressure (kinetic term included); > 0 with constant_pressure; at "
           "most a limit from the scene's box, refused naming it: periodic, the pressure at which "
           "the cores' hexagonal packing, neighbours sigma / (1 + p sigma^2 / (sqrt(3) eps)) "
           "apart, would shrink the box's shorter side below 1.2 x 2 (sigma + skin) (the 1.2 for "
           "the barostat's "
           "overshoot); walls (the "
           "piston), eps lattice.nx / (8 sigma Lx), an eighth of the largest mirror-ghost wall "
           "force eps / sigma per grain of a row (scenes/crystallize_pressure.toml: 1.04, "
           "scenes/crystallize.toml: 0.107)"),
    number("crystallize.barostat_mass", 0.0, kNonNeg, "mass / area^2 (piston: mass)",
           "crystallize: barostat or piston mass; 0: the engine's default (M / A, piston M); "
           "else at least 1/100 of it (a lighter one rings past the step once the packing "
           "stiffens)"),
    number("crystallize.barostat_damping", -1.0, Sign::any, "mass / (area^2 time)",
           "crystallize: barostat or piston damping; < 0: the engine's default (critical)"),
    number("crystallize.pressure_tolerance", 0.02, kPos, "1",
           "crystallize: at constant pressure a run ends cold only once the measured pressure (the "
           "piston's wall force / Lx, or the box barostat's) is within this fraction of the target")
        .within(1e-6, 1.0),
    str("crystallize.method", "cooling",
        "crystallize: \"cooling\" (one damped trajectory per initial condition) or "
        "\"umbrella\" (crystallize.copies trajectories per round, the first to lower N_kk/N "
        "by crystallize.delta_n wins)",
        kCrystallizeMethods),
    integer("crystallize.copies", 4, 1, 10000, "trajectories",
            "crystallize: umbrella sampling's N_c, trajectories per round"),
    number("crystallize.delta_n", 0.01, kPos, "",
           "crystallize: umbrella sampling's drop of N_kk/N that ends a round (paper 0.01); "
           "rounds at most ceil(1 / delta_n); a round needs at least one pair fewer")
        .within(1e-4, 1.0),
    number("crystallize.round_time", 200.0, kPos, "time",
           "crystallize: umbrella sampling's simulated-time budget per round; a round with no "
           "crossing within it ends the run and says so"),
    integer("crystallize.watch_every", 20, 1, kMaxSteps, "steps",
            "crystallize: umbrella sampling's steps between checks of N_kk (the crossing)"),
    list("crystallize.snapshot_nkk", KeyType::numbers, "pairs",
         "crystallize: N_kk values whose nearest cooled configurations are kept: under "
         "'snapshots' in summary.json (grains crystallize), in snapshots.json and "
         "knobs_config_K.xyz (grains figure Knobs_config; at most 8)")
        .elements(kNonNeg, "pair counts"),
    str("figure.kind", "", "`grains figure`: what the figure scene draws (\"\": not a figure)",
        kFigureKinds),
    list("figure.variants", KeyType::string_lists, "",
         "spectra, packings, three_port: per curve or drawing, a list of key=value overrides"),
    list("figure.labels", KeyType::strings, "",
         "per curve, its label (spectra: one per figure.variants entry)"),
    str("figure.over", "", "sweep: the key to vary (needed with figure.values for \"sweep\")"),
    str("figure.values", "", "sweep: its values, \"1,2,3\" or \"a:b:n[:log]\""),
    list("figure.lines", KeyType::numbers, "1 / time", "horizontal guide lines (frequencies)"),
    list("figure.parts", KeyType::strings, "", "parts: other figure scenes to run"),
    str("figure.title", "", "title"),
    str("figure.plot", "", "plot kind to draw with instead of the kind's default", kFigurePlots),
    list("figure.p_on", KeyType::numbers, "eps / sigma^2",
         "gain_ratio_pon plots: on pressures taken from the first curve"),
    list("figure.expect_refused", KeyType::strings, "",
         "labels (from figure.labels) of curves whose refusal is the documented result (shown "
         "as refused, not a failure)"),
};

std::string fmt(double v) {
    std::ostringstream o;
    o.precision(12);
    o << v;
    return o.str();
}

// Limits are round numbers: six digits show them as written (1e+06, not 1000000).
std::string fmt_bound(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}

std::string type_name(const toml::node& n) {
    std::ostringstream o;
    o << n.type();
    return o.str();
}

std::string ref_name(KeyRef r) {
    switch (r) {
    case KeyRef::nx_minus_1:
        return "lattice.nx - 1";
    case KeyRef::ny_minus_1:
        return "lattice.ny - 1";
    case KeyRef::n_grains:
        return "lattice.nx * lattice.ny";
    case KeyRef::drive_omega:
        return "drive.omega";
    case KeyRef::none:
        break;
    }
    return "";
}

// "must lie in [lo, hi]", "must be < hi", ...: the words of a number's range.
std::string range_words(const SchemaKey& k) {
    if (k.lo == -kInf)
        return std::string("must be ") + (k.hi_open ? "< " : "<= ") + fmt_bound(k.hi);
    if (k.hi == kInf)
        return std::string("must be ") + (k.lo_open ? "> " : ">= ") + fmt_bound(k.lo);
    return std::string("must lie in ") + (k.lo_open ? "(" : "[") + fmt_bound(k.lo) + ", " +
           fmt_bound(k.hi) + (k.hi_open ? ")" : "]");
}

// An integer limit as text: the largest 64-bit one as 2^63 - 1 (a message shows no number
// beyond 2^53, where doubles stop counting every integer).
std::string int_text(std::int64_t v) {
    return v == std::numeric_limits<std::int64_t>::max() ? "2^63 - 1" : std::to_string(v);
}

std::string sign_words(Sign s) {
    return s == Sign::positive ? "> 0" : s == Sign::non_negative ? ">= 0" : "";
}

bool sign_holds(Sign s, double v) {
    if (s == Sign::positive)
        return v > 0.0 && std::isfinite(v);
    if (s == Sign::non_negative)
        return v >= 0.0 && std::isfinite(v);
    return std::isfinite(v); // no key takes NaN or an infinity
}

std::string quoted_list(std::span<const std::string_view> allowed) {
    std::string list;
    for (const std::string_view a : allowed) {
        if (!list.empty())
            list += ", ";
        list += '"';
        list += a;
        list += '"';
    }
    return list;
}

} // namespace

std::span<const SchemaKey> scene_schema() {
    return kSchema;
}

const SchemaKey* find_schema_key(std::string_view key) {
    for (const SchemaKey& k : kSchema)
        if (k.key == key)
            return &k;
    return nullptr;
}

std::string type_text(const SchemaKey& k) {
    switch (k.type) {
    case KeyType::string:
        return "string";
    case KeyType::boolean:
        return "boolean";
    case KeyType::integer:
        return "integer";
    case KeyType::number:
        return "number";
    case KeyType::numbers:
        return "array of numbers";
    case KeyType::strings:
        return "array of strings";
    case KeyType::string_lists:
        return "array of arrays of strings";
    }
    return "";
}

std::string default_text(const SchemaKey& k) {
    if (k.default_ref != KeyRef::none)
        return ref_name(k.default_ref);
    switch (k.type) {
    case KeyType::string:
        return "\"" + std::string(k.str_default) + "\"";
    case KeyType::boolean:
        return k.bool_default ? "true" : "false";
    case KeyType::integer:
        return std::to_string(k.int_default);
    case KeyType::number:
        return fmt(k.num_default);
    default:
        return "[]";
    }
}

std::string limits_text(const SchemaKey& k) {
    switch (k.type) {
    case KeyType::string:
        return k.allowed.empty() ? "" : "one of " + quoted_list(k.allowed);
    case KeyType::integer:
        if (!k.int_allowed.empty()) {
            std::string list;
            for (const std::int64_t v : k.int_allowed)
                list += (list.empty() ? "" : ", ") + std::to_string(v);
            return "one of " + list;
        }
        return "[" + int_text(k.int_lo) + ", " +
               (k.hi_ref != KeyRef::none ? ref_name(k.hi_ref) : int_text(k.int_hi)) + "]";
    case KeyType::number: {
        // The sign check narrows the range's open lower end: (0, 1) rather than "> 0; < 1".
        SchemaKey r = k;
        if (k.sign != Sign::any && k.lo == -kInf)
            r.lo = 0.0, r.lo_open = k.sign == Sign::positive;
        if (r.lo != -kInf && r.hi != kInf)
            return range_words(r).substr(std::string("must lie ").size());
        return k.sign == Sign::any ? "finite" : sign_words(k.sign) + ", finite";
    }
    case KeyType::numbers:
        return k.sign == Sign::any ? "each finite" : "each " + sign_words(k.sign) + ", finite";
    default:
        return "";
    }
}

std::string schema_markdown() {
    auto cell = [](std::string s) {
        std::string out;
        for (char c : s)
            out += c == '|' ? std::string("\\|") : std::string(1, c);
        return out;
    };
    std::string md = "| key | type | default | limits | unit | meaning |\n"
                     "|---|---|---|---|---|---|\n";
    for (const SchemaKey& k : kSchema)
        md += "| `" + std::string(k.key) + "` | " + type_text(k) + " | " + cell(default_text(k)) +
              " | " + cell(limits_text(k)) + " | " + cell(std::string(k.unit)) + " | " +
              cell(std::string(k.meaning)) + " |\n";
    return md;
}

// ---- SchemaReader ----

void SchemaReader::fail(const std::string& key, const std::string& what) const {
    throw SceneError(source_ + ": key '" + key + "' " + what);
}

const SchemaKey& SchemaReader::entry(std::string_view key, KeyType type) const {
    const SchemaKey* k = find_schema_key(key);
    if (!k || k->type != type)
        throw std::logic_error("scene key '" + std::string(key) +
                               "' is read with a type its schema entry does not have");
    return *k;
}

toml::node* SchemaReader::find(const std::string& key) {
    used_.insert(key);
    toml::node* cur = &root_;
    std::size_t start = 0;
    for (;;) {
        const std::size_t dot = key.find('.', start);
        const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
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

template <class V> void SchemaReader::put(const std::string& key, V v) {
    toml::table* t = &root_;
    std::size_t start = 0;
    for (;;) {
        const std::size_t dot = key.find('.', start);
        if (dot == std::string::npos) {
            t->insert_or_assign(key.substr(start), std::move(v));
            return;
        }
        const std::string part = key.substr(start, dot - start);
        auto [it, ok] = t->insert(part, toml::table{});
        (void)ok;
        t = it->second.as_table();
        start = dot + 1;
    }
}

// Bounds that are other keys' values: those keys were read (and filled in) before.
std::int64_t SchemaReader::ref_int(KeyRef r) const {
    const std::int64_t nx = root_.at_path("lattice.nx").value<std::int64_t>().value_or(0);
    const std::int64_t ny = root_.at_path("lattice.ny").value<std::int64_t>().value_or(0);
    switch (r) {
    case KeyRef::nx_minus_1:
        return nx - 1;
    case KeyRef::ny_minus_1:
        return ny - 1;
    case KeyRef::n_grains:
        return nx * ny;
    default:
        throw std::logic_error("not an integer key reference");
    }
}

double SchemaReader::ref_number(KeyRef r) const {
    if (r != KeyRef::drive_omega)
        throw std::logic_error("not a number key reference");
    return root_.at_path("drive.omega").value<double>().value_or(0.0);
}

std::string SchemaReader::string(std::string_view key_) {
    const SchemaKey& k = entry(key_, KeyType::string);
    const std::string key(key_);
    toml::node* n = find(key);
    std::string v(k.str_default);
    if (!n)
        put(key, v);
    else if (n->is_string())
        v = *n->value<std::string>();
    else
        fail(key, "must be a string, got " + type_name(*n));
    if (!k.allowed.empty() && std::find(k.allowed.begin(), k.allowed.end(), v) == k.allowed.end())
        fail(key, "must be one of " + quoted_list(k.allowed) + ", got \"" + v + "\"");
    return v;
}

bool SchemaReader::boolean(std::string_view key_) {
    const SchemaKey& k = entry(key_, KeyType::boolean);
    const std::string key(key_);
    toml::node* n = find(key);
    if (!n) {
        put(key, k.bool_default);
        return k.bool_default;
    }
    if (n->is_boolean())
        return *n->value<bool>();
    fail(key, "must be true or false, got " + type_name(*n));
}

// Checked on the 64-bit value before any narrowing.
std::int64_t SchemaReader::integer(std::string_view key_) {
    const SchemaKey& k = entry(key_, KeyType::integer);
    const std::string key(key_);
    toml::node* n = find(key);
    std::int64_t v = k.int_default;
    if (!n)
        put(key, v);
    else if (n->is_integer())
        v = *n->value<std::int64_t>();
    else
        fail(key, "must be an integer, got " + type_name(*n));
    const std::int64_t hi = k.hi_ref != KeyRef::none ? ref_int(k.hi_ref) : k.int_hi;
    if (v < k.int_lo || v > hi)
        fail(key, "must be an integer in [" + int_text(k.int_lo) + ", " + int_text(hi) + "], got " +
                      std::to_string(v));
    if (!k.int_allowed.empty() &&
        std::find(k.int_allowed.begin(), k.int_allowed.end(), v) == k.int_allowed.end())
        fail(key, "must be one of " + limits_text(k).substr(std::string("one of ").size()) +
                      ", got " + std::to_string(v));
    return v;
}

double SchemaReader::number(std::string_view key_) {
    const SchemaKey& k = entry(key_, KeyType::number);
    const std::string key(key_);
    toml::node* n = find(key);
    double v = 0.0;
    if (!n) {
        v = k.default_ref != KeyRef::none ? ref_number(k.default_ref) : k.num_default;
        put(key, v);
    } else if (auto x = n->value<double>(); x && (n->is_floating_point() || n->is_integer())) {
        v = *x;
    } else {
        fail(key, "must be a number, got " + type_name(*n));
    }
    if (!sign_holds(k.sign, v))
        fail(key, k.sign == Sign::any
                      ? "must be finite, got " + fmt(v)
                      : "must be " + sign_words(k.sign) + " and finite, got " + fmt(v));
    if (k.has_range()) {
        const bool above = k.lo_open ? v > k.lo : v >= k.lo;
        const bool below = k.hi_open ? v < k.hi : v <= k.hi;
        if (!(above && below))
            fail(key, range_words(k) +
                          (k.range_note.empty() ? "" : " (" + std::string(k.range_note) + ")") +
                          (k.range_says_got ? ", got " + fmt(v) : ""));
    }
    return v;
}

std::vector<double> SchemaReader::numbers(std::string_view key_) {
    const SchemaKey& k = entry(key_, KeyType::numbers);
    const std::string key(key_);
    toml::node* n = find(key);
    std::vector<double> out;
    if (!n) {
        put(key, toml::array{});
        return out;
    }
    const toml::array* a = n->as_array();
    if (!a)
        fail(key, "must be an array of numbers, got " + type_name(*n));
    for (const toml::node& e : *a) {
        if (!(e.is_floating_point() || e.is_integer()))
            fail(key, "must be an array of numbers, got an element of type " + type_name(e));
        out.push_back(*e.value<double>());
    }
    for (double v : out)
        if (!sign_holds(k.sign, v))
            fail(key, "must hold " + std::string(k.element_noun) + " " +
                          (k.sign == Sign::any ? "" : sign_words(k.sign) + " and ") +
                          "finite, got " + fmt(v));
    return out;
}

std::vector<std::string> SchemaReader::strings(std::string_view key_) {
    entry(key_, KeyType::strings);
    const std::string key(key_);
    toml::node* n = find(key);
    std::vector<std::string> out;
    if (!n) {
        put(key, toml::array{});
        return out;
    }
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

std::vector<std::vector<std::string>> SchemaReader::string_lists(std::string_view key_) {
    entry(key_, KeyType::string_lists);
    const std::string key(key_);
    toml::node* n = find(key);
    std::vector<std::vector<std::string>> out;
    if (!n) {
        put(key, toml::array{});
        return out;
    }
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

namespace {

// Edit distance (insertions, deletions, substitutions) between two keys.
std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j)
        row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diag = up;
        }
    }
    return row[b.size()];
}

} // namespace

// "; did you mean 'masses.ratio'?": the schema's keys nearest an unknown one (within a third of
// its length, or sharing its last part), at most three.
std::string nearest_keys(const std::string& key) {
    const std::string last = key.substr(key.rfind('.') + 1);
    std::vector<std::pair<std::size_t, std::string_view>> near;
    for (const SchemaKey& k : kSchema) {
        const std::string_view name = k.key;
        const std::size_t d = edit_distance(key, name);
        const std::string_view klast = name.substr(name.rfind('.') + 1);
        const bool shares =
            std::min(klast.size(), last.size()) >= 4 &&
            (last.find(klast) != std::string::npos || klast.find(last) != std::string_view::npos);
        if (d <= std::max<std::size_t>(2, key.size() / 3) || shares)
            near.emplace_back(d, name);
    }
    std::sort(near.begin(), near.end());
    std::string out;
    for (std::size_t i = 0; i < near.size() && i < 3; ++i)
        out += (i == 0 ? "; did you mean '" : ", '") + std::string(near[i].second) + "'";
    return out.empty() ? "; docs/scenes.md lists the keys" : out + "?";
}

void SchemaReader::reject_unknown() const {
    for (const SchemaKey& k : kSchema)
        if (!used_.count(k.key))
            throw std::logic_error("the scene loader never reads schema key '" +
                                   std::string(k.key) + "'");
    std::function<void(const toml::table&, const std::string&)> walk =
        [&](const toml::table& t, const std::string& prefix) {
            for (const auto& [k, v] : t) {
                const std::string key =
                    prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
                if (const toml::table* sub = v.as_table())
                    walk(*sub, key);
                else if (!find_schema_key(key))
                    throw SceneError(source_ + ": unknown key '" + key + "'" + nearest_keys(key));
            }
        };
    walk(root_, "");
}

} // namespace grains
