#include "integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace grains {

using Clock = std::chrono::steady_clock;

Integrator::Integrator(std::size_t n_grains, double dt) : n_(n_grains), dt_(dt) {
    set_dt(dt);
    regroup();
}

void Integrator::set_dt(double dt) {
    if (!(dt > 0.0) || !std::isfinite(dt))
        throw std::invalid_argument("time step must be positive and finite");
    t_base_ = time_;
    step_base_ = step_;
    dt_ = dt;
    ++generation_;
}

void Integrator::set_damping(double b) {
    if (b > 0.0)
        for (const auto& m : added_)
            if (m->replaces_verlet())
                throw std::invalid_argument(std::string("damping b > 0 with ") + m->name() +
                                            ", whose friction replaces it on its grains");
    verlet_.set_damping(b);
    rigid_.set_damping(b);
    prescribed_.set_damping(verlet_.damping());
    ++generation_;
}

void Integrator::set_bodies(const State& st) {
    rigid_.set_bodies(st);
    body_sites_.clear();
    for (std::size_t b = 0; b < st.bodies.size(); ++b)
        body_sites_.emplace_back(st.bodies.first[b], st.bodies.first[b] + st.bodies.count[b]);
    regroup();
    ++generation_;
}

void Integrator::set_rotational_damping(double b_rot) {
    if (b_rot > 0.0 && rigid_.active()) // the method's attach refuses the other order
        for (const auto& m : added_)
            if (m->moves_bodies())
                throw std::invalid_argument(std::string("rotational damping > 0 with ") +
                                            m->name() +
                                            ", whose friction replaces it on the "
                                            "rigid bodies");
    rigid_.set_rotational_damping(b_rot);
    ++generation_;
}

void Integrator::regroup() {
    GrainGroup g;
    if (body_sites_.empty()) { // plain grains: exactly the groups of a scene without bodies
        g = prescribed_.active() ? GrainGroup::all_but(n_, prescribed_.grain())
                                 : GrainGroup::all(n_);
    } else {
        auto out = body_sites_;
        if (prescribed_.active()) {
            const std::size_t d = prescribed_.grain();
            for (const auto& [b, e] : body_sites_)
                if (d >= b && d < e)
                    throw std::invalid_argument("the driven grain " + std::to_string(d) +
                                                " is a site of a rigid body");
            out.emplace_back(d, d + 1);
            std::sort(out.begin(), out.end());
        }
        g = GrainGroup::all_outside(n_, out);
    }
    IntegrationMethod* grain_method = &verlet_;
    for (const auto& m : added_)
        if (m->replaces_verlet())
            grain_method = m.get();
    grain_method->set_group(g);
    if (grain_method != &verlet_)
        verlet_.set_group(GrainGroup{});
}

void Integrator::sequence() {
    // Rebuilt for every run, never kept across one: the integrator may have moved since.
    sequence_.clear();
    IntegrationMethod* grain_method = &verlet_;
    for (const auto& m : added_) {
        if (m->replaces_verlet())
            grain_method = m.get();
        else
            sequence_.push_back(m.get());
    }
    sequence_.push_back(grain_method);
    if (prescribed_.active())
        sequence_.push_back(&prescribed_);
    if (rigid_.active() && !grain_method->moves_bodies())
        sequence_.push_back(&rigid_);
}

void Integrator::start_drive(const Drive& d, State& st) {
    prescribed_.start(d, st, time_);
    try {
        regroup();
    } catch (...) {
        prescribed_.stop();
        regroup();
        throw;
    }
    ++generation_;
}

void Integrator::stop_drive() {
    prescribed_.stop();
    regroup();
    ++generation_;
}

void Integrator::add(std::unique_ptr<IntegrationMethod> m) {
    if (m->replaces_verlet() && verlet_.damping() > 0.0)
        throw std::invalid_argument(std::string(m->name()) +
                                    " replaces the damping b on its grains: set b = 0 first");
    added_.push_back(std::move(m));
    regroup();
    ++generation_;
}

void Integrator::remove_if(const std::function<bool(const IntegrationMethod&)>& pred) {
    std::erase_if(added_, [&](const std::unique_ptr<IntegrationMethod>& m) { return pred(*m); });
    regroup();
    ++generation_;
}

void Integrator::set_sampler(long every, bool reads_velocities) {
    sampler_every_ = every;
    sampler_next_ = every > 0 ? step_ + every : -1;
    sampler_reads_velocities_ = reads_velocities;
}

std::size_t Integrator::bytes() const {
    std::size_t b = verlet_.bytes() + rigid_.bytes();
    for (const auto& m : added_)
        b += m->bytes();
    return b;
}

void Integrator::run(State& st, ForceField& ff, const Exec& ex, long nsteps,
                     const std::function<void()>& sample) {
    const auto t_start = Clock::now();
    const double dt = dt_, hdt = 0.5 * dt_;
    // Unless a sampler or a method reads velocities, nothing looks at them between steps, so
    // each closing kick is deferred into the next step's opening pass (the drive rewrites its
    // grain's x and v every step, so it does not need the unfused path either).
    bool fuse = sampler_every_ == 0 || !sampler_reads_velocities_;
    bool totals = false;
    sequence();
    for (const IntegrationMethod* m : sequence_) {
        if (prescribed_.active() && !m->runs_with_drive())
            throw std::logic_error(std::string(m->name()) +
                                   " does not run with a prescribed drive");
        fuse = fuse && m->defers_closing();
        totals = totals || m->needs_step_totals();
    }
    ff.set_step_totals(totals);
    for (IntegrationMethod* m : sequence_)
        m->begin_run(st, ff, ex, dt);
    ff.prepare_run(st, ex);
    // One method on all grains (plain grains, Verlet): the force pass can apply both half-kicks
    // itself, so the opening pass only drifts (one pass over the velocities and forces less).
    // A one-step run never hands a kick to the force pass: it need not scan the masses for one.
    const StepKick* kick =
        nsteps > 1 && fuse && sequence_.size() == 1 ? sequence_[0]->step_kick(st) : nullptr;
    const long generation = generation_;
    // The plain lists, Verlet alone or Verlet and the drive, in the order sequence() gives them.
    const bool driven = prescribed_.active();
    const bool grains_only = sequence_.size() == (driven ? 2u : 1u) && sequence_[0] == &verlet_ &&
                             (!driven || sequence_[1] == &prescribed_);
    bool pending = false, kicked = false, touched = true; // a run starts: grains may have moved
    for (long s = 0; s < nsteps; ++s) {
        const bool timed = (step_ & (SampledClock::every - 1)) == 0;
        Clock::time_point t0, t1, t2;
        double lists0 = 0.0;
        if (timed)
            t0 = Clock::now();
        time_ = t_base_ + static_cast<double>(step_ + 1 - step_base_) * dt;
        const Step step{st, ff, ex, dt, hdt, step_, time_, pending, kicked, touched};
        double max_d2 = 0.0;
        auto widen = [&max_d2](double d2) {
            max_d2 = std::isfinite(d2) ? (d2 > max_d2 ? d2 : max_d2)
                                       : std::numeric_limits<double>::infinity();
        };
        if (grains_only) { // direct calls: a virtual one per method is ~3% of a 30-grain step
            widen(verlet_.step_one(step));
            if (driven)
                widen(prescribed_.step_one(step));
        } else {
            for (IntegrationMethod* m : sequence_)
                widen(m->step_one(step));
        }
        pending = touched = false;
        if (timed) {
            t1 = Clock::now();
            lists0 = ff.list().build_seconds();
        }
        kicked = ff.compute_step(st, ex, max_d2, step_, s + 1 < nsteps ? kick : nullptr);
        if (timed)
            t2 = Clock::now();
        if (kicked) {
            // both kicks done: the next opening pass drifts
        } else if (fuse && s + 1 < nsteps) {
            pending = true; // applied by the next step's opening pass
        } else if (grains_only) {
            if (driven)
                prescribed_.step_two(step);
            verlet_.step_two(step);
        } else {
            for (auto m = sequence_.rbegin(); m != sequence_.rend(); ++m)
                (*m)->step_two(step);
        }
        ++step_;
        if (timed) {
            const auto t3 = Clock::now();
            ++timed_steps_;
            timed_integration_ += std::chrono::duration<double>((t1 - t0) + (t3 - t2)).count();
            timed_forces_ += std::chrono::duration<double>(t2 - t1).count() -
                             (ff.list().build_seconds() - lists0);
        }
        if (step_ == sampler_next_) { // a comparison, not a division, on every step
            sampler_next_ += sampler_every_;
            if (sampler_clock_.due()) {
                const auto ts = Clock::now();
                sample();
                sampler_clock_.add(seconds_since(ts));
            } else {
                sample();
            }
            sampler_clock_.count();
            touched = true; // the sampler had the state: trust only a measurement
            if (generation_ != generation)
                throw std::logic_error("a sampler changed the drive, damping or time step inside "
                                       "the step loop: do it from an event between advances");
        }
    }
    steps_ += nsteps;
    loop_ += seconds_since(t_start);
}

Timings Integrator::timings(double list_seconds) const {
    Timings t;
    const double scale =
        timed_steps_ > 0 ? static_cast<double>(steps_) / static_cast<double>(timed_steps_) : 0.0;
    t.forces = timed_forces_ * scale;
    t.integration = timed_integration_ * scale;
    t.sampling = sampler_clock_.estimate();
    t.neighbour_lists = list_seconds;
    t.loop = loop_;
    t.steps = steps_;
    // One preempted sample, scaled by 64, can overstate a part: the parts never exceed the
    // measured loop time less its exactly timed list builds.
    const double parts = t.forces + t.integration + t.sampling;
    const double room = std::max(0.0, loop_ - list_seconds);
    if (parts > room && parts > 0.0) {
        const double f = room / parts;
        t.forces *= f;
        t.integration *= f;
        t.sampling *= f;
    }
    return t;
}

} // namespace grains
