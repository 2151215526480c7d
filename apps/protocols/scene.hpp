#pragma once
// A scene as plain data (io/scene_file.hpp loads it from TOML and validates it), and the physics
// every protocol derives from it: the configuration, the time step, the skin.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "model/lattice.hpp"
#include "model/pair_law.hpp"
#include "model/snapshot.hpp"
#include "time_step.hpp"

namespace grains {

inline constexpr double kBytesPerGrain = 2048.0; // state, lists, snapshots, last good copy

// Memory a run of n grains needs (the estimate above) and the machine's physical memory.
double estimated_bytes(std::int64_t n_grains);
double machine_bytes();

// One clear error naming the file, the key and the limit.
struct SceneError : std::runtime_error {
    explicit SceneError(const std::string& what) : std::runtime_error(what) {}
};

struct Scene {
    std::string source;                 // file name, or "<built-in device>"
    std::vector<std::string> overrides; // the --set key=value changes, in order
    // How messages name the scene: its source, and the changes made to it where there are
    // any ("<built-in device> with --set lattice.nx=10, lattice.ny=8"), so that a changed scene is
    // never called by the name of the one it started from.
    std::string label() const;
    // The overrides label() names (the user's: a derived scene's own ones are said in words,
    // label_note, as "the off state"), and those words.
    std::size_t overrides_named = static_cast<std::size_t>(-1);
    std::string label_note;
    std::string name = "scene";
    std::string description;
    PairLaw law;
    LatticeSpec lattice;
    MassSpec masses;
    double lx = 0.0, ly = 0.0;       // explicit cell size; 0: from the lattice
    double max_wall_overlap = 1e-12; // allowed initial grain-wall overlap, in units of sigma

    struct Ports {
        int input_column = 0;    // port 3 on the bottom row
        int output_column = 0;   // port 1 on the top row
        int control_row = -1;    // port 2; -1: the central row
        int control_column = -1; // -1: the central column
        bool operator==(const Ports&) const = default;
    } ports;

    struct Pressure {
        double target = 0.0; // 0: leave the lattice at contact
        bool include_walls = true;
        std::string control = "all"; // "all" or "single" (port 2)
        double control_delta = 0.0;  // then resize port 2 alone by this Delta sigma/sigma and relax
        bool operator==(const Pressure&) const = default;
    } pressure;

    struct Dynamics {
        double dt = 0.0; // 0: automatic
        double dt_safety = 0.1;
        int steps_per_period = 256;
        double damping = 0.0;
        double skin = 0.3; // Verlet skin in units of lattice.sigma
        bool operator==(const Dynamics&) const = default;
    } dynamics;

    struct DriveSpec {
        bool enabled = false;
        double amplitude = 0.0;
        double omega = 0.0;
        bool hold_y = false;
        bool operator==(const DriveSpec&) const = default;
    } drive;

    struct Run {
        double periods = 0.0;      // run length in drive periods (with a drive)
        double duration = 0.0;     // or in time units
        long sample_every = 0;     // 0: automatic
        long trajectory_every = 0; // 0: no trajectory
        bool operator==(const Run&) const = default;
    } run;

    struct Analysis {
        std::string method = "auto"; // "dense", "partial" (Spectra, around target_omega), "auto"
        double target_omega = 0.0;   // frequency of interest (default: the drive's)
        double gap_threshold = 1.0;  // a gap: wider than this (narrower: spacing in a band)
        int partial_modes = 20;
        bool operator==(const Analysis&) const = default;
    } analysis;

    struct GainSpec {
        std::string method = "md"; // "md" or "linear" (linear response)
        double periods = 5.9e4;    // omega0 T / 2 pi (paper Appendix A)
        long sample_every = 1;     // Delta = sample_every * dt
        bool fixed_network = true; // fixed contact list while no contact can change
        bool record = false;       // keep the whole signals (FFTW spectra, plots)
        double p_off = 0.0;        // > 0: also measure the off state and the on/off ratio
        bool operator==(const GainSpec&) const = default;
    } gain;

    struct SwitchSpec {
        std::string mode = "step";    // "step": on->off and off->on at t*; "square": square wave
        double before_periods = 2000; // drive periods before the (first) switch
        double after_periods = 3000;  // step: periods after t*
        double half_periods = 1000;   // square: Delta t in drive periods
        int cycles = 3;               // square: on/off cycles
        double window_periods = 10;   // sliding DFT window
        double hop_periods = 2;
        bool operator==(const SwitchSpec&) const = default;
    } switching;

    struct Vacf {
        std::vector<double> k0_per_n; // kinetic energies per grain to sweep
        double duration = 200.0;      // constant-energy MD time per point
        long sample_every = 4;        // steps between velocity samples
        long seed = 1;
        bool operator==(const Vacf&) const = default;
    } vacf;

    // Band gaps against N_kk: knobbed grains (light) placed on the relaxed lattice's sites.
    struct BandKnobsSpec {
        long n_knobbed = 9;
        long configurations = 50;
        long nkk_max = 12;
        std::vector<double> ratios;
        long seed = 1;
        bool operator==(const BandKnobsSpec&) const = default;
    } band_knobs;

    // Knobbed grains of a mixture (grains crystallize): the rest are plain disks.
    struct Knobs {
        int n = 3;            // knobs per knobbed grain: 0, 3 or 6
        long count = 9;       // knobbed grains
        double offset = 0.5;  // knob centre to grain centre, units of sigma
        double inertia = 0.0; // 0: m sigma^2 / 8
        bool operator==(const Knobs&) const = default;
    } knobs;

    // Cooling a knobbed mixture (constant volume or pressure; plain cooling or umbrella
    // sampling) with N_kk / N and T recorded.
    struct Crystallize {
        long initial_conditions = 4;
        long seed = 1;
        double start_temperature = 1e-3;
        double melt_time = 500.0;
        double damping = 0.05;
        double rotational_damping = 0.05; // resolved: < 0 in the scene means "as damping"
        double stop_temperature = 1e-6;
        double max_time = 5000.0;
        long sample_every = 200;
        long trajectory_every = 0; // cooling: a frame every so many steps (0: none)
        bool constant_pressure = false;
        double pressure = 0.0;
        double barostat_time = 0.0;       // tau_p; <= 0: automatic (barostat_time_of)
        double barostat_mass = 0.0;       // > 0: this mass instead of the one tau_p gives
        double barostat_damping = -1.0;   // < 0: the engine's default
        double pressure_tolerance = 0.02; // cold and within this of the target: done
        double melt_tolerance = 0.02;     // the melt's stationarity (relative, mean area)
        bool umbrella = false;
        long copies = 4;
        double delta_n = 0.01;
        double round_time = 200.0;
        long watch_every = 20;
        // What umbrella sampling selects on: the N_kk at a check, one that holds at every
        // check for persist_time, or its inherent structure's (protocols/inherent_structure).
        enum class Selection { instantaneous, persistent, inherent }; // the schema row's order
        Selection selection = Selection::instantaneous;
        double persist_time = 10.0;
        double quench_damping = 0.3, quench_time = 100.0;
        bool select_until_cold = false; // a round without a drop holds instead of ending it
        // The constant-pressure melt's thermostat (protocols/melt).
        enum class Thermostat { bussi, langevin }; // the schema row's order
        Thermostat thermostat = Thermostat::bussi;
        std::vector<double> snapshot_nkk;
        bool operator==(const Crystallize&) const = default;
    } crystallize;

    // How `grains figure NAME` draws this scene (scenes/paper/): the figure as data, not code.
    struct Figure {
        std::string kind; // "spectra", "sweep", "vacf", "parts" (empty: not a figure scene)
        std::vector<std::vector<std::string>> variants; // spectra: --set lists, one per curve
        std::vector<std::string> labels;
        std::vector<std::vector<std::string>> grid; // nkkvst_protocols: overrides per axis
        std::string over, values;                   // sweep
        std::vector<double> lines;                  // horizontal guide lines (frequencies)
        std::vector<std::string> parts;             // parts: other figure scenes to run
        std::string title;
        std::string plot;         // plot kind to draw with instead of the kind's default
        std::vector<double> p_on; // gain_ratio_pon plots: on pressures taken from the first curve
        // Curves (by label) whose refusal is the documented result (the paper's p = 1, beyond
        // what inflation reaches): shown as refused, not counted as a failed part.
        std::vector<std::string> expect_refused;
        bool operator==(const Figure&) const = default;
    } figure;

    toml::table resolved; // the whole scene after overrides, defaults filled in
    // The dotted keys the scene text and its --set name (before defaults fill the rest): a
    // command that ignores a key can refuse a scene that asks for it.
    std::vector<std::string> given_keys;
    bool gives(const std::string& key) const {
        for (const std::string& k : given_keys)
            if (k == key)
                return true;
        return false;
    }
};

// The configuration the scene describes: lattice, masses, ports, cell. Validates the fit.
Snapshot build_snapshot(const Scene& sc);

// Time step for the scene: the requested one (refused above the stability limit) or automatic,
// from a stability estimate (estimate_stability, plain grains or rigid bodies), the lightest
// mass, the damping of the run and whether it is driven; every refusal names the scene's key.
// The Snapshot form: plain grains, dynamics.damping, the scene's drive.
struct RunDamping {
    double value = 0.0;
    std::string key; // the scene key that sets it, for the refusals
};
TimeStepChoice choose_time_step(const Scene& sc, const StabilityEstimate& e, double m_min,
                                const RunDamping& damping, bool drive);
TimeStepChoice choose_time_step(const Scene& sc, const Snapshot& s);
// The one way a time step above the stability limit is refused (before and after relaxing).
std::string dt_limit_error(const Scene& sc, const TimeStepChoice& c);

// The Verlet skin in length units: dynamics.skin scales with lattice.sigma.
inline double scene_skin(const Scene& sc) {
    return sc.dynamics.skin * sc.lattice.sigma;
}

// Delta sigma / sigma that pressure.target asks for, from p ~ sqrt(3) Delta eps / sigma^2
// (all grains inflated), capped at the 1 beyond which inflation is refused.
double expected_delta(const Scene& sc);

} // namespace grains
