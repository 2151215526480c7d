#pragma once
// Building a State of rigid knobbed bodies, placing their sites from the poses, summing site
// forces onto bodies, the molecular virial and the kinetic temperature.
#include <cstddef>
#include <vector>

#include "force_kernel.hpp"
#include "model/box.hpp"
#include "model/knobbed_body.hpp"
#include "model/pair_law.hpp"
#include "state.hpp"

namespace grains {

struct BodySpec {
    double x = 0.0, y = 0.0, theta = 0.0;
    double vx = 0.0, vy = 0.0, omega = 0.0;
    double mass = 1.0;
    double inertia = 0.0;  // <= 0: default_moment_of_inertia(mass, sigma)
    KnobGeometry geometry; // n_knobs = 0: a plain disk (no angle, no rotation)
};

// Sites body by body (core, then knobs in order of angle). Bodies without knobs become plain
// grains. Throws std::invalid_argument on a bad geometry, mass or inertia.
State make_body_state(const Box& box, double eps, const std::vector<BodySpec>& bodies);

// Rewrites every knob site's displacement and velocity from its body's pose and velocities.
// The displacement changes by the minimum image of the move, so a site stays continuous across
// the reference wraps of list builds (the list's displacement-based rebuild keeps working).
void place_sites(State& st);
void place_body_sites(State& st, std::size_t b);
// Knob site velocities v + omega x r from the body's (after a kick).
void set_site_velocities(State& st, std::size_t b);

// Removes the bodies' centre-of-mass velocity, mass-weighted (plain grains and body cores;
// knob sites, massless, take their body's velocities again).
void remove_total_momentum(State& st);

// Body force = sum of its site forces; torque = sum (r_site - R_body) x f_site.
void sum_body_forces(State& st);
void sum_body_force(State& st, std::size_t b);

// Turns the site virials of `t` into molecular ones: pair term sum f . (R_A - R_B) between
// body centres, wall term F d_A with d_A the body centre's distance; rotation carries none.
void add_molecular_virial(const State& st, const PairLaw& law, ForceTotals& t);

// Sum over bodies of M v^2 (knob sites are massless and add nothing).
double body_mv2(const State& st);
// Translational plus, with rigid bodies, rotational kinetic energy.
double kinetic_energy(const State& st);
// The virial pressure (no kinetic term), as the relaxation and the device use it.
double virial_pressure(const State& st, const ForceTotals& t, bool include_walls = true);
// p = (1/(2A)) [sum_bodies M v^2 + virial]: the kinetic term added; rotation carries none.
double pressure_with_kinetic(const State& st, const ForceTotals& t, bool include_walls = true);

// Bodies: plain grains plus composite bodies. Kinetic energies and the degrees of freedom the
// temperature divides by: 2 per body (translation) less 2 when the total momentum is fixed,
// plus 1 per composite body (rotation; all have I > 0). T = 2 (K_trans + K_rot) / dof.
struct KineticTemperature {
    double translational = 0.0; // sum M v^2 / 2
    double rotational = 0.0;    // sum I omega^2 / 2
    long dof_translational = 0;
    long dof_rotational = 0;
    double temperature = 0.0;
    std::size_t bodies = 0;
};
KineticTemperature kinetic_temperature(const State& st, bool momentum_fixed);

} // namespace grains
