#pragma once
// Linear response of the driven, damped device: with u the displacements from
// the relaxed packing, (K - omega^2 M + i omega B) u = 0 on the free coordinates while the input
// grain's x is prescribed (its column moves to the right-hand side). One complex sparse LU per
// frequency gives G(omega) = |u_1x| / |u_3x| for an infinite window. Valid while no contact
// changes: the contact-breaking amplitude A0* follows from the response itself.
#include <complex>
#include <vector>

#include "model/pair_law.hpp"
#include "model/snapshot.hpp"

namespace grains {

struct LinearResponseSetup {
    int input = -1;  // driven grain (x prescribed)
    int output = -1; // measured grain (x)
    bool hold_input_y = false;
    double damping = 0.0; // b: F = -b v on every free coordinate
    // 0: continuous time. > 0: the exact harmonic steady state of the engine's integrator at
    // this step (velocity Verlet with Strang-split exact damping), so MD's time-step error is
    // the difference of the two.
    double dt = 0.0;
};

struct LinearResponsePoint {
    double omega = 0.0;
    std::complex<double> u_out; // output x amplitude per unit input amplitude
    double gain = 0.0;          // |u_out|
    double a0_break = 0.0;      // smallest input amplitude at which some contact opens
    int breaking_contact = -1;  // index into the contact enumeration (-2: a wall contact)
};

struct LinearResponse {
    std::vector<LinearResponsePoint> points;
    double wall_seconds = 0.0;
};

LinearResponse linear_response(const Snapshot& s, const PairLaw& law,
                               const LinearResponseSetup& setup, const std::vector<double>& omegas);

} // namespace grains
