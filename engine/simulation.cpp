#include "simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "body_state.hpp"

namespace grains {

TimingLedger& timing_ledger() {
    static TimingLedger ledger;
    return ledger;
}

Simulation::Simulation(State st, LinearSpring law, double dt, int threads, double skin)
    : st_(std::move(st)), forces_(law, skin), integrator_(st_.size(), dt) {
    set_threads(threads);
    forces_.select(st_.box);
    if (!st_.bodies.empty())
        integrator_.set_bodies(st_);
    name_kernels();
    last_good_ = st_;
}

Simulation::~Simulation() {
    flush_timings();
}

void Simulation::set_threads(int threads) {
    if (threads < 1)
        throw std::invalid_argument("threads must be >= 1, got " + std::to_string(threads));
    exec_.threads = threads;
    arena_ = std::make_unique<tbb::task_arena>(threads);
}

void Simulation::set_damping(double b) {
    integrator_.set_damping(b);
    name_kernels();
}

void Simulation::set_rotational_damping(double b_rot) {
    integrator_.set_rotational_damping(b_rot);
    name_kernels();
}

void Simulation::resize_all(double factor) {
    for (double& d : st_.diameter)
        d *= factor;
    invalidate_structure();
}

void Simulation::resize_grain(std::size_t i, double factor) {
    if (i >= st_.size())
        throw std::invalid_argument("resize grain " + std::to_string(i) + " out of range");
    st_.diameter[i] *= factor;
    invalidate_structure();
}

void Simulation::use_absolute_positions() {
    if (driving()) // the drive writes displacements from the reference
        throw std::logic_error("absolute positions while a drive runs: stop the drive first");
    st_.use_absolute_positions();
    invalidate_structure();
}

void Simulation::start_drive(const Drive& d) {
    if (st_.absolute_positions) {
        st_.use_reference_positions();
        invalidate_structure();
    }
    integrator_.start_drive(d, st_);
}

void Simulation::invalidate_structure() {
    integrator_.note_configuration_change();
    forces_.invalidate();
}

void Simulation::compute_forces() {
    if (force_calls_.due()) {
        const auto t0 = std::chrono::steady_clock::now();
        const double lists0 = forces_.list().build_seconds();
        arena_->execute([&] { forces_.compute(st_, exec_); });
        force_calls_.add(seconds_since(t0) - (forces_.list().build_seconds() - lists0));
    } else {
        arena_->execute([&] { forces_.compute(st_, exec_); });
    }
    force_calls_.count();
}

ForceTotals Simulation::compute_forces_and_totals() {
    ForceTotals t;
    arena_->execute([&] { t = forces_.compute_with_totals(st_, exec_); });
    if (!st_.bodies.empty()) {
        sum_body_forces(st_);
        add_molecular_virial(st_, forces_.law(), t);
    }
    flush_timings();
    return t;
}

namespace {

// A piston or box too light (it rings faster than the step resolves) or damped so hard that
// exp(-gamma dt / W) wipes its motion out is a silent constant volume: refused.
void check_pressure_body(const char* what, double omega, double rate, double dt) {
    if (!(omega * dt <= 0.5) || !(rate * dt <= 2.0)) {
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "%s: its mass and damping give omega dt = %.3g and (damping / mass) dt = "
                      "%.3g at the time step %.4g; they must stay at most 0.5 and 2 (a heavier "
                      "or less damped piston)",
                      what, omega * dt, rate * dt, dt);
        throw std::invalid_argument(buf);
    }
}

} // namespace

void Simulation::set_barostat(const BoxBarostat& b) {
    if (st_.box.has_walls() || !st_.box.periodic_x)
        throw std::invalid_argument("the box barostat needs a fully periodic box: a walled scene "
                                    "needs the piston");
    if (piston_on_)
        throw std::invalid_argument("the box barostat and the wall piston exclude each other");
    if (!std::isfinite(b.target_pressure) || !std::isfinite(b.mass) || !std::isfinite(b.damping))
        throw std::invalid_argument("barostat target, mass and damping must be finite");
    const ForceTotals t = compute_forces_and_totals();
    const BarostatDefaults d = barostat_defaults(st_, forces_.law(), t, b.target_pressure);
    baro_ = b;
    if (!(baro_.mass > 0.0))
        baro_.mass = d.mass;
    if (baro_.damping < 0.0)
        baro_.damping = 2.0 * std::sqrt(d.bulk_modulus * baro_.mass / st_.box.area());
    check_pressure_body("box barostat", std::sqrt(d.bulk_modulus / (baro_.mass * st_.box.area())),
                        baro_.damping / baro_.mass, integrator_.dt());
    baro_on_ = true;
    area_rate_ = rate_x_ = rate_y_ = 0.0;
    if (baro_.isotropic) {
        baro_p_ = instantaneous_pressure(t);
    } else {
        stress_ = diagonal_stress(st_, forces_.list(), forces_.law());
        baro_p_ = 0.5 * (stress_.xx + stress_.yy);
    }
    forces_.set_step_totals(baro_.isotropic); // the anisotropic box takes its own pass
    integrator_.note_configuration_change();
}

void Simulation::clear_barostat() {
    baro_on_ = false;
    area_rate_ = rate_x_ = rate_y_ = 0.0;
    forces_.set_step_totals(false);
    integrator_.note_configuration_change();
}

void Simulation::set_piston(const WallPiston& p) {
    if (!st_.box.has_walls() || !st_.box.periodic_x)
        throw std::invalid_argument("the wall piston needs walls in y and a periodic x: a fully "
                                    "periodic scene needs the box barostat");
    if (baro_on_)
        throw std::invalid_argument("the wall piston and the box barostat exclude each other");
    if (!std::isfinite(p.target_pressure) || !std::isfinite(p.mass) || !std::isfinite(p.damping))
        throw std::invalid_argument("piston target pressure, mass and damping must be finite");
    if (!(p.target_pressure > 0.0))
        throw std::invalid_argument("piston target pressure must be positive (grains without "
                                    "cohesion push the wall away at p <= 0), got " +
                                    std::to_string(p.target_pressure));
    const ForceTotals t = compute_forces_and_totals();
    piston_ = p;
    if (!(piston_.mass > 0.0))
        piston_.mass = piston_defaults(st_, forces_.law(), t, p.target_pressure).mass;
    const PistonDefaults d = piston_defaults(st_, forces_.law(), t, p.target_pressure);
    if (piston_.damping < 0.0)
        piston_.damping = 2.0 * std::sqrt(d.stiffness * piston_.mass);
    check_pressure_body("wall piston", std::sqrt(d.stiffness / piston_.mass),
                        piston_.damping / piston_.mass, integrator_.dt());
    piston_on_ = true;
    wall_rate_ = 0.0;
    wall_force_ = top_wall_force(st_, forces_.law());
    integrator_.note_configuration_change();
}

void Simulation::clear_piston() {
    piston_on_ = false;
    wall_rate_ = 0.0;
    integrator_.note_configuration_change();
}

void Simulation::advance_piston(long n) {
    if (driving())
        throw std::logic_error("the wall piston does not run with a prescribed drive");
    if (forces_.fixed_network_requested())
        throw std::logic_error("the fixed contact network cannot follow a moving wall");
    // The state may have changed since the last step (positions, diameters): F_top afresh.
    forces_.compute(st_, exec_);
    if (!st_.bodies.empty())
        sum_body_forces(st_);
    wall_force_ = top_wall_force(st_, forces_.law());
    const double hdt = 0.5 * integrator_.dt(), w = piston_.mass;
    const double damp = std::exp(-piston_.damping * hdt / w);
    const double load = piston_.target_pressure * st_.box.Lx;
    for (long s = 0; s < n; ++s) {
        wall_rate_ = (wall_rate_ + hdt * (wall_force_ - load) / w) * damp;
        st_.box.Ly += 2.0 * hdt * wall_rate_;
        integrator_.run(st_, forces_, exec_, 1, sampler_, *this);
        wall_force_ = top_wall_force(st_, forces_.law());
        wall_rate_ = (wall_rate_ + hdt * (wall_force_ - load) / w) * damp;
    }
}

double Simulation::instantaneous_pressure(ForceTotals t) {
    if (!st_.bodies.empty())
        add_molecular_virial(st_, forces_.law(), t);
    return (t.virial_pairs + body_mv2(st_)) / (2.0 * st_.box.area());
}

void Simulation::advance_barostat(long n) {
    if (driving())
        throw std::logic_error("the box barostat does not run with a prescribed drive");
    if (forces_.fixed_network_requested())
        throw std::logic_error("the fixed contact network cannot follow a changing box");
    if (!baro_.isotropic) {
        advance_anisotropic_box(n);
        return;
    }
    // The state may have changed since the last step (velocities, diameters): P_inst afresh.
    {
        const ForceTotals t = forces_.compute_with_totals(st_, exec_);
        if (!st_.bodies.empty())
            sum_body_forces(st_);
        baro_p_ = instantaneous_pressure(t);
    }
    const double hdt = 0.5 * integrator_.dt(), w = baro_.mass;
    const double damp = std::exp(-baro_.damping * hdt / w);
    for (long s = 0; s < n; ++s) {
        area_rate_ = (area_rate_ + hdt * (baro_p_ - baro_.target_pressure) / w) * damp;
        const double eta = area_rate_ / (2.0 * st_.box.area()); // d ln L / dt
        const double shrink = std::exp(-eta * hdt);
        scale_body_velocities(st_, shrink);
        scale_box_and_positions(st_, std::exp(2.0 * eta * hdt));
        integrator_.run(st_, forces_, exec_, 1, sampler_, *this);
        scale_body_velocities(st_, shrink);
        baro_p_ = instantaneous_pressure(forces_.step_totals());
        area_rate_ = (area_rate_ + hdt * (baro_p_ - baro_.target_pressure) / w) * damp;
    }
}

void Simulation::advance_anisotropic_box(long n) {
    forces_.compute(st_, exec_);
    if (!st_.bodies.empty())
        sum_body_forces(st_);
    stress_ = diagonal_stress(st_, forces_.list(), forces_.law());
    const double hdt = 0.5 * integrator_.dt(), w = baro_.mass, p = baro_.target_pressure;
    const double damp = std::exp(-baro_.damping * hdt / w);
    for (long s = 0; s < n; ++s) {
        rate_x_ = (rate_x_ + hdt * (stress_.xx - p) / w) * damp;
        rate_y_ = (rate_y_ + hdt * (stress_.yy - p) / w) * damp;
        const double ex = rate_x_ / st_.box.area(), ey = rate_y_ / st_.box.area(); // d ln L/dt
        const double shrink_x = std::exp(-ex * hdt), shrink_y = std::exp(-ey * hdt);
        scale_body_velocities(st_, shrink_x, shrink_y);
        scale_box_and_positions(st_, std::exp(2.0 * ex * hdt), std::exp(2.0 * ey * hdt));
        integrator_.run(st_, forces_, exec_, 1, sampler_, *this);
        scale_body_velocities(st_, shrink_x, shrink_y);
        stress_ = diagonal_stress(st_, forces_.list(), forces_.law());
        rate_x_ = (rate_x_ + hdt * (stress_.xx - p) / w) * damp;
        rate_y_ = (rate_y_ + hdt * (stress_.yy - p) / w) * damp;
        area_rate_ = rate_x_ + rate_y_;
        baro_p_ = 0.5 * (stress_.xx + stress_.yy);
    }
}

void Simulation::advance(long n) {
    if (n <= 0)
        return;
    if (baro_on_) {
        arena_->execute([&] { advance_barostat(n); });
        flush_timings();
        return;
    }
    if (piston_on_) {
        arena_->execute([&] { advance_piston(n); });
        flush_timings();
        return;
    }
    arena_->execute([&] { integrator_.run(st_, forces_, exec_, n, sampler_, *this); });
    flush_timings();
}

double Simulation::kinetic_energy() const {
    double k = 0.0;
    for (std::size_t i = 0; i < st_.size(); ++i)
        k += 0.5 * (st_.vx[i] * st_.vx[i] + st_.vy[i] * st_.vy[i]) / st_.inv_mass[i];
    const RigidBodies& rb = st_.bodies; // knob sites are massless: 1/inv_mass = 0 above
    for (std::size_t b = 0; b < rb.size(); ++b)
        k += 0.5 * rb.inertia[b] * rb.omega[b] * rb.omega[b];
    return k;
}

double Simulation::pressure(const ForceTotals& t, bool include_walls) const {
    const double vir = t.virial_pairs + (include_walls ? t.virial_walls : 0.0);
    return vir / (2.0 * st_.box.area());
}

double Simulation::pressure_with_kinetic(const ForceTotals& t, bool include_walls) const {
    double mv2 = 0.0; // twice the translational kinetic energy of the bodies
    for (std::size_t i = 0; i < st_.size(); ++i)
        mv2 += (st_.vx[i] * st_.vx[i] + st_.vy[i] * st_.vy[i]) / st_.inv_mass[i];
    return pressure(t, include_walls) + mv2 / (2.0 * st_.box.area());
}

std::size_t Simulation::bytes() const {
    return st_.bytes() + forces_.list().bytes() + integrator_.bytes();
}

Timings Simulation::timings() const {
    // List builds outside the step loop (minimiser, measurements) are counted inside it too:
    // a small overstatement of the loop's list share, never of the total.
    Timings t = integrator_.timings(forces_.list().build_seconds());
    // The minimiser's force calls are sampled too; they cannot take longer than it ran.
    const double calls = force_calls_.estimate();
    t.forces += minimiser_loop_ > 0.0 ? std::min(calls, minimiser_loop_) : calls;
    t.integration += minimiser_moves_;
    t.loop += minimiser_loop_;
    return t;
}

void Simulation::add_minimiser_time(double seconds, const Timings& during) {
    minimiser_loop_ += seconds;
    minimiser_moves_ += std::max(0.0, seconds - during.forces - during.neighbour_lists);
    flush_timings();
}

void Simulation::flush_timings() {
    const Timings now = timings();
    timing_ledger().add(now - flushed_);
    flushed_ = now;
}

std::string Simulation::kernel_name() const {
    std::string name = kernel_name_;
    if (st_.absolute_positions)
        name += " [absolute positions]";
    if (forces_.list().valid() && forces_.list().uniform_diameter() > 0.0)
        name += " [one diameter]";
    return name;
}

void Simulation::name_kernels() {
    kernel_name_ =
        std::string(forces_.kernel_name()) + (damping() > 0.0 ? " + verlet<damping>" : " + verlet");
    if (has_bodies())
        kernel_name_ += rotational_damping() > 0.0 ? " + rigid<rotational damping>" : " + rigid";
}

} // namespace grains
