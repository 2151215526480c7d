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
    verlet_.set_group(GrainGroup::all(n_));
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
    verlet_.set_damping(b);
    rigid_.set_damping(b);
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
    rigid_.set_rotational_damping(b_rot);
    ++generation_;
}

void Integrator::regroup() {
    if (body_sites_.empty()) { // plain grains: exactly the groups of a scene without bodies
        verlet_.set_group(prescribed_.active() ? GrainGroup::all_but(n_, prescribed_.grain())
                                               : GrainGroup::all(n_));
        return;
    }
    auto out = body_sites_;
    if (prescribed_.active()) {
        const std::size_t g = prescribed_.grain();
        for (const auto& [b, e] : body_sites_)
            if (g >= b && g < e)
                throw std::invalid_argument("the driven grain " + std::to_string(g) +
                                            " is a site of a rigid body");
        out.emplace_back(g, g + 1);
        std::sort(out.begin(), out.end());
    }
    verlet_.set_group(GrainGroup::all_outside(n_, out));
}

void Integrator::start_drive(const Drive& d, State& st) {
    prescribed_.start(d, st, time_);
    try {
        regroup();
    } catch (...) {
        prescribed_.stop();
        throw;
    }
    ++generation_;
}

void Integrator::stop_drive() {
    prescribed_.stop();
    regroup();
    ++generation_;
}

void Integrator::set_sampler(long every, bool reads_velocities) {
    sampler_every_ = every;
    sampler_next_ = every > 0 ? step_ + every : -1;
    sampler_reads_velocities_ = reads_velocities;
}

namespace {

double largest(const std::vector<double>& chunk) {
    double m = 0.0;
    for (double v : chunk)
        m = v > m ? v : m;
    return m;
}

} // namespace

double Integrator::drift_and_check_list(State& st, const VerletList& list, const Exec& ex,
                                        const double* uxr, const double* uyr) {
    const double half_skin = 0.5 * list.skin();
    // Every coordinate the bound covers stays within half the skin of one at the build.
    const double scale = list.build_scale() + half_skin;
    // Read the build positions only where the last step's speed, with room to grow, could
    // carry the bound past half the skin.
    if (bound_.known_for(list.builds()) && bound_.after(dt_ * 1.25 * speed_, scale) < half_skin) {
        verlet_.drift_measuring_speed(st, ex, chunk_v2_.data());
        speed_ = std::sqrt(largest(chunk_v2_)); // +inf where anything is non-finite
        bound_.add(dt_ * speed_, scale);
        if (bound_.proves_below(half_skin)) {
            ++drift_checks_.bounded;
#ifndef NDEBUG
            const double d2 = list.max_displacement2(st, ex);
            if (!(d2 <= bound_.value() * bound_.value()))
                throw std::logic_error("displacement bound " + std::to_string(bound_.value()) +
                                       " below a measured displacement " +
                                       std::to_string(std::sqrt(d2)));
#endif
            // No rebuild, as a measurement would have found. Only the list reads this 0: a
            // kicking force pass ran on the list, never on the fixed network.
            return 0.0;
        }
        ++drift_checks_.remeasured;
        const double d2 = list.max_displacement2(st, ex); // the speed grew: measure
        bound_.set_measured(d2, list.builds());
        return d2;
    }
    ++drift_checks_.measured;
    verlet_.drift(st, ex, uxr, uyr, chunk_d2_.data(), chunk_v2_.data());
    speed_ = std::sqrt(largest(chunk_v2_));
    const double d2 = largest(chunk_d2_);
    bound_.set_measured(d2, list.builds());
    return d2;
}

void Integrator::run(State& st, ForceField& ff, const Exec& ex, long nsteps,
                     const std::function<void(Simulation&)>& sample, Simulation& owner) {
    const auto t_start = Clock::now();
    const double dt = dt_, hdt = 0.5 * dt_;
    verlet_.prepare(st, dt);
    const bool bodies = rigid_.active();
    if (bodies)
        rigid_.prepare(st, ex, dt);
    ff.prepare_run(st, ex);
    chunk_d2_.resize(ex.n_chunks(st.size()));
    chunk_v2_.resize(ex.n_chunks(st.size()));
    const double* dh = verlet_.damp_half();
    const bool drive = prescribed_.active();
    // Unless a sampler reads velocities, nothing looks at them between steps, so each closing
    // kick is deferred into the next step's opening pass (the drive rewrites its grain's x and
    // v every step, so it does not need the unfused path either).
    const bool fuse = sampler_every_ == 0 || !sampler_reads_velocities_;
    // Plain grains all moved by Verlet: the force pass can apply both half-kicks itself, so the
    // opening pass only drifts (one pass over the velocities and forces less).
    // A one-step run never hands a kick to the force pass: it need not scan the masses for one.
    const StepKick* kick =
        nsteps > 1 && fuse && !drive && !bodies ? verlet_.step_kick(st) : nullptr;
    const long generation = generation_;
    bool pending = false, kicked = false;
    bound_.forget(); // grains may have been moved since the last run
    for (long s = 0; s < nsteps; ++s) {
        const bool timed = (step_ & (SampledClock::every - 1)) == 0;
        Clock::time_point t0, t1, t2;
        double lists0 = 0.0;
        if (timed)
            t0 = Clock::now();
        const double* uxr = ff.ux_ref();
        const double* uyr = ff.uy_ref();
        double max_d2;
        if (kicked) {
            max_d2 = drift_and_check_list(st, ff.list(), ex, uxr, uyr);
        } else {
            verlet_.kick_drift(st, ex, pending, uxr, uyr, chunk_d2_.data());
            max_d2 = largest(chunk_d2_);
        }
        time_ = t_base_ + static_cast<double>(step_ + 1 - step_base_) * dt;
        if (drive) { // the prescribed grain moved too
            const double d2 = prescribed_.kick_drift(st, pending, time_, hdt, dt, dh, uxr, uyr);
            max_d2 = std::isfinite(d2) ? (d2 > max_d2 ? d2 : max_d2)
                                       : std::numeric_limits<double>::infinity();
        }
        if (bodies) {
            const double d2 = rigid_.kick_drift(st, ex, pending, uxr, uyr);
            max_d2 = std::isfinite(d2) ? (d2 > max_d2 ? d2 : max_d2)
                                       : std::numeric_limits<double>::infinity();
        }
        pending = false;
        if (timed) {
            t1 = Clock::now();
            lists0 = ff.list().build_seconds();
        }
        const std::size_t builds = ff.list().builds();
        kicked = ff.compute_step(st, ex, max_d2, step_, s + 1 < nsteps ? kick : nullptr);
        if (ff.list().builds() != builds)
            bound_.start_at_build(ff.list().builds());
        if (timed)
            t2 = Clock::now();
        if (kicked) {
            // both kicks done: the next opening pass drifts
        } else if (fuse && s + 1 < nsteps) {
            pending = true; // applied by the next step's opening pass
        } else {
            verlet_.kick(st, ex);
            if (bodies)
                rigid_.kick(st, ex);
            if (drive)
                prescribed_.kick(st, hdt, dh);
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
                sample(owner);
                sampler_clock_.add(seconds_since(ts));
            } else {
                sample(owner);
            }
            sampler_clock_.count();
            bound_.forget(); // the sampler had the state: trust only a measurement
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
