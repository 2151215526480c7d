// The engine's time-step choice against closed forms: the requested step or the stability
// limit's fraction, the damping bound m_min / (2 b), a whole number of steps per drive period,
// and each refusal with the numbers it broke.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "model/lattice.hpp"
#include "model/linear_spring.hpp"
#include "model/stability.hpp"
#include "time_step.hpp"

using namespace grains;

namespace {

using Reason = TimeStepRefusal::Reason;

// The N = 30 two-mass lattice at contact: m_min = 0.01.
Snapshot lattice() {
    LatticeSpec l;
    MassSpec m;
    m.pattern = MassPattern::b;
    m.m_small = 0.01;
    m.ratio = 10.0;
    Snapshot s = hexagonal_lattice(l);
    assign_masses(s, l, m);
    return s;
}

double limit_of(const Snapshot& s) {
    return estimate_stability(s, LinearSpring{1.0}).dt_limit;
}

TimeStepResult choose(const TimeStepParams& p, const Snapshot& s) {
    return choose_time_step(p, estimate_stability(s, LinearSpring{1.0}),
                            *std::min_element(s.mass.begin(), s.mass.end()));
}

TEST(TimeStep, AutomaticIsTheSafetyFractionOfTheLimit) {
    const Snapshot s = lattice();
    TimeStepParams p;
    p.dt_safety = 0.25;
    const TimeStepResult r = choose(p, s);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.choice.dt_limit, limit_of(s));
    EXPECT_DOUBLE_EQ(r.choice.dt_limit, 2.0 / r.choice.omega_max_estimate);
    EXPECT_EQ(r.choice.dt, 0.25 * r.choice.dt_limit);
}

TEST(TimeStep, DampingBoundsTheAutomaticStep) {
    const Snapshot s = lattice();
    TimeStepParams p;
    p.damping = 10.0; // 0.5 m_min / b = 5e-4, below 0.1 of the limit
    const TimeStepResult r = choose(p, s);
    ASSERT_TRUE(r.ok());
    ASSERT_LT(0.5 * 0.01 / 10.0, 0.1 * r.choice.dt_limit);
    EXPECT_EQ(r.choice.dt, 0.5 * 0.01 / 10.0);
}

TEST(TimeStep, WholeNumberOfStepsPerDrivePeriod) {
    const Snapshot s = lattice();
    const double limit = limit_of(s);
    for (const double omega : {0.3, 14.9, 100.0}) {
        TimeStepParams p;
        p.drive = true;
        p.omega = omega;
        p.steps_per_period = 64;
        const TimeStepResult r = choose(p, s);
        ASSERT_TRUE(r.ok()) << omega;
        const double period = 2.0 * M_PI / omega;
        const double k = std::max(64.0, std::ceil(period / (0.1 * limit)));
        EXPECT_EQ(r.choice.dt, period / k) << omega;
        EXPECT_LE(r.choice.dt, 0.1 * limit * (1.0 + 1e-15)) << omega;
        EXPECT_NEAR(period / r.choice.dt, k, 1e-9 * k) << omega;
    }
}

TEST(TimeStep, RequestedStepIsKeptBelowTheLimit) {
    const Snapshot s = lattice();
    TimeStepParams p;
    p.dt = 0.5 * limit_of(s);
    p.drive = true; // a requested step is not rounded to the period
    p.omega = 14.9;
    const TimeStepResult r = choose(p, s);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.choice.dt, p.dt);
}

TEST(TimeStep, RefusalsCarryTheirNumbers) {
    const Snapshot s = lattice();
    const double limit = limit_of(s);
    TimeStepParams above;
    above.dt = 1.2 * limit;
    TimeStepResult r = choose(above, s);
    EXPECT_EQ(r.refusal.reason, Reason::above_limit);
    EXPECT_EQ(r.refusal.bound, limit);
    EXPECT_EQ(r.choice.dt, above.dt);

    TimeStepParams overdamped;
    overdamped.dt = 0.01;
    overdamped.damping = 10.0; // (b/m_min) dt = 10 > 2
    r = choose(overdamped, s);
    EXPECT_EQ(r.refusal.reason, Reason::overdamped);
    EXPECT_DOUBLE_EQ(r.refusal.ratio, 10.0);
    EXPECT_DOUBLE_EQ(r.refusal.bound, 2.0 * 0.01 / 10.0);

    TimeStepParams strong;
    strong.damping = 1e12; // m_min / (2 b) = 5e-15, below 1e-9 of the limit
    r = choose(strong, s);
    EXPECT_EQ(r.refusal.reason, Reason::damping_too_strong);
    EXPECT_DOUBLE_EQ(r.refusal.bound, 0.5 * 0.01 / 1e12);
    EXPECT_EQ(r.refusal.scale, limit);

    TimeStepParams slow;
    slow.drive = true;
    slow.omega = 1e-320; // the period overflows
    r = choose(slow, s);
    EXPECT_EQ(r.refusal.reason, Reason::unusable);
}

} // namespace
