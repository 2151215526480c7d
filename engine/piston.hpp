#pragma once
// A piston for walled scenes: the top wall (y = Ly) is a body of mass W (mass) with damping
// gamma, pressed down by the force p Lx and pushed up by the grains' total force on it,
// W d2Ly/dt2 = F_top - p Lx - gamma dLy/dt. The bottom wall stays at y = 0; grains are not
// rescaled (the wall moves, as a real piston does), so the time-averaged force on the wall is
// the pressure times Lx, kinetic part included. With gamma = 0, H = K + E + W (dLy/dt)^2 / 2 +
// p Lx Ly is conserved (the NPH ensemble of a wall-bounded system).
//
// Splitting of one step dt (velocity Verlet of grains and wall together): wall kick(dt/2) with
// F_top of the current state, Ly += dt dLy/dt, the grains' velocity-Verlet step (their opening
// kick uses the forces stored before Ly moved, so both bodies kick from one configuration), wall
// kick(dt/2) with the new F_top; the damping is applied exactly, dLy/dt *= exp(-gamma dt/(2W)),
// after each half-kick.
#include <cstdint>

#include "force_kernel.hpp"
#include "model/pair_law.hpp"
#include "state.hpp"

namespace grains {

struct WallPiston {
    double target_pressure = 0.0;
    double mass = 0.0;     // W; <= 0: piston_defaults()
    double damping = -1.0; // gamma; < 0: critical damping for W and the packing's stiffness
    // The wall's noise (a Langevin piston): k_B T of its motion, 0 for none, so that
    // <W (dLy/dt)^2> = k_B T; the numbers come from a Philox stream keyed on (seed, stream,
    // step, half).
    double temperature = 0.0;
    std::uint64_t seed = 0, stream = 0;
};

// The wall's linearised motion W d2Ly/dt2 = -k dLy - gamma dLy/dt has k = K Lx / Ly (K the
// bulk modulus as barostat_defaults() estimates it: springs, kinetic pressure, floored at the
// target). Defaults: W = M, the total body mass, so omega_w = sqrt(k / W) = c / Ly with the
// sound speed c = sqrt(K A / M): one radian per sound crossing, below the grain column's lowest
// mode pi c / (2 Ly), so the grains follow the wall. gamma = 2 sqrt(k W) (critical).
struct PistonDefaults {
    double stiffness = 0.0; // k
    double mass = 0.0;
    double damping = 0.0;
};
PistonDefaults piston_defaults(const State& st, const PairLaw& law, const ForceTotals& t,
                               double target_pressure);

// F_top: the upward force of every site (knob sites included) on the top wall, from the same
// mirror-ghost law the force kernel applies (one serial pass: the same sum for any threads).
double top_wall_force(const State& st, const PairLaw& law);

} // namespace grains
