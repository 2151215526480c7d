#include "piston_method.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "barostat.hpp"
#include "body_state.hpp"

namespace grains {

void PistonMethod::attach(const MethodSetup& s) {
    const State& st = s.st;
    if (!st.box.has_walls() || !st.box.periodic_x)
        throw std::invalid_argument("the wall piston needs walls in y and a periodic x: a fully "
                                    "periodic scene needs the box barostat");
    if (const IntegrationMethod* m = box_mover(s.others))
        throw std::invalid_argument(std::string("the wall piston and ") + m->name() +
                                    " exclude each other");
    if (!std::isfinite(piston_.target_pressure) || !std::isfinite(piston_.mass) ||
        !std::isfinite(piston_.damping))
        throw std::invalid_argument("piston target pressure, mass and damping must be finite");
    if (!(piston_.temperature >= 0.0) || !std::isfinite(piston_.temperature))
        throw std::invalid_argument("piston temperature must be >= 0 and finite");
    if (!(piston_.target_pressure > 0.0))
        throw std::invalid_argument("piston target pressure must be positive (grains without "
                                    "cohesion push the wall away at p <= 0), got " +
                                    std::to_string(piston_.target_pressure));
    const PistonDefaults d = piston_defaults(st, s.forces.law(), s.totals, piston_.target_pressure);
    if (!(piston_.mass > 0.0))
        piston_.mass = d.mass;
    if (piston_.damping < 0.0)
        piston_.damping = 2.0 * std::sqrt(d.stiffness * piston_.mass);
    check_pressure_body("wall piston", std::sqrt(d.stiffness / piston_.mass),
                        piston_.damping / piston_.mass, s.dt);
    wall_rate_ = 0.0;
    wall_force_ = top_wall_force(st, s.forces.law());
}

void PistonMethod::begin_run(State& st, ForceField& forces, const Exec& ex, double dt) {
    if (forces.fixed_network_requested())
        throw std::logic_error("the fixed contact network cannot follow a moving wall");
    // The state may have changed since the last step (positions, diameters): F_top afresh.
    forces.compute(st, ex);
    if (!st.bodies.empty())
        sum_body_forces(st);
    wall_force_ = top_wall_force(st, forces.law());
    noise_ = PistonNoise(piston_.mass, piston_.damping, piston_.temperature, 0.5 * dt, piston_.seed,
                         piston_.stream);
    load_ = piston_.target_pressure * st.box.Lx;
}

double PistonMethod::step_one(const Step& s) {
    wall_rate_ =
        noise_.apply(wall_rate_ + s.hdt * (wall_force_ - load_) / piston_.mass, s.index, 0);
    s.st.box.Ly += 2.0 * s.hdt * wall_rate_;
    return 0.0;
}

void PistonMethod::step_two(const Step& s) {
    wall_force_ = top_wall_force(s.st, s.forces.law());
    wall_rate_ =
        noise_.apply(wall_rate_ + s.hdt * (wall_force_ - load_) / piston_.mass, s.index, 1);
}

} // namespace grains
