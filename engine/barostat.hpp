#pragma once
// A box barostat for fully periodic scenes: the area A is a dynamical variable with mass W and
// damping gamma, W d2A/dt2 = P_inst - P_target - gamma dA/dt, the Langevin piston of Feller,
// Zhang, Pastor and Brooks (J. Chem. Phys. 103, 4613 (1995)) without its noise, which is
// Andersen's barostat (J. Chem. Phys. 72, 2384 (1980)) with a friction on the box; with a
// temperature, the piston's noise too (fluctuation-dissipation: the box's rate dA/dt is an
// Ornstein-Uhlenbeck process at that temperature, <W (dA/dt)^2> = k_B T), so with a thermostat
// on the grains the area samples the isothermal-isobaric ensemble. In real
// coordinates with eta = (dA/dt) / (2 A): dr/dt = v + eta r, dv/dt = F/m - eta v (peculiar
// velocities), P_inst = (1/(2A)) [sum_bodies M v^2 + molecular virial].
//
// Splitting of one step dt: box kick(dt/2) with P_inst of the current state, v *= exp(-eta dt/2),
// box and body centres scaled by exp(eta dt), the particles' velocity-Verlet step at that box,
// v *= exp(-eta dt/2), box kick(dt/2) with the new P_inst. The affine scaling is written into the
// displacements (u += (s - 1) (x_ref + u), references fixed), so the Verlet list's displacement
// criterion sees it and rebuilds when needed (conservatively: it sees absolute, not relative,
// motion); knob sites follow their bodies rigidly (orientation kept).
//
// Anisotropic option: Lx and Ly move apart, each through the area rate of its own direction,
// a_x = Ly dLx/dt and a_y = Lx dLy/dt (dA/dt = a_x + a_y), with W da_x/dt = P_xx - P_target -
// gamma a_x and likewise in y; P_xx = (1/A) [sum_bodies M vx^2 + sum_contacts f_x (X_A - X_B)].
// The splitting is the isotropic one with eta_x = a_x / A and eta_y = a_y / A in place of eta.
// The diagonal stress comes from its own pass over the list's contacts after each step, so the
// isotropic and the constant-volume paths keep their kernels.
#include <cstddef>
#include <cstdint>

#include "force_kernel.hpp"
#include "model/pair_law.hpp"
#include "state.hpp"
#include "verlet_list.hpp"

namespace grains {

struct BoxBarostat {
    double target_pressure = 0.0;
    double mass = 0.0;     // W (mass / area^2); <= 0: barostat_defaults()
    double damping = -1.0; // gamma (mass / (area^2 time)); < 0: critical damping for W
    bool isotropic = true; // false: Lx and Ly apart, driven by P_xx and P_yy
    // The piston's noise (Feller et al.): k_B T of the box's motion, 0 for none; the numbers
    // come from a Philox stream keyed on (seed, stream, step, half).
    double temperature = 0.0;
    std::uint64_t seed = 0, stream = 0;
};

// The box's linearised motion W d2A/dt2 = -(K/A) dA - gamma dA/dt has omega_b^2 = K / (W A).
// Defaults: W = M / A (M the total body mass), which puts omega_b = c / sqrt(A) with the sound
// speed c = sqrt(K A / M): the box rings about once per sound crossing, never faster than the
// grains can follow. gamma = 2 sqrt(K W / A) (critical). K is estimated from the linear springs:
// K = N_c eps / (4 A) (each contact a spring k = eps/s^2 at length ~ s) plus the kinetic pressure
// (an ideal gas's isothermal K), floored at the target pressure.
struct BarostatDefaults {
    double bulk_modulus = 0.0;
    double mass = 0.0;
    double damping = 0.0;
};
BarostatDefaults barostat_defaults(const State& st, const PairLaw& law, const ForceTotals& t,
                                   double target_pressure);

// The diagonal of the pressure tensor, P_xx and P_yy, kinetic and molecular virial parts, for a
// fully periodic box: one serial pass over the list's touching pairs (the forces of the current
// positions must be in st.fx, st.fy for the knob sites' molecular correction).
struct DiagonalStress {
    double xx = 0.0, yy = 0.0;
};
DiagonalStress diagonal_stress(const State& st, const VerletList& list, const PairLaw& law);

// A piston or box too light (it rings faster than the step resolves) or damped so hard that
// exp(-gamma dt / W) wipes its motion out is a silent constant volume: std::invalid_argument.
void check_pressure_body(const char* what, double omega, double rate, double dt);

// v *= f for bodies (plain grains and cores); knob site velocities follow from the body's.
void scale_body_velocities(State& st, double f);
void scale_body_velocities(State& st, double fx, double fy);

// Box and body centres scaled by s about the origin; knob sites placed rigidly from the poses.
void scale_box_and_positions(State& st, double s);
void scale_box_and_positions(State& st, double sx, double sy);

} // namespace grains
