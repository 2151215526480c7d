// The event queue's generic watched condition: checked every k steps, it stops the run at the
// first check where it holds and records that step. A free grain (no contacts) moves as
// x = x0 + v t exactly, so the crossing step is known in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "events.hpp"
#include "helpers.hpp"
#include "simulation.hpp"

namespace grains {
namespace {

Simulation free_grain(double v, double dt) {
    State st = State::from_snapshot(test::one_grain_between_walls(1.5));
    st.vx[0] = v;
    return Simulation(std::move(st), LinearSpring{}, dt);
}

// First step n with n v dt >= d, rounded up to a multiple of `every`.
long expected_check_step(double d, double v, double dt, long every) {
    const long n = static_cast<long>(std::ceil(d / (v * dt) - 1e-9));
    return (n + every - 1) / every * every;
}

TEST(EventsCondition, StopsAtTheFirstCheckWhereItHolds) {
    const double v = 0.5, dt = 1e-3, d = 0.0617;
    for (long every : {1L, 7L, 10L}) {
        Simulation sim = free_grain(v, dt);
        EventQueue q;
        std::vector<long> fired;
        q.schedule(
            {50, EventKind::sample, 0, [&](Simulation& s) { fired.push_back(s.step_index()); }});
        q.schedule(
            {400, EventKind::sample, 0, [&](Simulation& s) { fired.push_back(s.step_index()); }});
        q.schedule({1000, EventKind::stop, 0, nullptr});
        Watchers w;
        long checks = 0;
        w.condition = [&](Simulation& s) {
            ++checks;
            EXPECT_EQ(s.step_index() % every, 0);
            return s.state().ux[0] >= d;
        };
        w.condition_every = every;
        const RunReport r = run_events(sim, q, w);
        const long want = expected_check_step(d, v, dt, every);
        EXPECT_TRUE(r.condition_met) << every;
        EXPECT_TRUE(r.stopped);
        EXPECT_EQ(r.condition_step, want) << every;
        EXPECT_EQ(sim.step_index(), want);
        EXPECT_EQ(r.steps, want);
        EXPECT_EQ(checks, want / every);
        EXPECT_EQ(fired, (std::vector<long>{50})); // the one at 400 never came
    }
}

TEST(EventsCondition, NeverTrueRunsToTheEndOfTheQueue) {
    Simulation sim = free_grain(0.5, 1e-3);
    EventQueue q;
    q.schedule({300, EventKind::stop, 0, nullptr});
    Watchers w;
    w.condition = [](Simulation&) { return false; };
    w.condition_every = 25;
    const RunReport r = run_events(sim, q, w);
    EXPECT_FALSE(r.condition_met);
    EXPECT_EQ(r.condition_step, -1);
    EXPECT_EQ(sim.step_index(), 300);
}

// Steps are counted from the run's start, not from step 0 of the simulation.
TEST(EventsCondition, CountsFromTheRunsStart) {
    Simulation sim = free_grain(0.5, 1e-3);
    sim.advance(13);
    EventQueue q;
    q.schedule({1000, EventKind::stop, 0, nullptr});
    Watchers w;
    std::vector<long> at;
    w.condition = [&](Simulation& s) {
        at.push_back(s.step_index());
        return at.size() == 3;
    };
    w.condition_every = 20;
    const RunReport r = run_events(sim, q, w);
    EXPECT_EQ(at, (std::vector<long>{33, 53, 73}));
    EXPECT_EQ(r.condition_step, 73);
    EXPECT_EQ(r.steps, 60);
}

} // namespace
} // namespace grains
