#pragma once
// The melt before a cooling. At constant pressure it samples the isothermal-isobaric ensemble
// at (crystallize.start_temperature, crystallize.pressure): a thermostat on the bodies
// (crystallize.thermostat: Bussi's with time constant 1, or tau_p where shorter, or Langevin's
// with friction <M> / that time) and the barostat's (or piston's) noise at that temperature.
// It runs crystallize.melt_time, then on in quarters of it until the packing fraction is
// stationary (the mean areas of the last two quarters agree within crystallize.melt_tolerance),
// at most four melt times in all. At constant volume it runs melt_time at constant energy.
#include <cstddef>
#include <functional>
#include <vector>

#include "protocols/knobbed_mixture.hpp"
#include "simulation.hpp"

namespace grains {

// Called with every sample a protocol records (the simulation as it was sampled).
using SampleObserver = std::function<void(const Simulation&, const PathSample&)>;

struct MeltOutcome {
    bool measured = false;  // false: not known here (an umbrella IC resumed after its melt)
    double time = 0.0;      // how long it ran
    bool stationary = true; // constant volume: always
    double drift = 0.0;     // the last two quarters' relative difference of mean area
};

// Samples every crystallize.sample_every steps into `path` (phase 0), the first at the start.
// ic and copy key the thermostat's and the box's noise.
// Without `extend` it runs melt_time only and reports stationarity (umbrella sampling extends
// its copies itself, all alike, with melt_more).
MeltOutcome melt(Simulation& sim, const Scene& sc, const Mixture& m, std::size_t ic,
                 std::size_t copy, std::vector<PathSample>& path, bool extend = true,
                 const SampleObserver& observe = {});

// The extensions a melt may add (quarters of melt_time): four melt times in all.
inline constexpr int kMeltExtraQuarters = 12;

// One extension of a constant-pressure melt: a quarter of melt_time more, sampled into `path`.
// Umbrella sampling's copies extend in lockstep with its first copy, which melts as the
// cooling's initial condition does.
void melt_more(Simulation& sim, const Scene& sc, const Mixture& m, std::vector<PathSample>& path,
               const SampleObserver& observe = {});

// The stationarity of the melt samples (phase 0) of `path` from `first` on, as melt() judges it.
MeltOutcome melt_outcome_of(const std::vector<PathSample>& path, std::size_t first,
                            double tolerance);

// The melt's end: the thermostat and the box's noise off, the cooling's damping on.
void start_cooling(Simulation& sim, const Scene& sc);

} // namespace grains
