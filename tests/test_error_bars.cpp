// A stated error must bound the error it stands for: the MD gain's
// error_estimate against the exact linear response of the same packing, across windows and time
// steps, and in the stiff cases (mass ratio 1e4, strong damping).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "io/scene_file.hpp"
#include "measurements/measure.hpp"
#include "protocols/prepare_scene.hpp"
#include "protocols/scene.hpp"

using namespace grains;

namespace {

struct Checked {
    double gain, linear, estimate;
};

Checked measure(const std::vector<std::string>& sets) {
    const Scene sc = parse_scene(builtin_device_scene(), "dev", sets);
    PreparedScene p = prepare_scene(sc, 1);
    const nlohmann::json j = measure_gain(sc, p);
    EXPECT_FALSE(j["contacts_changed"].get<bool>());
    const Checked c{j["gain"].get<double>(), j["gain_linear"].get<double>(),
                    j["error_estimate"].get<double>()};
    const nlohmann::json& parts = j["error_parts"];
    EXPECT_DOUBLE_EQ(parts["window"].get<double>() + parts["time_step"].get<double>() +
                         parts["resolution"].get<double>(),
                     c.estimate);
    return c;
}

} // namespace

TEST(ErrorBars, BoundTheActualErrorAcrossWindowsAndTimeSteps) {
    // The convergence table's axes (window T and steps per period), shortened to keep it quick.
    const std::vector<std::vector<std::string>> rows = {
        {"gain.periods=100"},
        {"gain.periods=1000"},
        {"gain.periods=3000"},
        {"gain.periods=10000"},
        {"gain.periods=1000", "gain.sample_every=8"},
        {"gain.periods=1000", "dynamics.steps_per_period=80"},
        {"gain.periods=1000", "dynamics.steps_per_period=128"},
        {"gain.periods=1000", "dynamics.steps_per_period=512"}};
    for (const auto& sets : rows) {
        const Checked c = measure(sets);
        const double actual = std::abs(c.gain - c.linear);
        EXPECT_GE(c.estimate, actual) << sets.back() << ": stated error below the actual one";
        EXPECT_LE(c.estimate, 10.0 * actual) << sets.back() << ": stated error far too large";
    }
}

TEST(ErrorBars, DiscreteLinearResponseIsTheIntegratorsSteadyState) {
    // With a coarse step the steady-state MD gain (the window's second half, after the start-up
    // transient) moves with the time step; the linear response of the integrator's own
    // recurrence follows it to 1e-6, the continuous one is ~1% away.
    const Scene sc = parse_scene(builtin_device_scene(), "dev",
                                 {"gain.periods=30000", "dynamics.steps_per_period=80"});
    PreparedScene p = prepare_scene(sc, 1);
    const nlohmann::json j = measure_gain(sc, p);
    const double g2 = j["gain_second_half"], g0 = j["gain_linear"];
    const double gdt = j["error_parts"]["gain_linear_at_dt"];
    EXPECT_GT(std::abs(g2 - g0), 5e-3 * g0);
    EXPECT_LT(std::abs(g2 - gdt), 1e-6 * g0);
}

TEST(ErrorBars, HoldInStiffCases) {
    // Mass ratio 1e4 (drive in the heavy grains' band) and strong damping, against linear
    // response.
    for (const auto& sets : std::vector<std::vector<std::string>>{
             {"masses.ratio=1e4", "dynamics.damping=1", "gain.periods=100", "drive.omega=0.2"},
             {"dynamics.damping=1", "gain.periods=1000"},
             {"dynamics.damping=10", "gain.periods=300", "drive.omega=3"}}) {
        const Checked c = measure(sets);
        EXPECT_LE(std::abs(c.gain - c.linear), c.estimate) << sets[0] << " " << sets[1];
        EXPECT_LE(c.estimate, 10.0 * std::abs(c.gain - c.linear)) << sets[0] << " " << sets[1];
    }
    // At b = 30 the response at port 1 (~1e-12 of the drive) is below what MD resolves in 100
    // periods: the stated error must say so (cover the whole difference and exceed G itself).
    const Checked c = measure({"dynamics.damping=30", "gain.periods=100"});
    EXPECT_LE(std::abs(c.gain - c.linear), c.estimate);
    EXPECT_GT(c.estimate, c.gain);
}

TEST(ErrorBars, HoldWhereTheOutputIsBelowACoordinatesRounding) {
    // Far above the band the response at port 1 is ~1e-68 of the drive: the output never moves,
    // so the window and side bins see nothing; the stated error must still cover the gain the
    // linear response gives (it is the rounding of a coordinate, eps L with L the box's largest
    // side, over the drive amplitude).
    const Checked far = measure({"drive.omega=1e9", "gain.periods=50"});
    EXPECT_EQ(far.gain, 0.0);
    EXPECT_GT(far.linear, 0.0);
    EXPECT_LE(far.linear, far.estimate);
    EXPECT_LT(far.estimate, 3e-9) << "the floor is eps L / A0, 1.3e-9 for the device's L = 6";
    // Where the output moves by more than a coordinate's rounding the floor is not added.
    const Scene sc = parse_scene(builtin_device_scene(), "dev", {"gain.periods=100"});
    PreparedScene p = prepare_scene(sc, 1);
    const nlohmann::json j = measure_gain(sc, p);
    EXPECT_EQ(j["error_parts"]["resolution"].get<double>(), 0.0);
    EXPECT_TRUE(j["resolved"].get<bool>());
}
