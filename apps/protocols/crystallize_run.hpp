#pragma once
// What one initial condition of a crystallisation returns, as plain data: the path of samples,
// why it stopped, and (cooling) drawable snapshots or (umbrella sampling) the rounds' winners.
// io/crystallize_records.hpp writes and reads it; the checkpoint and summaries use that form.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "protocols/knobbed_mixture.hpp"
#include "protocols/melt.hpp"

namespace grains {

// A drawable configuration: every body's pose and mass, which are knobbed, the knob geometry,
// the box and the knobbed-knobbed Voronoi pairs.
struct MixtureSnapshot {
    struct Body {
        double x = 0.0, y = 0.0, theta = 0.0, mass = 0.0;
        bool knobbed = false;
    };
    std::size_t ic = 0;
    double time = 0.0, temperature = 0.0;
    long nkk = 0;
    double lx = 0.0, ly = 0.0;
    bool periodic_x = false, periodic_y = false;
    double sigma = 0.0, knob_offset = 0.0, knob_diameter = 0.0;
    int knobs_per_grain = 0;
    std::vector<Body> bodies;
    std::vector<std::pair<std::size_t, std::size_t>> kk_pairs;
};

// The configuration of `sim` (built from `m`) at simulated time `time`.
MixtureSnapshot snapshot_of(const Simulation& sim, const Mixture& m, const Scene& sc,
                            std::size_t ic, double time);

// A round of umbrella sampling that lowered N_kk: which copy crossed, after how many steps, and
// where the path was then.
struct RoundWinner {
    long round = 0;
    std::size_t copy = 0;
    long steps = 0;
    double time = 0.0, temperature = 0.0;
    long nkk = 0;          // the path's N_kk there
    long selected_nkk = 0; // the selection measure's (crystallize.selection): the next start
    bool held = false;     // no drop: the copy lowest at the round's end (select_until_cold)
};

// The liquid's (phase 0) and the end's values of a path.
struct PathSummary {
    double start_temperature = 0.0;
    long liquid_samples = 0;
    double liquid_nkk_over_n = 0.0, liquid_mean_edges = 0.0, liquid_psi6 = 0.0;
    double final_psi6 = 0.0, final_nkk_over_n = 0.0;
    long final_nkk = 0;
    double final_temperature = 0.0, final_area = 0.0;
};
PathSummary summarise_path(const std::vector<PathSample>& path);

struct CrystallizeRun {
    std::size_t ic = 0;
    double dt = 0.0;
    std::vector<PathSample> path;
    long steps = 0;
    double cooling_time = 0.0;
    std::string stopped_by; // umbrella sampling: why selection ended
    // Cooling at constant pressure: the barostat's (or piston's) resolved mass and damping.
    bool has_barostat = false;
    double baro_mass = 0.0, baro_damping = -1.0;
    MeltOutcome melt;                       // umbrella sampling: copy 0's
    std::vector<MixtureSnapshot> snapshots; // cooling: per N_kk seen, the coldest configuration
    // Umbrella sampling.
    bool umbrella = false;
    std::string finished_by; // why the cooling after selection ended
    long rounds = 0;
    std::vector<RoundWinner> winners;
};

} // namespace grains
