// Switching times as measurements (docs/model.md, "Switching times"): the error of t_s bounds
// its actual error where t_s is known in closed form, the steady-state rule extends a run that is
// too short and leaves one that is long enough alone, and the switch's F1 is half gain's |u1|.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/checks.hpp"
#include "io/scene_file.hpp"
#include "protocols/switching_run.hpp"
#include "run_binary.hpp"
#include "switching.hpp"

namespace fs = std::filesystem;
using namespace grains;

namespace {

// One synthetic run: amplitude a_before(t) until t_star, then an exponential approach from
// a_before(t_star) to a_after with time constant tau; x = a(t) sin(w t), w = 2 pi (period 1).
struct Synthetic {
    WindowedAmplitude f;
    double a_at_switch = 0.0;
};

template <class Before>
Synthetic synthetic(Before a_before, double a_after, double tau, double t_star, double t_total,
                    int per_period, std::size_t window, std::size_t hop) {
    const double w = 2 * M_PI, delta = 1.0 / per_period;
    std::vector<double> x;
    Synthetic s;
    s.a_at_switch = a_before(t_star);
    for (long n = 0; n * delta < t_total; ++n) {
        const double t = n * delta;
        const double a = t < t_star
                             ? a_before(t)
                             : a_after + (s.a_at_switch - a_after) * std::exp(-(t - t_star) / tau);
        x.push_back(a * std::sin(w * t));
    }
    s.f = sliding_window_amplitude(x, delta, 0.0, w, window, hop);
    return s;
}

// The instantaneous amplitude a_after + (a0 - a_after) exp(-t / tau) crosses `threshold` at:
double exact_crossing(double a0, double a_after, double tau, double threshold) {
    return tau * std::log((a0 - a_after) / (threshold - a_after));
}

} // namespace

TEST(SwitchingTimes, ErrorBoundsTheClosedFormOnExponentialApproaches) {
    // Both directions, time constants from below the window to 40 windows, two window/hop
    // choices: |t_s - closed form| <= the stated error, and the error is the window plus the
    // hop when the levels are exactly steady (no threshold part).
    const double a_on = 1.0, a_off = 5e-3, t_star = 400, per_period = 32;
    for (const auto& [window_periods, hop_periods] : {std::pair{10, 2}, std::pair{4, 1}})
        for (const double tau : {3.0, 20.0, 80.0, 400.0}) {
            const std::size_t window = window_periods * per_period, hop = hop_periods * per_period;
            const double total = t_star + 12 * tau + 50;
            const Synthetic down = synthetic([&](double) { return a_on; }, a_off, tau, t_star,
                                             total, per_period, window, hop);
            const Synthetic up = synthetic([&](double) { return a_off; }, a_on, tau, t_star, total,
                                           per_period, window, hop);
            const SteadyLevel on = steady_level(down.f, t_star), off = steady_level(up.f, t_star);
            EXPECT_NEAR(on.f, a_on / 2, 1e-9); // |DFT| / M: half the amplitude
            EXPECT_NEAR(off.f, a_off / 2, 1e-11);
            EXPECT_LT(on.rel_error, 1e-9);
            const double thr = std::sqrt(a_on * a_off);
            for (const auto& [run, a_after] : {std::pair{&down, a_off}, std::pair{&up, a_on}}) {
                const SwitchingTime ts = switching_time_with_error(
                    run->f, t_star, on, off, window_periods * 1.0, hop_periods * 1.0);
                const double exact = exact_crossing(run->a_at_switch, a_after, tau, thr);
                ASSERT_GT(ts.t, 0.0) << "tau " << tau;
                EXPECT_LE(std::abs(ts.t - exact), ts.error)
                    << "tau " << tau << " window " << window_periods << ": t_s " << ts.t
                    << " exact " << exact;
                EXPECT_NEAR(ts.error, window_periods + hop_periods, 1e-9);
                EXPECT_LT(ts.threshold_part, 1e-9);
                // Not vacuous: the error is at most a few times the window, and the actual
                // error, for slow approaches, a real part of it.
                if (tau >= 80.0) {
                    EXPECT_GT(std::abs(ts.t - exact), 0.2 * window_periods) << tau;
                }
            }
        }
}

TEST(SwitchingTimes, ThresholdPartCoversALevelStillDriftingAtTheSwitch) {
    // The on level still approaches its steady a_on as 5 exp(-t / 50) (1.2% at the switch, 2.9%
    // over the last quarter): the true threshold is sqrt(a_on a_off) with the steady a_on, the
    // measured one is off. A decay faster than a quarter (as the steady-state rule makes the
    // heavy grains' amplitude decay, 2 m_max / b < 2.5 m_max / b) leaves less than the drift
    // between the last two quarters, so the threshold part (t_s moved by it, through the same
    // extraction) covers the threshold's bias.
    const double a_on = 1.0, a_off = 1e-2, t_star = 300, per_period = 32, tau = 60;
    const std::size_t window = 10 * per_period, hop = 2 * per_period;
    auto before = [&](double t) { return a_on * (1.0 + 5.0 * std::exp(-t / 50.0)); };
    const Synthetic down =
        synthetic(before, a_off, tau, t_star, t_star + 800, per_period, window, hop);
    const Synthetic up = synthetic([&](double) { return a_off; }, a_on, tau, t_star, t_star + 800,
                                   per_period, window, hop);
    const SteadyLevel on = steady_level(down.f, t_star), off = steady_level(up.f, t_star);
    EXPECT_GT(on.drift, 0.01);
    const SwitchingTime ts = switching_time_with_error(down.f, t_star, on, off, 10.0, 2.0);
    const double exact = exact_crossing(down.a_at_switch, a_off, tau, std::sqrt(a_on * a_off));
    EXPECT_GT(ts.threshold_part, 0.0);
    // The threshold's bias (half the level's, in log) lies within the error given to it.
    EXPECT_LT(0.5 * std::log(on.f / (a_on / 2)), 0.5 * on.rel_error);
    EXPECT_NEAR(ts.error, 12.0 + ts.threshold_part, 1e-9);
    EXPECT_LE(std::abs(ts.t - exact), ts.error) << ts.t << " vs " << exact;
}

TEST(SwitchingTimes, WindowsOfEveryLengthAgreeWithinTheErrorWhenAModeRingsNearOmega0) {
    // After the switch a second mode rings at 1.08 omega0 (as the off state's modes do on the
    // device): a short window's bin takes it in, so F1 beats around the threshold and its first
    // crossing depends on the window's length. The band part (first to last crossing) keeps
    // every pair of window lengths within the larger of their errors.
    const double w = 2 * M_PI, wr = 1.08 * w, per_period = 32, t_star = 300;
    const double a_on = 1.0, a_off = 1e-2, tau = 30, r0 = 0.3, tau_r = 60;
    const double delta = 1.0 / per_period;
    std::vector<double> down, up;
    for (long n = 0; n * delta < t_star + 900; ++n) {
        const double t = n * delta, s = t - t_star;
        const double ring = s < 0 ? 0.0 : r0 * std::exp(-s / tau_r) * std::sin(wr * s);
        const double a_d = s < 0 ? a_on : a_off + (a_on - a_off) * std::exp(-s / tau);
        const double a_u = s < 0 ? a_off : a_on + (a_off - a_on) * std::exp(-s / tau);
        down.push_back(a_d * std::sin(w * t) + ring);
        up.push_back(a_u * std::sin(w * t) + ring);
    }
    struct Result {
        double window, t, error, band;
    };
    std::vector<Result> res;
    for (const double wp : {3.0, 5.0, 10.0, 20.0}) {
        const std::size_t window = static_cast<std::size_t>(wp * per_period), hop = 32;
        const WindowedAmplitude fd = sliding_window_amplitude(down, delta, 0.0, w, window, hop);
        const WindowedAmplitude fu = sliding_window_amplitude(up, delta, 0.0, w, window, hop);
        const SteadyLevel on = steady_level(fd, t_star), off = steady_level(fu, t_star);
        const SwitchingTime ts = switching_time_with_error(fd, t_star, on, off, wp, 1.0);
        ASSERT_GT(ts.t, 0.0) << wp;
        res.push_back({wp, ts.t, ts.error, ts.band_part});
    }
    EXPECT_GT(res.front().band, 0.0); // the 3-period window beats across the threshold
    // Without the band some pair would disagree: the part is needed, not decoration.
    bool needed = false;
    for (const Result& a : res)
        for (const Result& b : res)
            needed = needed || std::abs(a.t - b.t) > std::max(a.error - a.band, b.error - b.band);
    EXPECT_TRUE(needed);
    for (const Result& a : res)
        for (const Result& b : res)
            EXPECT_LE(std::abs(a.t - b.t), std::max(a.error, b.error))
                << "W = " << a.window << ": " << a.t << " +- " << a.error << "; W = " << b.window
                << ": " << b.t << " +- " << b.error;
}

TEST(SwitchingTimes, NeverCrossedHasNoTimeAndNoError) {
    const Synthetic flat = synthetic([](double) { return 1.0; }, 1.0, 10.0, 100, 300, 32, 320, 64);
    const SteadyLevel l = steady_level(flat.f, 100);
    SteadyLevel off = l;
    off.f = 1e-3;
    const SwitchingTime ts = switching_time_with_error(flat.f, 100, l, off, 10, 2);
    EXPECT_LT(ts.t, 0.0);
    EXPECT_EQ(ts.error, 0.0);
}

TEST(SwitchingTimes, SteadyPeriodsNeededAreTenHeavyDampingTimes) {
    // Device: m_L = 0.1, b = 1e-4, omega0 = 14.9: m_L / b = 1000 time units = 2371.4 periods.
    const double period = 2 * M_PI / 14.9;
    EXPECT_EQ(steady_periods_needed(0.1, 1e-4, 14.9), std::ceil(10 * 1000 / period));
    EXPECT_EQ(steady_periods_needed(0.1, 1e-4, 14.9), 23715.0);
    EXPECT_EQ(steady_periods_needed(0.1, 0.0, 14.9), 0.0);
}

// The plan a sweep prints before it runs counts the extension: at b = 1e-4 the device runs
// 23715 periods before the switch and after it (step mode), not the 2000 and 3000 asked.
TEST(SwitchingTimes, ThePlannedStepsCountTheExtensionToASteadyState) {
    const auto planned = [](const std::string& b) {
        return check_measurement(
            parse_scene(builtin_device_scene(), "dev.toml", {"dynamics.damping=" + b}),
            Measurement::switching);
    };
    const Scene sc = parse_scene(builtin_device_scene(), "dev.toml", {});
    const double dt = choose_time_step(sc, build_snapshot(sc)).dt;
    const double period = 2 * M_PI / sc.drive.omega;
    EXPECT_NEAR(static_cast<double>(planned("1e-4")), 2 * 23715.0 * period / dt, 2.0);
    // Damped fast enough that nothing is extended: the asked 2000 + 3000 periods.
    EXPECT_NEAR(static_cast<double>(planned("0.1")), (2000.0 + 3000.0) * period / dt,
                (2000.0 + 3000.0) * 1e-9 * period / dt + 2.0);
}

namespace {

fs::path scratch(const std::string& name) {
    const fs::path d =
        fs::temp_directory_path() / ("grains_ts_" + std::to_string(getpid()) + "_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

nlohmann::json run_json(const std::vector<std::string>& args, const fs::path& d,
                        std::string* log = nullptr) {
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--threads", "1", "--out", (d / "o").string()});
    const int rc = test_support::run_binary(GRAINS_BINARY, a, d / "log");
    const std::string text = test_support::slurp(d / "log");
    EXPECT_EQ(rc, 0) << text;
    if (log)
        *log = text;
    return nlohmann::json::parse(test_support::slurp(d / "o" / "summary.json"));
}

// A switching time as the result line prints it: "51.1 -12/+75".
std::string number_text_sided(double t, double lower, double upper) {
    char b[96];
    std::snprintf(b, sizeof b, "%.4g -%.2g/+%.2g", t, lower, upper);
    return b;
}

} // namespace

TEST(SwitchingTimes, TooShortARunBeforeTheSwitchIsExtendedAndSaysSo) {
    // b = 1e-2: m_L / b = 10 time units = 23.7 periods, so 10 m_max / b = 238 periods; 60 asked.
    const fs::path d = scratch("extend");
    std::string log;
    const nlohmann::json j =
        run_json({"switch", "--set", "dynamics.damping=1e-2", "--set", "switch.before_periods=60",
                  "--set", "switch.after_periods=60", "--set", "switch.window_periods=5", "--set",
                  "switch.hop_periods=1"},
                 d, &log);
    const nlohmann::json& s = j["steady_state"];
    EXPECT_TRUE(s["extended"].get<bool>());
    EXPECT_EQ(s["needed_periods"].get<double>(), 238.0);
    EXPECT_EQ(s["before_periods_requested"].get<double>(), 60.0);
    EXPECT_EQ(s["before_periods_used"].get<double>(), 238.0);
    EXPECT_EQ(s["after_periods_used"].get<double>(), 238.0);
    EXPECT_NE(log.find("extended switch.before_periods from 60 to 238 and switch.after_periods "
                       "from 60 to 238 periods"),
              std::string::npos)
        << log;
    EXPECT_NE(log.find("(runs extended to 10 m_max / b)"), std::string::npos) << log;
    // The time axis starts 238 periods before t*, not 60.
    EXPECT_NE(test_support::slurp(d / "o" / "switch.csv").find("\n-23"), std::string::npos);
    EXPECT_GT(j["t_s1_periods"].get<double>(), 0.0);
    EXPECT_GT(j["t_s1_error_periods"].get<double>(), 6.0 - 1e-9); // window 5 + hop 1 at least
    fs::remove_all(d);
}

TEST(SwitchingTimes, AnExtensionBeyondAMillionPeriodsIsRefusedNamingTheKeys) {
    // b = 1e-7: 10 m_max / b = 23714087 periods, beyond what the switch extends to by itself.
    const fs::path d = scratch("refuse");
    const int rc = test_support::run_binary(
        GRAINS_BINARY,
        {"switch", "--threads", "1", "--set", "dynamics.damping=1e-7", "--out", (d / "o").string()},
        d / "log");
    const std::string log = test_support::slurp(d / "log");
    EXPECT_EQ(rc, 2) << log;
    for (const char* want :
         {"key 'dynamics.damping' = 1e-07", "switch.before_periods", "switch.after_periods",
          "at least 10 m_max / b = 23714087 periods", "raise dynamics.damping to at least"})
        EXPECT_NE(log.find(want), std::string::npos) << want << "\n" << log;
    EXPECT_FALSE(fs::exists(d / "o" / "summary.json"));
    fs::remove_all(d);
}

TEST(SwitchingTimes, LongEnoughRunsAreRunAsAsked) {
    const fs::path d = scratch("pass");
    std::string log;
    const nlohmann::json j =
        run_json({"switch", "--set", "dynamics.damping=1e-2", "--set", "switch.before_periods=250",
                  "--set", "switch.after_periods=240"},
                 d, &log);
    const nlohmann::json& s = j["steady_state"];
    EXPECT_FALSE(s["extended"].get<bool>());
    EXPECT_EQ(s["before_periods_used"].get<double>(), 250.0);
    EXPECT_EQ(s["after_periods_used"].get<double>(), 240.0);
    EXPECT_EQ(log.find("extended"), std::string::npos) << log;
    // Steady: both levels constant within 5% over the last quarter (no warning; measured 0.16%
    // on, 1.6% off, where the off windows still beat), so the errors are the window (10) and the
    // hop (2) with a threshold part below a period.
    EXPECT_LT(j["F1_on_drift"].get<double>(), 0.05);
    EXPECT_LT(j["F1_off_drift"].get<double>(), 0.05);
    EXPECT_EQ(log.find("drifts"), std::string::npos) << log;
    for (const char* k : {"t_s1_error_parts", "t_s2_error_parts"}) {
        EXPECT_NEAR(j[k]["window"].get<double>(), 10.0, 1e-9) << k;
        EXPECT_NEAR(j[k]["hop"].get<double>(), 2.0, 1e-9) << k;
        EXPECT_LT(j[k]["threshold"].get<double>(), 1.0) << k;
    }
    EXPECT_TRUE(j["steady_state"]["passed"].get<bool>());
    EXPECT_TRUE(j["steady_state_passed"].get<bool>());
    EXPECT_EQ(log.find("steady-state check failed"), std::string::npos) << log;
    // The error on either side: the window below t_s (at most t_s itself), the band above it, the
    // hop and the threshold on both; their sum is the symmetric bound, kept as it was.
    for (const char* n : {"t_s1", "t_s2"}) {
        const std::string k = n;
        const nlohmann::json& parts = j[k + "_error_parts"];
        const double t = j[k + "_periods"], lo = j[k + "_error_lower_periods"],
                     up = j[k + "_error_upper_periods"];
        const double both = parts["hop"].get<double>() + parts["threshold"].get<double>();
        EXPECT_NEAR(lo, std::min(parts["window"].get<double>() + both, t), 1e-9) << k;
        EXPECT_NEAR(up, both + parts["band"].get<double>(), 1e-9) << k;
        EXPECT_LE(lo, t) << k;
        EXPECT_NEAR(j[k + "_error_periods"].get<double>(),
                    parts["window"].get<double>() + both + parts["band"].get<double>(), 1e-9)
            << k;
        EXPECT_NE(log.find(number_text_sided(t, lo, up)), std::string::npos)
            << number_text_sided(t, lo, up) << "\n"
            << log;
    }
    fs::remove_all(d);
}

// Undamped, nothing decays before the switch: the steady-state check fails and says so, in the
// result line and in summary.json (the plots read it there).
TEST(SwitchingTimes, AFailedSteadyStateCheckIsFlaggedInTheSummaryAndTheOutput) {
    const fs::path d = scratch("unsteady");
    std::string log;
    const nlohmann::json j =
        run_json({"switch", "--set", "dynamics.damping=0", "--set", "switch.before_periods=40",
                  "--set", "switch.after_periods=40", "--set", "switch.window_periods=5", "--set",
                  "switch.hop_periods=1"},
                 d, &log);
    EXPECT_FALSE(j["steady_state"]["passed"].get<bool>());
    EXPECT_FALSE(j["steady_state_passed"].get<bool>());
    EXPECT_NE(j["steady_state"]["failed_because"].get<std::string>().find("damping = 0"),
              std::string::npos);
    EXPECT_NE(log.find("[steady-state check failed: "), std::string::npos) << log;
    fs::remove_all(d);
}

TEST(SwitchingTimes, SwitchF1IsHalfOfGainsOutputAmplitude) {
    // The same on state (b = 1e-2) through `gain` and `switch`: gain's F1_amplitude is |u1|,
    // 2 |DFT| / M; switch's F1 is |DFT| / M of each window, half of it, and u1_amplitude_on is
    // 2 F1_on. They agree within gain's stated error (its window holds the start-up transient).
    const fs::path dg = scratch("gain"), ds = scratch("switch");
    const nlohmann::json g = run_json({"gain", "--set", "dynamics.damping=1e-2", "--set",
                                       "gain.periods=2000", "--set", "gain.p_off=0.032"},
                                      dg);
    const nlohmann::json s =
        run_json({"switch", "--set", "dynamics.damping=1e-2", "--set", "switch.before_periods=250",
                  "--set", "switch.after_periods=240"},
                 ds);
    const double a0 = g["on"]["amplitude"].get<double>();
    for (const char* state : {"on", "off"}) {
        const double u1 = g[state]["F1_amplitude"].get<double>();
        const double err = g[state]["error_estimate"].get<double>() * a0;
        const double f1 = s[std::string("F1_") + state].get<double>();
        EXPECT_EQ(s[std::string("u1_amplitude_") + state].get<double>(), 2.0 * f1);
        EXPECT_NEAR(2.0 * f1, u1, err) << state;
        EXPECT_NEAR(f1 / u1, 0.5, 0.02) << state; // not 1: the factor 2 is there
        // And the steady amplitude itself: gain's linear response.
        EXPECT_NEAR(2.0 * f1 / a0, g[state]["gain_linear"].get<double>(),
                    3e-3 * g[state]["gain_linear"].get<double>())
            << state;
    }
    fs::remove_all(dg);
    fs::remove_all(ds);
}

// A square wave holds the off state up to t* in a second run, so it has both levels: the same,
// bit for bit, as a step's from the same scene (each level comes from a run identical to t*).
TEST(SwitchingTimes, ASquareWaveHasTheStepsLevelsAndThreshold) {
    const fs::path ds = scratch("square_levels"), dq = scratch("step_levels");
    const std::vector<std::string> common = {
        "--set", "dynamics.damping=1e-2",   "--set", "switch.before_periods=250",
        "--set", "switch.window_periods=5", "--set", "switch.hop_periods=1"};
    std::vector<std::string> step = {"switch", "--set", "switch.after_periods=40"};
    std::vector<std::string> square = {
        "switch", "--set",          "switch.mode=square", "--set", "switch.half_periods=20",
        "--set",  "switch.cycles=1"};
    step.insert(step.end(), common.begin(), common.end());
    square.insert(square.end(), common.begin(), common.end());
    const nlohmann::json a = run_json(step, ds), q = run_json(square, dq);
    for (const char* k : {"F1_on", "F1_off", "threshold", "F1_on_drift", "F1_off_drift"})
        EXPECT_EQ(q[k].get<double>(), a[k].get<double>()) << k;
    EXPECT_GT(q["F1_on"].get<double>(), q["F1_off"].get<double>());
    EXPECT_TRUE(q["switches"].get<bool>());
    EXPECT_TRUE(q["steady_state_passed"].get<bool>());
    fs::remove_all(ds);
    fs::remove_all(dq);
}

// At b = 1e-2 both times (8.9 and 4.5 periods) lie below one window and hop (10 + 2): the
// summary marks them unresolved and the line stars them. At b = 1e-3 on->off (51 -12) is
// resolved, and off->on (16.5 -12, a lower end of 4.5) is not: a time is resolved where its
// lower end, not its value, is at least W + h.
TEST(SwitchingTimes, TimesBelowTheResolutionAreMarkedInTheSummaryAndTheLine) {
    const fs::path d = scratch("floor");
    std::string log;
    const nlohmann::json fast = run_json({"switch", "--set", "dynamics.damping=1e-2"}, d, &log);
    EXPECT_LT(fast["t_s1_periods"].get<double>(), 12.0);
    EXPECT_FALSE(fast["t_s1_resolved"].get<bool>());
    EXPECT_FALSE(fast["t_s2_resolved"].get<bool>());
    EXPECT_NE(log.find("* not resolved: its lower error reaches below the resolution W + h = 12 "
                       "periods"),
              std::string::npos)
        << log;
    const nlohmann::json slow = run_json({"switch"}, d, &log);
    EXPECT_GT(slow["t_s1_periods"].get<double>(), 12.0);
    EXPECT_TRUE(slow["t_s1_resolved"].get<bool>());
    EXPECT_GT(slow["t_s2_periods"].get<double>(), 12.0);
    EXPECT_FALSE(slow["t_s2_resolved"].get<bool>()) << slow.dump();
    for (const nlohmann::json* j : {&fast, &slow})
        for (const char* k : {"t_s1", "t_s2"}) {
            const std::string n = k;
            const double lower_end =
                (*j)[n + "_periods"].get<double>() - (*j)[n + "_error_lower_periods"].get<double>();
            EXPECT_EQ((*j)[n + "_resolved"].get<bool>(), lower_end >= 12.0) << n;
        }
    fs::remove_all(d);
}

// A level's scatter is the standard deviation of ln F1 over its quarter: 0 for a settled level,
// ln 3 for one that jumps between F and 3F and back (its sample deviation, n/(n-1) corrected);
// the steady-state check fails on it where the drift alone would pass.
TEST(SwitchingTimes, ALevelThatJumpsAboutHasTheScatterOfItsLogs) {
    WindowedAmplitude settled, jumping;
    for (int k = 1; k <= 100; ++k) {
        settled.t_end.push_back(k);
        settled.f.push_back(2e-8);
        jumping.t_end.push_back(k);
        jumping.f.push_back(k % 2 ? 1e-8 : 3e-8);
    }
    EXPECT_LT(steady_level(settled, 100.0).scatter, 1e-12); // exp(mean ln) rounds
    const SteadyLevel j = steady_level(jumping, 100.0);
    // 25 windows in (75, 100]: ln F1 - mean is +-ln(3)/2 up to the odd count's imbalance.
    EXPECT_NEAR(j.scatter, 0.5 * std::log(3.0) * std::sqrt(25.0 / 24.0), 0.02);
    EXPECT_LT(j.drift, 0.05) << "the drift alone does not see it";
}

// A switch sweep's row at b = 0 has no switching times: nan in sweep.csv, the crossings kept in
// the point's summary.
TEST(SwitchingTimes, ASweepRowWithoutDampingHasNoTimes) {
    const fs::path d = scratch("sweep_b0");
    const std::vector<std::string> a = {"sweep",
                                        "--measure",
                                        "switch",
                                        "--over",
                                        "dynamics.damping",
                                        "--values",
                                        "0",
                                        "--set",
                                        "switch.before_periods=300",
                                        "--set",
                                        "switch.after_periods=300",
                                        "--threads",
                                        "1",
                                        "--no-plot",
                                        "--out",
                                        (d / "o").string()};
    ASSERT_EQ(test_support::run_binary(GRAINS_BINARY, a, d / "log"), 0)
        << test_support::slurp(d / "log");
    const std::string csv = test_support::slurp(d / "o" / "sweep.csv");
    const auto fields = [](const std::string& line) {
        std::vector<std::string> out;
        for (std::stringstream in(line); in.good();) {
            std::string x;
            std::getline(in, x, ',');
            out.push_back(x);
        }
        return out;
    };
    const std::vector<std::string> names = fields(csv.substr(0, csv.find('\n'))),
                                   cells = fields(csv.substr(csv.find('\n') + 1));
    for (const char* k : {"t_s1_periods", "t_s2_periods", "t_s2_error_upper_periods"}) {
        const auto at = std::find(names.begin(), names.end(), k) - names.begin();
        ASSERT_LT(static_cast<std::size_t>(at), cells.size()) << k;
        EXPECT_EQ(cells[at], "nan") << k;
    }
    fs::remove_all(d);
}

// A time whose upper error is over five times itself (F1 crossing the threshold again long
// after: at b = 2e-4 here, on->off 175 -12/+9.6e2) is marked on the line; the device's default
// is not.
TEST(SwitchingTimes, ATimeFarBelowItsUpperErrorIsMarked) {
    const fs::path d = scratch("loose");
    std::string log;
    const nlohmann::json j = run_json({"switch", "--set", "dynamics.damping=2e-4"}, d, &log);
    ASSERT_GT(j["t_s1_error_upper_periods"].get<double>(), 5.0 * j["t_s1_periods"].get<double>());
    EXPECT_NE(log.find("^ an upper error over 5 times the time"), std::string::npos) << log;
    run_json({"switch"}, d, &log);
    EXPECT_EQ(log.find("^ an upper error"), std::string::npos) << log;
    fs::remove_all(d);
}
