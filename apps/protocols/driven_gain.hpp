#pragma once
// The gain's driven run (paper Eq. Gain, Appendix A): port 3 driven at drive.omega from the
// relaxed packing, ports 1 and 3 sampled every gain.sample_every steps inside the step loop into
// streaming single-bin DFTs at omega0 (the whole window and each half) and at the four bins
// beside it, contact changes counted once a period after the fixed network gave up.
#include <cstddef>
#include <functional>
#include <vector>

#include "protocols/scene.hpp"
#include "simulation.hpp"

namespace grains {

struct DrivenGain {
    double gain = 0.0, gain_first_half = 0.0, gain_second_half = 0.0;
    double side_bins = 0.0;                        // largest |F1| / |F3| of the bins l +- 1, 2
    double f1_amplitude = 0.0, f3_amplitude = 0.0; // 2 |F| / M: the sinusoids' amplitudes
    double coordinate_scale = 0.0; // largest of the output's diameter and the box sides
    long samples = 0, steps = 0, steps_per_period = 0;
    double dt = 0.0, delta = 0.0; // time step and sampling interval
    long fixed_network_fallback_step = -1;
    std::size_t contact_changes = 0; // sampled once a period once the network gave up
    std::vector<double> u1, u3;      // every sample, when gain.record
};

// Drives the relaxed `sim` (damping and the fixed network as the scene says) for gain.periods;
// progress(done, total) is called with steps about a hundred times.
DrivenGain run_driven_gain(const Scene& sc, Simulation& sim,
                           const std::function<void(double, double)>& progress = {});

} // namespace grains
