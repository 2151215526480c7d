#pragma once
// The N_kk of a configuration's inherent structure, for umbrella sampling's selection
// (crystallize.selection = "inherent"): a copy of the bodies, at rest, quenched by damping
// (crystallize.quench_damping on translation and rotation) in the scene's ensemble (at constant
// pressure the barostat or piston holds crystallize.pressure, without noise) until it is at rest
// (T below 1e-6 of crystallize.start_temperature and the pressure settled) or for
// crystallize.quench_time. The engine's FIRE minimises point grains at a fixed box, not rigid
// bodies under a barostat; damped dynamics goes downhill in enthalpy as well. A liquid's quench
// at low pressure creeps (N = 30 at p = 5e-3 came to rest only after ~800 time units at
// damping 0.3), so within the budget it removes the vibrations that make N_kk flicker, not
// every slow rearrangement: the result says whether it came to rest.
#include "protocols/knobbed_mixture.hpp"

namespace grains {

struct InherentNkk {
    long nkk = 0;
    bool at_rest = false;     // cold and (constant pressure) the pressure settled
    double time = 0.0;        // the quench's simulated time
    double temperature = 0.0; // where it ended
};

// `sim` is left as it was; `lattice_box` is the scene's (walls, periodicity).
InherentNkk inherent_nkk(const Simulation& sim, const Scene& sc, const Box& lattice_box,
                         const Mixture& m);

} // namespace grains
