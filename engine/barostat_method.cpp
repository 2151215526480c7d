#include "barostat_method.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "body_state.hpp"

namespace grains {

void BarostatMethod::attach(const MethodSetup& s) {
    const State& st = s.st;
    if (st.box.has_walls() || !st.box.periodic_x)
        throw std::invalid_argument("the box barostat needs a fully periodic box: a walled scene "
                                    "needs the piston");
    if (const IntegrationMethod* m = box_mover(s.others))
        throw std::invalid_argument(std::string("the box barostat and ") + m->name() +
                                    " exclude each other");
    if (!std::isfinite(baro_.target_pressure) || !std::isfinite(baro_.mass) ||
        !std::isfinite(baro_.damping))
        throw std::invalid_argument("barostat target, mass and damping must be finite");
    if (!(baro_.temperature >= 0.0) || !std::isfinite(baro_.temperature))
        throw std::invalid_argument("barostat temperature must be >= 0 and finite");
    const BarostatDefaults d =
        barostat_defaults(st, s.forces.law(), s.totals, baro_.target_pressure);
    if (!(baro_.mass > 0.0))
        baro_.mass = d.mass;
    if (baro_.damping < 0.0)
        baro_.damping = 2.0 * std::sqrt(d.bulk_modulus * baro_.mass / st.box.area());
    check_pressure_body("box barostat", std::sqrt(d.bulk_modulus / (baro_.mass * st.box.area())),
                        baro_.damping / baro_.mass, s.dt);
    area_rate_ = rate_x_ = rate_y_ = 0.0;
    if (baro_.isotropic) {
        // s.totals are molecular already where there are bodies (MethodSetup): not again.
        baro_p_ = (s.totals.virial_pairs + body_mv2(st)) / (2.0 * st.box.area());
    } else {
        stress_ = diagonal_stress(st, s.forces.list(), s.forces.law());
        baro_p_ = 0.5 * (stress_.xx + stress_.yy);
    }
}

double BarostatMethod::instantaneous_pressure(const State& st, const ForceField& forces,
                                              ForceTotals t) const {
    if (!st.bodies.empty())
        add_molecular_virial(st, forces.law(), t);
    return (t.virial_pairs + body_mv2(st)) / (2.0 * st.box.area());
}

void BarostatMethod::begin_run(State& st, ForceField& forces, const Exec& ex, double dt) {
    if (forces.fixed_network_requested())
        throw std::logic_error("the fixed contact network cannot follow a changing box");
    noise_ = PistonNoise(baro_.mass, baro_.damping, baro_.temperature, 0.5 * dt, baro_.seed,
                         baro_.stream);
    // The state may have changed since the last step (velocities, diameters): P afresh.
    if (baro_.isotropic) {
        const ForceTotals t = forces.compute_with_totals(st, ex);
        if (!st.bodies.empty())
            sum_body_forces(st);
        baro_p_ = instantaneous_pressure(st, forces, t);
    } else {
        forces.compute(st, ex);
        if (!st.bodies.empty())
            sum_body_forces(st);
        stress_ = diagonal_stress(st, forces.list(), forces.law());
    }
}

double BarostatMethod::step_one(const Step& s) {
    State& st = s.st;
    const double hdt = s.hdt, w = baro_.mass, p = baro_.target_pressure;
    if (baro_.isotropic) {
        area_rate_ = noise_.apply(area_rate_ + hdt * (baro_p_ - p) / w, s.index, 0);
        const double eta = area_rate_ / (2.0 * st.box.area()); // d ln L / dt
        shrink_x_ = std::exp(-eta * hdt);
        scale_body_velocities(st, shrink_x_);
        scale_box_and_positions(st, std::exp(2.0 * eta * hdt));
        return 0.0;
    }
    rate_x_ = noise_.apply(rate_x_ + hdt * (stress_.xx - p) / w, s.index, 0, 0);
    rate_y_ = noise_.apply(rate_y_ + hdt * (stress_.yy - p) / w, s.index, 0, 1);
    const double eta_x = rate_x_ / st.box.area(), eta_y = rate_y_ / st.box.area(); // d ln L/dt
    shrink_x_ = std::exp(-eta_x * hdt);
    shrink_y_ = std::exp(-eta_y * hdt);
    scale_body_velocities(st, shrink_x_, shrink_y_);
    scale_box_and_positions(st, std::exp(2.0 * eta_x * hdt), std::exp(2.0 * eta_y * hdt));
    return 0.0;
}

void BarostatMethod::step_two(const Step& s) {
    State& st = s.st;
    const double hdt = s.hdt, w = baro_.mass, p = baro_.target_pressure;
    if (baro_.isotropic) {
        scale_body_velocities(st, shrink_x_);
        baro_p_ = instantaneous_pressure(st, s.forces, s.forces.step_totals());
        area_rate_ = noise_.apply(area_rate_ + hdt * (baro_p_ - p) / w, s.index, 1);
        return;
    }
    scale_body_velocities(st, shrink_x_, shrink_y_);
    stress_ = diagonal_stress(st, s.forces.list(), s.forces.law());
    rate_x_ = noise_.apply(rate_x_ + hdt * (stress_.xx - p) / w, s.index, 1, 0);
    rate_y_ = noise_.apply(rate_y_ + hdt * (stress_.yy - p) / w, s.index, 1, 1);
    area_rate_ = rate_x_ + rate_y_;
    baro_p_ = 0.5 * (stress_.xx + stress_.yy);
}

} // namespace grains
