#include "io/scene_schema.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <type_traits>
#include <utility>

#include "io/figure_axes.hpp"
#include "protocols/number_text.hpp"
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

// Every pair law's name, from the engine's list (model/pair_law.hpp).
constexpr auto kLaws = []<std::size_t... I>(std::index_sequence<I...>) {
    return std::array<std::string_view, kPairLawCount>{
        std::string_view(std::tuple_element_t<I, PairLawTypes>::name)...};
}
(std::make_index_sequence<kPairLawCount>{});
constexpr std::string_view kBoundaries[] = {"walls", "periodic"};
constexpr std::string_view kPatterns[] = {"uniform", "b", "c", "d", "list"};
constexpr std::string_view kRows[] = {"odd", "even"};
constexpr std::string_view kControls[] = {"all", "single"};
constexpr std::string_view kSpectrumMethods[] = {"auto", "dense", "partial"};
constexpr std::string_view kGainMethods[] = {"md", "linear"};
constexpr std::string_view kSwitchModes[] = {"step", "square"};
constexpr std::string_view kFigureKinds[] = {"",
                                             "spectra",
                                             "sweep",
                                             "gain_sweep",
                                             "gain",
                                             "switch",
                                             "switch_sweep",
                                             "vacf",
                                             "parts",
                                             "band_knobs",
                                             "crystallize",
                                             "knobs",
                                             "packings",
                                             "three_port",
                                             "nkkvst",
                                             "nkkvst_protocols",
                                             "knobs_config"};
constexpr std::string_view kEnsembles[] = {"constant_volume", "constant_pressure"};
constexpr std::string_view kCrystallizeMethods[] = {"cooling", "umbrella"};
constexpr std::string_view kSelections[] = {"instantaneous", "persistent", "inherent"};
constexpr std::string_view kThermostats[] = {"bussi", "langevin"};
constexpr std::int64_t kKnobCounts[] = {0, 3, 6};
constexpr std::string_view kFigurePlots[] = {"", "gain_curves", "gain_ratio", "gain_ratio_pon"};

// Where a key's value goes: the Scene field, converted from the reader's type.
template <class T> T read_as(SchemaReader& rd, std::string_view k) {
    if constexpr (std::is_same_v<T, std::string>)
        return rd.string(k);
    else if constexpr (std::is_same_v<T, bool>)
        return rd.boolean(k);
    else if constexpr (std::is_integral_v<T>)
        return static_cast<T>(rd.integer(k));
    else if constexpr (std::is_same_v<T, double>)
        return rd.number(k);
    else if constexpr (std::is_same_v<T, std::vector<double>>)
        return rd.numbers(k);
    else if constexpr (std::is_same_v<T, std::vector<std::string>>)
        return rd.strings(k);
    else
        return rd.string_lists(k);
}
template <auto Field> void top(Scene& sc, SchemaReader& rd, std::string_view k) {
    auto& f = sc.*Field;
    f = read_as<std::remove_reference_t<decltype(f)>>(rd, k);
}
template <auto Part, auto Field> void part(Scene& sc, SchemaReader& rd, std::string_view k) {
    auto& f = (sc.*Part).*Field;
    f = read_as<std::remove_reference_t<decltype(f)>>(rd, k);
}
// An enum field from a string row whose choices list its values in the enum's order (the row
// has refused any other string before this runs).
template <auto Part, auto Field, const auto& Choices>
void choice_part(Scene& sc, SchemaReader& rd, std::string_view k) {
    auto& f = (sc.*Part).*Field;
    const std::string v = rd.string(k);
    for (std::size_t i = 0; i < std::size(Choices); ++i)
        if (Choices[i] == v)
            f = static_cast<std::remove_reference_t<decltype(f)>>(i);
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

// The checks that tie a key to those before it, run right after it is stored (so the first
// error of a scene is the first in reading order).
void check_memory_of(Scene& sc, SchemaReader& rd) {
    check_memory(rd, static_cast<std::int64_t>(sc.lattice.nx) * sc.lattice.ny);
}

void periodic_rows_even(Scene& sc, SchemaReader& rd) {
    if (!sc.lattice.walls && sc.lattice.ny % 2 != 0)
        rd.fail("lattice.ny", "must be even for a fully periodic hexagonal lattice, got " +
                                  std::to_string(sc.lattice.ny));
}

void cell_width_fits(Scene& sc, SchemaReader& rd) {
    // A cell far larger than the lattice only loses the overlaps in the coordinates' rounding.
    if (sc.lx > 100.0 * sc.lattice.nx * sc.lattice.sigma)
        rd.fail("lattice.lx", "= " + number_text12(sc.lx) + " is above 100 x the lattice width " +
                                  number_text12(sc.lattice.nx * sc.lattice.sigma));
}

void cell_height_fits(Scene& sc, SchemaReader& rd) {
    if (sc.ly > 100.0 * (sc.lattice.ny + 1) * sc.lattice.sigma)
        rd.fail("lattice.ly", "= " + number_text12(sc.ly) + " is above 100 x the lattice height " +
                                  number_text12((sc.lattice.ny + 1) * sc.lattice.sigma));
}

// Both sides after both are read (a bad lattice.ly is reported before a too wide lx).
void cell_fits(Scene& sc, SchemaReader& rd) {
    cell_width_fits(sc, rd);
    cell_height_fits(sc, rd);
}

void masses_fit_lattice(Scene& sc, SchemaReader& rd) {
    const std::int64_t n = static_cast<std::int64_t>(sc.lattice.nx) * sc.lattice.ny;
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
}

void pressure_reachable(Scene& sc, SchemaReader& rd) {
    if (sc.pressure.target > 0.0) {
        // p ~ sqrt(3) Delta eps / sigma^2 for the linear law: inflation stops at Delta = 1
        // (relax_to_pressure), and a Delta below 1e-13 is lost in the rounding of the
        // coordinates. Both bounds stay in these terms for every law: Delta <= 1 is p <= sqrt(3)
        // eps/sigma^2 for the Hertzian law too, and below the lower bound the contact forces fall
        // under the relaxation's force floor (1e-15 eps/sigma), whatever Delta the law needs.
        const double unit = sc.law.eps / (sc.lattice.sigma * sc.lattice.sigma);
        const double delta = sc.pressure.target / (std::sqrt(3.0) * unit);
        if (delta > 1.0)
            rd.fail("pressure.target",
                    "= " + number_text12(sc.pressure.target) +
                        " is not reached by inflating the grains: Delta sigma/sigma <= 1 puts p "
                        "below sqrt(3) eps/sigma^2 = " +
                        number_text12(std::sqrt(3.0) * unit) +
                        " (model.eps, lattice.sigma), a bound from the spring law alone; a "
                        "packing reaches less (the device about 0.45 eps/sigma^2; a target under "
                        "this bound and above that is refused naming the last pressure reached)");
        if (delta < 1e-13)
            rd.fail("pressure.target",
                    "= " + number_text12(sc.pressure.target) +
                        " asks for Delta sigma/sigma = " + number_text12(delta) +
                        ", below 1e-13 (rounding of the coordinates): use pressure.target >= " +
                        number_text(1e-13 * std::sqrt(3.0) * unit * (1.0 + 1e-5)) +
                        " at this model.eps and lattice.sigma");
    }
}

void drive_has_omega(Scene& sc, SchemaReader& rd) {
    if (sc.drive.enabled && !(sc.drive.omega > 0.0))
        rd.fail("drive.omega",
                "must be > 0 when drive.enabled, got " + number_text12(sc.drive.omega));
}

void periods_need_drive(Scene& sc, SchemaReader& rd) {
    if (sc.run.periods > 0.0 && !sc.drive.enabled)
        rd.fail("run.periods", "needs a drive (drive.enabled = true); use run.duration");
}

void partial_has_target(Scene& sc, SchemaReader& rd) {
    if (sc.analysis.method == "partial" && !(sc.analysis.target_omega > 0.0))
        rd.fail("analysis.target_omega", "must be > 0 for analysis.method = \"partial\"");
}

void figure_is_whole(Scene& sc, SchemaReader& rd) {
    for (const std::string& l : sc.figure.expect_refused)
        if (std::find(sc.figure.labels.begin(), sc.figure.labels.end(), l) ==
            sc.figure.labels.end())
            rd.fail("figure.expect_refused", "names '" + l + "', which is not in figure.labels");
    if (sc.figure.kind == "spectra" && sc.figure.labels.size() != sc.figure.variants.size())
        rd.fail("figure.labels", "must have one label per entry of figure.variants");
    if (sc.figure.kind == "nkkvst_protocols" &&
        (sc.figure.grid.empty() ||
         std::any_of(sc.figure.grid.begin(), sc.figure.grid.end(),
                     [](const std::vector<std::string>& a) { return a.empty(); })))
        rd.fail("figure.grid", "needs at least one list, none of them empty, for figure.kind = "
                               "\"nkkvst_protocols\"");
    if (sc.figure.kind == "sweep" && (sc.figure.over.empty() || sc.figure.values.empty()))
        rd.fail("figure.over", "and figure.values are needed for figure.kind = \"sweep\"");
    // A plot kind draws particular columns: one that does not fit the data is refused here,
    // before anything runs (gain_ratio on an omega sweep would draw every point at x = 0).
    const std::string& plot = sc.figure.plot;
    const bool figure = !sc.figure.kind.empty(); // figure.* of a plain scene are not run
    if (figure && !plot.empty() && sc.figure.kind != "gain_sweep")
        rd.fail("figure.plot", "= \"" + plot + "\" draws gain sweeps: it needs figure.kind = " +
                                   "\"gain_sweep\", got \"" + sc.figure.kind + "\"");
    if (figure && (plot == "gain_ratio" || plot == "gain_ratio_pon") &&
        sc.figure.over != "pressure.target")
        rd.fail("figure.plot", "= \"" + plot +
                                   "\" draws G(p_on) / G(p_off) against (p_on - p_off) / p_on of "
                                   "the swept pressures: it needs figure.over = "
                                   "\"pressure.target\", got \"" +
                                   sc.figure.over + "\"");
}

// Units: sigma, eps and the mass unit of docs/model.md; time is sqrt(m sigma^2 / eps).
constexpr SchemaKey kSchema[] = {
    str("name", "scene", "label").into(top<&Scene::name>),
    str("description", "", "label").into(top<&Scene::description>),
    str("model.law", "linear_spring",
        "pair law: linear_spring U = (eps/2)(1 - r/s)^2, hertzian U = (2 eps/5)(1 - r/s)^(5/2) "
        "(docs/model.md)",
        kLaws)
        .into([](Scene& sc, SchemaReader& rd, std::string_view k) {
            sc.law.kind = PairLaw::named(rd.string(k), sc.law.eps).kind;
        }),
    number("model.eps", 1.0, kPos, "energy", "spring energy scale eps")
        .within(kMinEps, kMaxEps)
        .sym(R"(spring energy $\epsilon$)")
        .into(part<&Scene::law, &PairLaw::eps>),
    integer("lattice.nx", 6, 1, kMaxLatticeSide, "grains",
            "grains per row (hexagonal; odd rows shifted by sigma/2); nx * ny at most 1e8 "
            "grains and half of the machine's memory at about 2 KiB per grain")
        .sym(R"(grains per row $n_x$)")
        .into(part<&Scene::lattice, &LatticeSpec::nx>),
    integer("lattice.ny", 5, 1, kMaxLatticeSide, "grains",
            "rows; even for lattice.boundary = \"periodic\"")
        .sym(R"(rows $n_y$)")
        .into(part<&Scene::lattice, &LatticeSpec::ny>)
        .then(check_memory_of),
    number("lattice.sigma", 1.0, kPos, "length", "grain diameter")
        .within(1e-6, 1e6)
        .sym(R"(grain diameter $\sigma$)")
        .into(part<&Scene::lattice, &LatticeSpec::sigma>),
    str("lattice.boundary", "walls",
        "\"walls\": periodic x, flat walls at y = 0, Ly; \"periodic\": both directions",
        kBoundaries)
        .into([](Scene& sc, SchemaReader& rd, std::string_view k) {
            sc.lattice.walls = rd.string(k) == "walls";
        })
        .then(periodic_rows_even),
    number("lattice.lx", 0.0, kNonNeg, "length",
           "explicit cell width (0: from the lattice); refused if the lattice does not fit or "
           "above 100 x its width")
        .sym(R"(cell width $L_x$)")
        .into(top<&Scene::lx>),
    number("lattice.ly", 0.0, kNonNeg, "length",
           "explicit cell height (0: from the lattice); refused if the lattice does not fit or "
           "above 100 x its height")
        .sym(R"(cell height $L_y$)")
        .into(top<&Scene::ly>)
        .then(cell_fits),
    number("lattice.max_wall_overlap", 1e-12, kNonNeg, "lattice.sigma",
           "allowed initial overlap of a row with a wall")
        .into(top<&Scene::max_wall_overlap>),
    str("masses.pattern", "uniform",
        "\"uniform\", \"b\", \"c\" (random), \"d\" (every light grain caged by heavy ones), "
        "\"list\"; b and d need an even lattice.nx",
        kPatterns)
        .into([](Scene& sc, SchemaReader& rd, std::string_view k) {
            sc.masses.pattern = pattern_of(rd.string(k));
        }),
    number("masses.m_small", 1.0, kPos, "mass", "m_S")
        .within(1e-100, 1e100)
        .sym(R"(light mass $m_S$)")
        .into(part<&Scene::masses, &MassSpec::m_small>),
    number("masses.ratio", 1.0, kPos, "", "m_L / m_S")
        .within(1e-8, 1e8)
        .sym(R"(mass ratio $m_L/m_S$)")
        .into(part<&Scene::masses, &MassSpec::ratio>),
    integer("masses.n_large", 0, 0, 0, "grains", "pattern c: number of heavy grains")
        .upto(KeyRef::n_grains)
        .sym(R"(heavy grains $N_L$)")
        .into(part<&Scene::masses, &MassSpec::n_large>),
    integer("masses.seed", 1, 0, kMaxInt64, "", "pattern c: shuffle seed")
        .into(part<&Scene::masses, &MassSpec::seed>),
    str("masses.alternate_rows", "odd",
        "which rows alternate light/heavy in b and d (the device: \"even\")", kRows)
        .into([](Scene& sc, SchemaReader& rd, std::string_view k) {
            sc.masses.alternate_even_rows = rd.string(k) == "even";
        }),
    list("masses.list", KeyType::numbers, "mass",
         "pattern list: one mass per grain, each in [1e-100, 1e+100]")
        .into(part<&Scene::masses, &MassSpec::list>)
        .then(masses_fit_lattice),
    integer("ports.input_column", 0, 0, 0, "", "port 3: column on the bottom row")
        .upto(KeyRef::nx_minus_1)
        .into(part<&Scene::ports, &Scene::Ports::input_column>),
    integer("ports.output_column", 0, 0, 0, "", "port 1: column on the top row")
        .upto(KeyRef::nx_minus_1)
        .into(part<&Scene::ports, &Scene::Ports::output_column>),
    integer("ports.control_column", -1, -1, 0, "", "port 2: column (-1: nx/2)")
        .upto(KeyRef::nx_minus_1)
        .into(part<&Scene::ports, &Scene::Ports::control_column>),
    integer("ports.control_row", -1, -1, 0, "", "port 2: row (-1: the central row)")
        .upto(KeyRef::ny_minus_1)
        .into(part<&Scene::ports, &Scene::Ports::control_row>),
    number("pressure.target", 0.0, kNonNeg, "eps / sigma^2",
           "relax to this pressure by inflating grains at fixed box (0: leave at contact); "
           "Delta sigma/sigma = p sigma^2 / (sqrt(3) eps) must lie in [1e-13, 1]")
        .sym(R"(pressure $p$)")
        .into(part<&Scene::pressure, &Scene::Pressure::target>)
        .then(pressure_reachable),
    flag("pressure.include_walls", true, "wall contacts in the virial")
        .into(part<&Scene::pressure, &Scene::Pressure::include_walls>),
    str("pressure.control", "all",
        "inflate \"all\" grains or the \"single\" control grain to reach the target", kControls)
        .into(part<&Scene::pressure, &Scene::Pressure::control>),
    number("pressure.control_delta", 0.0, Sign::any, "",
           "then resize the control grain alone by this Delta sigma/sigma and relax")
        .within(-0.5, 0.5, true, true)
        .quiet_range()
        .sym(R"(control grain $\Delta\sigma/\sigma$)")
        .into(part<&Scene::pressure, &Scene::Pressure::control_delta>),
    number("dynamics.dt", 0.0, kNonNeg, "time",
           "time step (0: automatic); refused at or above 2/omega_max, or with "
           "(b/m_min) dt > 2")
        .sym(R"(time step $\Delta t$)")
        .into(part<&Scene::dynamics, &Scene::Dynamics::dt>),
    number("dynamics.dt_safety", 0.1, kPos, "",
           "automatic dt as a fraction of the stability limit (at least 1e-6: below, every run "
           "takes over a million steps per stability time and the step counts of the paper's "
           "runs pass the 1e12-step limit)")
        .within(1e-6, 1.0, false, true)
        .note("a fraction of the stability limit")
        .sym(R"(time step / stability limit)")
        .into(part<&Scene::dynamics, &Scene::Dynamics::dt_safety>),
    integer("dynamics.steps_per_period", 256, 8, 1000000, "steps",
            "at least this many steps per drive period (a whole number)")
        .sym(R"(steps per drive period)")
        .into(part<&Scene::dynamics, &Scene::Dynamics::steps_per_period>),
    number("dynamics.damping", 0.0, kNonNeg, "mass / time", "b in F = -b v on every grain")
        .sym(R"(damping $b$)")
        .into(part<&Scene::dynamics, &Scene::Dynamics::damping>),
    number("dynamics.skin", 0.3, kPos, "lattice.sigma",
           "Verlet-list skin (at most 1: a longer one lists quadratically more neighbours, and "
           "the box barostat's largest pressure falls to 0 on the shipped periodic scene from "
           "about 1.5)")
        .within(1e-6, 1.0, false, false)
        .note("units of lattice.sigma")
        .sym(R"(Verlet skin)")
        .into(part<&Scene::dynamics, &Scene::Dynamics::skin>),
    flag("drive.enabled", false, "x_3(t) = x_3^0 + A0 sin(omega0 t) on port 3")
        .into(part<&Scene::drive, &Scene::DriveSpec::enabled>),
    number("drive.amplitude", 0.0, kNonNeg, "length",
           "A0; gain and switch need 0 < A0 <= lattice.sigma / 2")
        .sym(R"(drive amplitude $A_0$)")
        .into(part<&Scene::drive, &Scene::DriveSpec::amplitude>),
    number("drive.omega", 0.0, kNonNeg, "1 / time", "omega0; > 0 when drive.enabled")
        .sign_also("> 0 when drive.enabled")
        .sym(R"(drive frequency $\omega_0$)")
        .into(part<&Scene::drive, &Scene::DriveSpec::omega>),
    flag("drive.hold_y", false, "hold the driven grain's y")
        .into(part<&Scene::drive, &Scene::DriveSpec::hold_y>)
        .then(drive_has_omega),
    number("run.periods", 0.0, kNonNeg, "drive periods",
           "length of `grains run` (needs drive.enabled)")
        .sym(R"(run length $\omega_0 t/2\pi$)")
        .into(part<&Scene::run, &Scene::Run::periods>),
    number("run.duration", 0.0, kNonNeg, "time", "length of `grains run` without a drive")
        .sym(R"(run length $t$)")
        .into(part<&Scene::run, &Scene::Run::duration>),
    integer("run.sample_every", 0, 0, kMaxSteps, "steps", "sampling (0: automatic)")
        .into(part<&Scene::run, &Scene::Run::sample_every>),
    integer("run.trajectory_every", 0, 0, kMaxSteps, "steps",
            "extended-XYZ frames, and one at the run's last step (0: no trajectory)")
        .into(part<&Scene::run, &Scene::Run::trajectory_every>)
        .then(periods_need_drive),
    str("analysis.method", "auto",
        "spectra: \"dense\" (<= 3000 grains in auto), \"partial\" (Spectra, around "
        "analysis.target_omega, which must then be > 0)",
        kSpectrumMethods)
        .into(part<&Scene::analysis, &Scene::Analysis::method>),
    number("analysis.target_omega", 0.0, kNonNeg, "1 / time", "frequency whose gap is reported")
        .sign_also("> 0 for analysis.method = \"partial\"")
        .defaults_to(KeyRef::drive_omega)
        .sym(R"(target frequency $\omega$)")
        .into(part<&Scene::analysis, &Scene::Analysis::target_omega>),
    number("analysis.gap_threshold", 1.0, kNonNeg, "1 / time",
           "a gap is wider than this; narrower is mode spacing in a band")
        .sym(R"(gap threshold)")
        .into(part<&Scene::analysis, &Scene::Analysis::gap_threshold>),
    integer("analysis.partial_modes", 20, 1, 100000, "", "modes Spectra returns around the edges")
        .into(part<&Scene::analysis, &Scene::Analysis::partial_modes>)
        .then(partial_has_target),
    str("gain.method", "md", "\"md\" or \"linear\" (linear response)", kGainMethods)
        .into(part<&Scene::gain, &Scene::GainSpec::method>),
    number("gain.periods", 5.9e4, kPos, "drive periods", "omega0 T / 2 pi (paper Appendix A)")
        .sym(R"(window $\omega_0 T/2\pi$)")
        .into(part<&Scene::gain, &Scene::GainSpec::periods>),
    integer("gain.sample_every", 1, 1, kMaxSteps, "steps", "Delta: steps between samples")
        .sym(R"(sampling interval $\Delta$)")
        .into(part<&Scene::gain, &Scene::GainSpec::sample_every>),
    flag("gain.fixed_network", true, "fixed contact list while no contact can change")
        .into(part<&Scene::gain, &Scene::GainSpec::fixed_network>),
    flag("gain.record", false,
         "keep the signals' spectra: fourier_on.csv (and _off) with the amplitude 2 |F(omega)| / M "
         "of F1 and F3 (FFTW over the window's M samples; a sine of amplitude A reads A)")
        .into(part<&Scene::gain, &Scene::GainSpec::record>),
    number("gain.p_off", 0.0, kNonNeg, "eps / sigma^2",
           "> 0: `grains gain` also measures this off pressure; `grains switch` switches to it")
        .sym(R"(off pressure $p_{off}$)")
        .into(part<&Scene::gain, &Scene::GainSpec::p_off>),
    str("switch.mode", "step", "\"step\" (on->off and off->on at t*) or \"square\"", kSwitchModes)
        .into(part<&Scene::switching, &Scene::SwitchSpec::mode>),
    number("switch.before_periods", 2000, kPos, "drive periods", "before t* (the first switch)")
        .sym(R"(run before $t^*$, $\omega_0 t/2\pi$)")
        .into(part<&Scene::switching, &Scene::SwitchSpec::before_periods>),
    number("switch.after_periods", 3000, kPos, "drive periods", "step: after t*")
        .sym(R"(run after $t^*$, $\omega_0 t/2\pi$)")
        .into(part<&Scene::switching, &Scene::SwitchSpec::after_periods>),
    number("switch.half_periods", 1000, kPos, "drive periods", "square wave: Delta t")
        .sym(R"(half period $\omega_0 \Delta t/2\pi$)")
        .into(part<&Scene::switching, &Scene::SwitchSpec::half_periods>),
    integer("switch.cycles", 3, 1, 100000, "", "square wave: on/off cycles")
        .sym(R"(square-wave cycles)")
        .into(part<&Scene::switching, &Scene::SwitchSpec::cycles>),
    number("switch.window_periods", 10, kPos, "drive periods", "sliding DFT window")
        .sym(R"(DFT window $\omega_0 T_w/2\pi$)")
        .into(part<&Scene::switching, &Scene::SwitchSpec::window_periods>),
    number("switch.hop_periods", 2, kPos, "drive periods", "sliding DFT hop")
        .sym(R"(DFT hop $\omega_0 T_h/2\pi$)")
        .into(part<&Scene::switching, &Scene::SwitchSpec::hop_periods>),
    list("vacf.k0_per_n", KeyType::numbers, "energy",
         "kinetic energies per grain to run ([1e-10, 1e-8, 1e-6] in the built-in device)")
        .elements(kPos, "energies")
        .into(part<&Scene::vacf, &Scene::Vacf::k0_per_n>),
    number("vacf.duration", 200.0, kPos, "time", "constant-energy MD time per point")
        .sym(R"(MD time per point)")
        .into(part<&Scene::vacf, &Scene::Vacf::duration>),
    integer("vacf.sample_every", 4, 1, kMaxSteps, "steps", "steps between velocity samples")
        .into(part<&Scene::vacf, &Scene::Vacf::sample_every>),
    integer("vacf.seed", 1, 0, kMaxInt64, "", "mode-sign seed")
        .into(part<&Scene::vacf, &Scene::Vacf::seed>),
    integer("band_knobs.n_knobbed", 9, 0, 1000000, "grains",
            "band_knobs: grains with knobs (given the light mass m_S; the rest m_L); at most the "
            "number of grains")
        .sym(R"(knobbed grains)")
        .into(part<&Scene::band_knobs, &Scene::BandKnobsSpec::n_knobbed>),
    integer("band_knobs.configurations", 50, 2, 100000, "",
            "band_knobs: placements per N_kk (at least 2: their spread is the error)")
        .sym(R"(placements per $N_{kk}$)")
        .into(part<&Scene::band_knobs, &Scene::BandKnobsSpec::configurations>),
    integer(
        "band_knobs.nkk_max", 12, 0, 100000, "pairs",
        "band_knobs: N_kk from 0 to this (values no placement reaches are reported and skipped)")
        .into(part<&Scene::band_knobs, &Scene::BandKnobsSpec::nkk_max>),
    list("band_knobs.ratios", KeyType::numbers, "",
         "band_knobs: mass ratios m_L / m_S, one curve each")
        .elements(kPos, "ratios")
        .into(part<&Scene::band_knobs, &Scene::BandKnobsSpec::ratios>),
    integer("band_knobs.seed", 1, 0, kMaxInt64, "",
            "band_knobs: seed of the placements' uniform draws")
        .into(part<&Scene::band_knobs, &Scene::BandKnobsSpec::seed>),
    integer("knobs.n", 3, 0, 6, "knobs",
            "knobs per knobbed grain (the knobs sit 2 pi / n apart; only these three counts are "
            "built: model/knobbed_body.hpp)")
        .only(kKnobCounts)
        .sym(R"(knobs per grain $n$)")
        .into(part<&Scene::knobs, &Scene::Knobs::n>),
    integer("knobs.count", 9, 0, 1000000, "grains",
            "knobbed grains, chosen at random per initial condition; at most the number of grains")
        .sym(R"(knobbed grains $K$)")
        .into(part<&Scene::knobs, &Scene::Knobs::count>),
    number("knobs.offset", 0.5, kNonNeg, "sigma",
           "knob centre to grain centre (0.5: on the core's perimeter); between walls a long knob "
           "(offset + knob radius beyond the outer rows' room) is turned clear of the walls, "
           "which needs knobs.n = 3: with 6 knobs the reach must fit (refused naming the limit)")
        .within(0.0, 1.0)
        .sym(R"(knob offset)")
        .into(part<&Scene::knobs, &Scene::Knobs::offset>),
    number(
        "knobs.inertia", 0.0, kNonNeg, "mass * length^2",
        "moment of inertia of a knobbed grain (knobs massless); 0: m sigma^2 / 8, a uniform core; "
        "crystallize: at least 1/100 of m sigma^2 / 8 of the lightest grain (the spin sets the "
        "time step)")
        .sym(R"(moment of inertia $I$)")
        .into(part<&Scene::knobs, &Scene::Knobs::inertia>),
    integer("crystallize.initial_conditions", 4, 1, 100000, "", "crystallize: independent runs")
        .sym(R"(initial conditions)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::initial_conditions>),
    integer("crystallize.seed", 1, 0, kMaxInt64, "",
            "crystallize: seed of the knob choice, orientations and velocities (stream per IC)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::seed>),
    number("crystallize.start_temperature", 1e-3, kPos, "eps",
           "crystallize: temperature of the initial thermal velocities; at most what the time "
           "step resolves (a grain 5 thermal widths fast moves < sigma / 50 per step) and, "
           "between walls, eps / 40 (a tenth of the wall's barrier eps / 4)")
        .sym(R"(start temperature $T_0$)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::start_temperature>),
    number("crystallize.melt_time", 500.0, kNonNeg, "time",
           "crystallize: time before the damping is switched on (the liquid): at constant energy "
           "at constant volume; at constant pressure thermostatted at start_temperature with the "
           "barostat, whose coupling time follows crystallize.damping unless "
           "crystallize.barostat_time is set (so there the liquid depends on the damping)")
        .sym(R"(melt time)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::melt_time>),
    number("crystallize.damping", 0.05, kPos, "mass / time",
           "crystallize: damping b on translation while cooling (paper 0.05)")
        .sym(R"(cooling damping $b$)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::damping>),
    number("crystallize.rotational_damping", -1.0, Sign::any, "mass * length^2 / time",
           "crystallize: damping of the spin while cooling; < 0: the same number as "
           "crystallize.damping")
        .sym(R"(spin damping $b_\theta$)")
        .into([](Scene& sc, SchemaReader& rd, std::string_view k) {
            const double b_rot = rd.number(k); // < 0: as crystallize.damping (read before)
            sc.crystallize.rotational_damping = b_rot < 0.0 ? sc.crystallize.damping : b_rot;
        }),
    number("crystallize.stop_temperature", 1e-6, kPos, "eps",
           "crystallize: cooling stops once the kinetic temperature falls below this; below "
           "crystallize.start_temperature (at or above it the run would end as a liquid)")
        .sym(R"(stop temperature)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::stop_temperature>),
    number("crystallize.max_time", 5000.0, kPos, "time",
           "crystallize: budget of simulated time after the melt; a run that reaches it stops "
           "and says so")
        .sym(R"(cooling time budget)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::max_time>),
    integer("crystallize.sample_every", 200, 1, kMaxSteps, "steps",
            "crystallize: steps between N_kk / T samples")
        .into(part<&Scene::crystallize, &Scene::Crystallize::sample_every>),
    str("crystallize.ensemble", "constant_volume",
        "crystallize: \"constant_volume\" or \"constant_pressure\" (periodic box: box barostat; "
        "walls: the top-wall piston), melt and cooling alike",
        kEnsembles)
        .into([](Scene& sc, SchemaReader& rd, std::string_view k) {
            sc.crystallize.constant_pressure = rd.string(k) == "constant_pressure";
        }),
    number("crystallize.pressure", 0.0, kNonNeg, "eps / sigma^2",
           "crystallize: target pressure (kinetic term included); > 0 with constant_pressure; at "
           "most a limit from the scene's box, refused naming it: periodic, the pressure at which "
           "the cores' hexagonal packing, neighbours sigma / (1 + p sigma^2 / (sqrt(3) eps)) "
           "apart, would shrink the box's shorter side below 1.2 x 2 (sigma + skin) (the 1.2 for "
           "the barostat's "
           "overshoot); walls (the "
           "piston), eps lattice.nx / (8 sigma Lx), an eighth of the largest mirror-ghost wall "
           "force eps / sigma per grain of a row (scenes/crystallize_pressure.toml: 1.04, "
           "scenes/crystallize.toml: 0.107)")
        .sym(R"(pressure $p$)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::pressure>),
    number("crystallize.barostat_time", 0.0, kNonNeg, "time",
           "crystallize: the box's (or piston's) coupling time tau_p, its ring period in the "
           "liquid: mass W = p tau_p^2 / (4 pi^2 A) (piston: p Lx / Ly (tau_p / 2 pi)^2), "
           "taking the liquid's bulk modulus at its lower bound p, so the liquid's box rings "
           "at least this fast; 0: one fifth of the cooling's time m / (2 b) (2 at b = 0.05 "
           "and m = 1), at most a tenth of melt_time or 2 (the box rings ten times in the "
           "melt), and no faster than the cold packing's ring resolves at the step")
        .sym(R"(coupling time $\tau_p$)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::barostat_time>),
    number("crystallize.barostat_mass", 0.0, kNonNeg, "mass / area^2 (piston: mass)",
           "crystallize: barostat or piston mass in place of the one crystallize.barostat_time "
           "gives; 0: from the coupling time. The cold packing must still ring slower than the "
           "step resolves")
        .sym(R"(barostat mass)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::barostat_mass>),
    number("crystallize.barostat_damping", -1.0, Sign::any, "mass / (area^2 time)",
           "crystallize: barostat or piston damping; < 0: the engine's default (critical)")
        .sym(R"(barostat damping)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::barostat_damping>),
    integer("crystallize.trajectory_every", 0, 0, kMaxSteps, "steps",
            "crystallize (cooling): a frame of every initial condition every so many steps, "
            "melt and cooling, into trajectory_IC.xyz of the output folder (the configuration "
            "format grains nkk reads; Time= and Temperature= in each frame); a multiple of "
            "crystallize.sample_every, the frames being samples; the last frame is always the "
            "run's final state; 0: none")
        .sym(R"(frame interval)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::trajectory_every>),
    number("crystallize.melt_tolerance", 0.02, kPos, "1",
           "crystallize at constant pressure: the melt (thermostatted at start_temperature, "
           "the box's noise on) runs melt_time, then on in quarters of it until the mean areas "
           "of its last two quarters differ by at most this fraction, at most 4 melt_time in "
           "all (N = 30 at T = 1e-3: a quarter's mean area scatters by ~0.5%); umbrella "
           "sampling's copies melt as long as its copy 0, the cooling's initial condition")
        .sym(R"(melt tolerance)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::melt_tolerance>),
    str("crystallize.thermostat", "bussi",
        "crystallize at constant pressure: the melt's thermostat at start_temperature, "
        "\"bussi\" (stochastic velocity rescaling, time constant 1 or tau_p where shorter: "
        "global, it barely disturbs the dynamics) or \"langevin\" (BAOAB on every body and "
        "spin, friction <M> / that time: local, it holds every body at T; with the top-wall "
        "piston it packs the column on the piston's first impact into a dense state that melts "
        "slowly, docs/reproduction.md); the constant-volume melt has no thermostat",
        kThermostats)
        .into(choice_part<&Scene::crystallize, &Scene::Crystallize::thermostat, kThermostats>),
    number("crystallize.pressure_tolerance", 0.02, kPos, "1",
           "crystallize: at constant pressure a run ends cold only once the measured pressure (the "
           "piston's wall force / Lx, or the box barostat's) is within this fraction of the target")
        .within(1e-6, 1.0)
        .sym(R"(pressure tolerance)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::pressure_tolerance>),
    str("crystallize.method", "cooling",
        "crystallize: \"cooling\" (one damped trajectory per initial condition) or "
        "\"umbrella\" (crystallize.copies trajectories per round, the first to lower N_kk/N "
        "by crystallize.delta_n wins)",
        kCrystallizeMethods)
        .into([](Scene& sc, SchemaReader& rd, std::string_view k) {
            sc.crystallize.umbrella = rd.string(k) == "umbrella";
        }),
    integer("crystallize.copies", 4, 1, 10000, "trajectories",
            "crystallize: umbrella sampling's N_c, trajectories per round")
        .sym(R"(copies $N_c$)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::copies>),
    number("crystallize.delta_n", 0.01, kPos, "",
           "crystallize: umbrella sampling's drop of N_kk/N that ends a round (paper 0.01); "
           "rounds at most ceil(1 / delta_n); a round needs at least one pair fewer")
        .within(1e-4, 1.0)
        .sym(R"(umbrella step $\Delta (N_{kk}/N)$)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::delta_n>),
    number("crystallize.round_time", 200.0, kPos, "time",
           "crystallize: umbrella sampling's simulated-time budget per round; a round with no "
           "crossing within it ends the run and says so")
        .sym(R"(round time budget)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::round_time>),
    integer("crystallize.watch_every", 20, 1, kMaxSteps, "steps",
            "crystallize: umbrella sampling's steps between checks of N_kk (the crossing)")
        .into(part<&Scene::crystallize, &Scene::Crystallize::watch_every>),
    str("crystallize.selection", "instantaneous",
        "crystallize: what umbrella sampling's rounds select on, the round's start value "
        "measured alike: \"instantaneous\" (N_kk at a check, every watch_every steps), "
        "\"persistent\" (a drop that holds at every check for crystallize.persist_time; the "
        "round starts from the N_kk then) or \"inherent\" (N_kk of the configuration "
        "quenched at rest in the ensemble, on a copy: checked where the instantaneous N_kk has "
        "dropped, at most once per sample_every steps of a copy; docs/model.md)",
        kSelections)
        .into(choice_part<&Scene::crystallize, &Scene::Crystallize::selection, kSelections>),
    number("crystallize.persist_time", 10.0, kPos, "time",
           "crystallize (selection = \"persistent\"): how long a drop must hold, at every check, "
           "to win a round; less than crystallize.round_time")
        .sym(R"(persistence window)")
        .within(1e-6, 1e6)
        .into(part<&Scene::crystallize, &Scene::Crystallize::persist_time>),
    number("crystallize.quench_damping", 0.3, kPos, "1 / time",
           "crystallize (selection = \"inherent\"): the quench's damping on translation and "
           "rotation (N = 30 at p = 5e-3: 0.3 compacts fastest of 0.3, 1 and 3; a loose "
           "packing's descent is slower the stronger the damping)")
        .sym(R"(quench damping)")
        .within(1e-6, 1e6)
        .into(part<&Scene::crystallize, &Scene::Crystallize::quench_damping>),
    number("crystallize.quench_time", 100.0, kPos, "time",
           "crystallize (selection = \"inherent\"): the quench's budget; it ends earlier at rest "
           "(T below 1e-6 of crystallize.start_temperature and the pressure settled). A liquid's "
           "quench at low pressure creeps for longer (docs/model.md): the budget removes the "
           "vibrations, not every slow rearrangement")
        .sym(R"(quench time)")
        .within(1e-6, 1e6)
        .into(part<&Scene::crystallize, &Scene::Crystallize::quench_time>),
    flag("crystallize.select_until_cold", false,
         "crystallize (umbrella): a round without a drop within round_time does not end "
         "selection: the copy lowest in the selection's measure at the round's end carries on "
         "(the next round from the lower of its N_kk and the round's start), until the copies are "
         "cold or max_time; false: the paper's protocol, selection ends there and the path cools "
         "on")
        .into(part<&Scene::crystallize, &Scene::Crystallize::select_until_cold>),
    list("crystallize.snapshot_nkk", KeyType::numbers, "pairs",
         "crystallize: N_kk values whose nearest cooled configurations are kept: under "
         "'snapshots' in summary.json (grains crystallize), in snapshots.json and "
         "knobs_config_K.xyz (grains figure Knobs_config; at most 8)")
        .elements(kNonNeg, "pair counts")
        .into(part<&Scene::crystallize, &Scene::Crystallize::snapshot_nkk>),
    str("figure.kind", "", "`grains figure`: what the figure scene draws (\"\": not a figure)",
        kFigureKinds)
        .into(part<&Scene::figure, &Scene::Figure::kind>),
    list("figure.variants", KeyType::string_lists, "",
         "spectra, packings, three_port: per curve or drawing, a list of key=value overrides")
        .into(part<&Scene::figure, &Scene::Figure::variants>),
    list("figure.grid", KeyType::string_lists, "",
         "nkkvst_protocols: lists of key=value overrides; the figure runs its variants at every "
         "combination of one entry from each list")
        .into(part<&Scene::figure, &Scene::Figure::grid>),
    list("figure.labels", KeyType::strings, "",
         "per curve, its label (spectra: one per figure.variants entry)")
        .into(part<&Scene::figure, &Scene::Figure::labels>),
    str("figure.over", "", "sweep: the key to vary (needed with figure.values for \"sweep\")")
        .into(part<&Scene::figure, &Scene::Figure::over>),
    str("figure.values", "", "sweep: its values, \"1,2,3\" or \"a:b:n[:log]\"")
        .into(part<&Scene::figure, &Scene::Figure::values>),
    list("figure.lines", KeyType::numbers, "1 / time", "horizontal guide lines (frequencies)")
        .into(part<&Scene::figure, &Scene::Figure::lines>),
    list("figure.parts", KeyType::strings, "", "parts: other figure scenes to run")
        .into(part<&Scene::figure, &Scene::Figure::parts>),
    str("figure.title", "",
        "title; {KEY} is replaced by the resolved value of any key read before it (after --set, "
        "so the title stays true), {{ and }} are braces")
        .into([](Scene& sc, SchemaReader& rd, std::string_view k) {
            try {
                sc.figure.title = fill_title(rd.string(k), sc.resolved);
            } catch (const std::invalid_argument& e) {
                rd.fail(std::string(k), e.what());
            }
        }),
    str("figure.plot", "", "plot kind to draw with instead of the kind's default", kFigurePlots)
        .into(part<&Scene::figure, &Scene::Figure::plot>),
    list("figure.p_on", KeyType::numbers, "eps / sigma^2",
         "gain_ratio_pon plots: on pressures taken from the first curve")
        .into(part<&Scene::figure, &Scene::Figure::p_on>),
    list("figure.expect_refused", KeyType::strings, "",
         "labels (from figure.labels) of curves whose refusal is the documented result (shown "
         "as refused, not a failure)")
        .into(part<&Scene::figure, &Scene::Figure::expect_refused>)
        .then(figure_is_whole),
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

// A value as a type error shows it: its type, then its TOML text on one line, cut after 60
// bytes, so the user sees what was read (string '1e-3x', array [ 1, 2 ]).
std::string type_and_value(const toml::node& n) {
    std::ostringstream o;
    n.visit([&](const auto& v) { o << v; });
    std::string text;
    for (const char c : o.str())
        if (c == '\n' || c == '\r' || c == '\t') {
            if (!text.empty() && text.back() != ' ')
                text += ' ';
        } else {
            text += c;
        }
    if (text.size() > 60)
        text = text.substr(0, 57) + "...";
    return type_name(n) + " " + text;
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
            fail(key, "lies under '" + key.substr(0, start - 1) + "', which must be a table, got " +
                          type_and_value(*cur));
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
        fail(key, "must be a string, got " + type_and_value(*n));
    if (!k.allowed.empty() && std::find(k.allowed.begin(), k.allowed.end(), v) == k.allowed.end()) {
        const std::string n =
            nearest_name(v, std::vector<std::string>(k.allowed.begin(), k.allowed.end()),
                         std::max<std::size_t>(2, v.size() / 4) + 1);
        fail(key, "must be one of " + quoted_list(k.allowed) + ", got \"" + v + "\"" +
                      (n.empty() ? "" : "; did you mean \"" + n + "\"?"));
    }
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
    fail(key, "must be true or false, got " + type_and_value(*n));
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
        fail(key, "must be an integer, got " + type_and_value(*n));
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
        fail(key, "must be a number, got " + type_and_value(*n));
    }
    auto out_of_range = [&] {
        fail(key, range_words(k) +
                      (k.range_note.empty() ? "" : " (" + std::string(k.range_note) + ")") +
                      (k.range_says_got ? ", got " + fmt(v) : ""));
    };
    // A key with a finite range inside its sign's is refused in the range's words alone, so
    // 0 and 1e-9 get one message, not two different ones.
    const bool range_says_sign = k.has_range() && k.lo != -kInf && k.hi != kInf &&
                                 (k.lo > 0.0 || (k.lo == 0.0 && (k.lo_open || k.sign != kPos)));
    if (!sign_holds(k.sign, v)) {
        if (range_says_sign)
            out_of_range();
        fail(key, k.sign == Sign::any
                      ? "must be finite, got " + fmt(v)
                      : "must be " + sign_words(k.sign) + " and finite" +
                            (k.sign_note.empty() ? "" : " (" + std::string(k.sign_note) + ")") +
                            ", got " + fmt(v));
    }
    if (k.has_range()) {
        const bool above = k.lo_open ? v > k.lo : v >= k.lo;
        const bool below = k.hi_open ? v < k.hi : v <= k.hi;
        if (!(above && below))
            out_of_range();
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
        fail(key, "must be an array of numbers, got " + type_and_value(*n));
    for (const toml::node& e : *a) {
        if (!(e.is_floating_point() || e.is_integer()))
            fail(key, "must be an array of numbers, got an element of type " + type_and_value(e));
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
        fail(key, "must be an array of strings, got " + type_and_value(*n));
    for (const toml::node& e : *a) {
        if (!e.is_string())
            fail(key, "must be an array of strings, got an element of type " + type_and_value(e));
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
        fail(key, "must be an array of arrays of strings, got " + type_and_value(*n));
    for (const toml::node& e : *a) {
        const toml::array* inner = e.as_array();
        if (!inner)
            fail(key, "must be an array of arrays of strings, got an element of type " +
                          type_and_value(e));
        std::vector<std::string> v;
        for (const toml::node& x : *inner) {
            if (!x.is_string())
                fail(key, "must be an array of arrays of strings, got an element of type " +
                              type_and_value(x));
            v.push_back(*x.value<std::string>());
        }
        out.push_back(v);
    }
    return out;
}

std::string nearest_name(std::string_view word, const std::vector<std::string>& names,
                         std::size_t below) {
    std::string nearest;
    for (const std::string& n : names)
        if (const std::size_t d = edit_distance(word, n); d < below) {
            below = d;
            nearest = n;
        }
    return nearest;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
    // Optimal string alignment: a swap of two neighbours ("gian" for "gain") is one edit, the
    // commonest typo after a missing or extra letter.
    std::vector<std::size_t> before(b.size() + 1), row(b.size() + 1), next(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j)
        row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        next[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            next[j] = std::min(
                {row[j] + 1, next[j - 1] + 1, row[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                next[j] = std::min(next[j], before[j - 2] + 1);
        }
        std::swap(before, row);
        std::swap(row, next);
    }
    return row[b.size()];
}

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
