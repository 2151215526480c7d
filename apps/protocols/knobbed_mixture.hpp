#pragma once
// The crystallisation runs' mixture: which grains carry knobs, their bodies, a trajectory's
// restartable configuration, and the measurements taken along the way (N_kk / N, T, area).
#include <cstddef>
#include <string>
#include <vector>

#include "body_state.hpp"
#include "model/snapshot.hpp"
#include "protocols/scene.hpp"
#include "simulation.hpp"
#include "voronoi_nkk.hpp"

namespace grains {

struct Mixture {
    std::vector<BodySpec> bodies;
    std::vector<bool> knobbed;
    std::vector<std::size_t> core; // core site of each body in the State
};

// The lattice's sites spread over the (opened) box; the knobbed grains are chosen per initial
// condition, orientations and thermal velocities at the start temperature per (ic, copy), so
// the copies of one initial condition are independent hot starts of the same mixture.
Mixture make_mixture(const Scene& sc, const Snapshot& lattice, std::size_t ic, std::size_t copy);

// The time step (dynamics.dt or dt_safety times the body bound), refused above the stability
// limit or when the start temperature is too hot for it (SceneError naming the key).
double crystallize_dt(const Scene& sc, const State& st);

// What a trajectory can be rebuilt from, exactly: every body's pose and velocities, the box,
// the simulated time, and the resolved time step and barostat parameters. A round of umbrella
// sampling, uninterrupted or resumed, always starts a fresh Simulation from one of these, so
// both follow the same arithmetic.
struct RestartPoint {
    std::vector<BodySpec> bodies;
    double lx = 0.0, ly = 0.0;
    double time = 0.0;
    double dt = 0.0;
    double baro_mass = 0.0, baro_damping = -1.0; // resolved at the first start
};

// The box barostat's (or piston's) coupling at constant pressure: the coupling time tau_p
// (crystallize.barostat_time, or one fifth of the cooling's time m_min / (2 b), at most a tenth of
// melt_time or 2), and the mass and damping it gives, with the liquid's bulk modulus taken at its
// lower bound p: W = p tau_p^2 / (4 pi^2 A) for the box, W = (p Lx / Ly) (tau_p / 2 pi)^2 for the
// piston, damping critical for that stiffness. crystallize.barostat_mass and barostat_damping,
// where set, replace them. Floors, where the scene does not set the mass: an automatic tau_p's box
// is no lighter than the cold packing's ring at omega dt = 0.5 allows, and a piston no lighter than
// the lightest body; floored, the liquid's box rings with ring_time, slower than tau_p.
struct BarostatCoupling {
    double time = 0.0, mass = 0.0, damping = 0.0;
    double ring_time = 0.0; // 2 pi sqrt(W / stiffness) at the liquid's lower-bound stiffness
    bool floored = false;
};
double barostat_time_of(const Scene& sc, const std::vector<BodySpec>& bodies);
BarostatCoupling barostat_coupling(const Scene& sc, const Box& box,
                                   const std::vector<BodySpec>& bodies, double dt);
// The cold packing's stiffness against the box's motion (box: K_c / A_c; piston: K_c Lx^2 /
// A_c), with K_c = sqrt(3) eps / (2 sigma^2) the hexagonal spring network's bulk modulus on the
// crystal's area A_c = N sqrt(3) / 2 sigma^2.
double cold_barostat_stiffness(const Scene& sc, const Box& box, std::size_t n_bodies);

// The start of a trajectory: the mixture's bodies in the lattice's box, the scene's barostat
// coupling (resolved), at time step dt.
RestartPoint start_point(const Scene& sc, const Box& box, const Mixture& m, double dt);

// The current configuration of `sim`, whose sites were built from `m` (body order kept).
RestartPoint restart_point_of(const Simulation& sim, const Mixture& m, double time,
                              double baro_mass, double baro_damping);

// A Simulation on `c` with the scene's ensemble (box barostat when fully periodic, the piston
// between walls) and, when `cooling`, the damping on translation and rotation.
Simulation start_trajectory(const Scene& sc, const Box& lattice_box, const RestartPoint& c,
                            bool cooling);
// The barostat's (or piston's) resolved mass and damping, 0 / -1 when at constant volume.
void resolved_barostat(const Simulation& sim, double& mass, double& damping);

bool momentum_fixed(const Box& box);

// The largest crystallize.pressure the scene's box takes, and why (refused above it before any
// work). Box barostat (fully periodic): the box shrinks isotropically; at pressure p a hexagonal
// packing of the N cores has its neighbours at r = sigma / (1 + Delta), Delta = p sigma^2 /
// (sqrt(3) eps) (the pressure.target relation), so area N (sqrt(3)/2) r^2, a lower bound on the
// liquid's or the knobbed packing's; the box's shorter side, scaled with it, must stay above
// 1.2 times twice the neighbour range sigma + skin (the cell grid's minimum image, and a margin
// for the barostat's overshoot while it compresses the liquid). Piston (walls): the
// mirror-ghost wall force on a core is at most eps / sigma (its centre on the wall: beyond it the
// grain has left the box); the piston's load p Lx over the nx grains of a row along the wall must
// stay below an eighth of that, the margin the melt's force chains and the piston's first impact
// need (measured on scenes/crystallize.toml, 8 initial conditions: a third, p = 0.3, and with six
// knobs at offset 0.75 a quarter, p = 0.214, lost a core through a wall; an eighth and 0.15 ran).
struct PressureLimit {
    double value = 0.0;
    std::string reason;
};
PressureLimit crystallize_pressure_limit(const Scene& sc, const Snapshot& lattice);

// Whether a cold run may end: at constant volume always; at constant pressure once the pressure
// the piston (wall force / Lx) or the box barostat measures is within
// crystallize.pressure_tolerance of the target (a cold loose packing the piston has not yet
// compressed is not the end state).
// P_inst as the box barostat last saw it, or the piston's wall force / Lx; 0 without either.
double measured_pressure(const Simulation& sim);
bool pressure_settled(const Scene& sc, const Simulation& sim);

// N_kk of the body centres (core sites); throws naming the keys when a grain left the box.
VoronoiNkk mixture_nkk(const State& st, const Mixture& m, double sigma);

// Mean over grains of the local bond-orientational order |psi6_j| = |sum_k exp(6 i theta_jk)| / n_j
// over the Voronoi neighbours k of j (minimum images): 1 on a hexagonal lattice, ~0.3-0.5 in a
// dense liquid; tells the liquid start from a vibrating crystal.
double local_psi6(const State& st, const Mixture& m, double sigma);

// One sample of a trajectory: time, T, N_kk / N, area, phase (0 melt, 1 cooling), round.
struct PathSample {
    double time = 0.0, temperature = 0.0, nkk_over_n = 0.0, area = 0.0;
    int phase = 0;
    long round = 0;
    long nkk = 0;
    long edges = 0;    // grain-grain Voronoi edges
    double psi6 = 0.0; // mean local hexatic order (local_psi6)
    // At constant pressure, P_inst as the barostat (or the piston's wall force / Lx) saw it.
    double pressure = 0.0;
};
PathSample sample_of(const Simulation& sim, const Mixture& m, double sigma, double time, int phase,
                     long round);

} // namespace grains
