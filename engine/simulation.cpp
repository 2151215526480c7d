#include "simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

#include "body_state.hpp"

namespace grains {

Simulation::Simulation(State st, PairLaw law, double dt, int threads, double skin,
                       TimingLedger* ledger)
    : st_(std::move(st)), forces_(law, skin), integrator_(st_.size(), dt), ledger_(ledger) {
    set_threads(threads);
    forces_.select(st_.box);
    if (!st_.bodies.empty())
        integrator_.set_bodies(st_);
    last_good_ = LastGood{st_, 0.0};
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
}

void Simulation::set_rotational_damping(double b_rot) {
    integrator_.set_rotational_damping(b_rot);
}

void Simulation::use_absolute_positions() {
    if (integrator_.prescribed().active()) // the drive writes displacements from the reference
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

void Simulation::attach_method(std::unique_ptr<IntegrationMethod> m) {
    const ForceTotals t = compute_forces_and_totals();
    std::vector<const IntegrationMethod*> others;
    for (const auto& o : integrator_.added())
        others.push_back(o.get());
    m->attach(MethodSetup{st_, forces_, t, integrator_.dt(), integrator_.damping(),
                          integrator_.rotational_damping(), others});
    integrator_.add(std::move(m));
}

void Simulation::advance(long n) {
    if (n <= 0)
        return;
    const std::function<void()> sample = [this] { sampler_(*this); };
    arena_->execute([&] { integrator_.run(st_, forces_, exec_, n, sample); });
    flush_timings();
}

SimulationReport Simulation::report() const {
    return {kernel_name(), integrator_.drift_checks(),
            st_.bytes() + forces_.list().bytes() + integrator_.bytes()};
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
    t.kernels = forces_.kernel_counts();
    return t;
}

void Simulation::add_minimiser_time(double seconds, const Timings& during) {
    minimiser_loop_ += seconds;
    minimiser_moves_ += std::max(0.0, seconds - during.forces - during.neighbour_lists);
    flush_timings();
}

void Simulation::flush_timings() {
    if (!ledger_.ledger)
        return;
    const Timings now = timings();
    ledger_.ledger->add(now - flushed_);
    flushed_ = now;
}

std::string Simulation::kernel_name() const {
    // What the next run steps, from the method list: the pair law's kernel, the grains' method
    // (Verlet, or a thermostat in its place), rigid bodies unless that one moves them, and the
    // methods added beside them (a barostat).
    const auto short_name = [](const IntegrationMethod& m) {
        std::string_view what = m.name();
        if (what.starts_with("the "))
            what.remove_prefix(4);
        return std::string(what);
    };
    const IntegrationMethod* grains = nullptr;
    std::string added;
    for (const auto& m : integrator_.added()) {
        if (m->replaces_verlet())
            grains = m.get();
        else
            added += " + " + short_name(*m);
    }
    std::string name = forces_.kernel_name();
    name += grains ? " + " + short_name(*grains)
                   : (integrator_.damping() > 0.0 ? " + verlet<damping>" : " + verlet");
    if (!st_.bodies.empty() && !(grains && grains->moves_bodies()))
        name +=
            integrator_.rotational_damping() > 0.0 ? " + rigid<rotational damping>" : " + rigid";
    name += added;
    if (st_.absolute_positions)
        name += " [absolute positions]";
    if (forces_.list().valid() && forces_.list().uniform_diameter() > 0.0)
        name += " [one diameter]";
    return name;
}

} // namespace grains
