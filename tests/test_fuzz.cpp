// Fuzz of the scene loader and --set: a few thousand random scenes and overrides,
// from a fixed seed. Loading and validating only: zero crashes, zero exceptions other than
// SceneError, and every accepted scene has finite derived values (time step, limit, lattice).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>
#include <typeinfo>

#include "io/checks.hpp"
#include "io/scene_file.hpp"
#include "protocols/scene.hpp"

using namespace grains;

namespace {

const std::vector<std::string> kKeys = {"analysis.gap_threshold",
                                        "analysis.method",
                                        "analysis.partial_modes",
                                        "analysis.target_omega",
                                        "description",
                                        "drive.amplitude",
                                        "drive.enabled",
                                        "drive.hold_y",
                                        "drive.omega",
                                        "dynamics.damping",
                                        "dynamics.dt",
                                        "dynamics.dt_safety",
                                        "dynamics.skin",
                                        "dynamics.steps_per_period",
                                        "figure.kind",
                                        "figure.labels",
                                        "figure.lines",
                                        "figure.over",
                                        "figure.p_on",
                                        "figure.parts",
                                        "figure.plot",
                                        "figure.title",
                                        "figure.values",
                                        "figure.variants",
                                        "gain.fixed_network",
                                        "gain.method",
                                        "gain.p_off",
                                        "gain.periods",
                                        "gain.record",
                                        "gain.sample_every",
                                        "lattice.boundary",
                                        "lattice.lx",
                                        "lattice.ly",
                                        "lattice.max_wall_overlap",
                                        "lattice.nx",
                                        "lattice.ny",
                                        "lattice.sigma",
                                        "masses.alternate_rows",
                                        "masses.list",
                                        "masses.m_small",
                                        "masses.n_large",
                                        "masses.pattern",
                                        "masses.ratio",
                                        "masses.seed",
                                        "model.eps",
                                        "model.law",
                                        "name",
                                        "ports.control_column",
                                        "ports.control_row",
                                        "ports.input_column",
                                        "ports.output_column",
                                        "pressure.control",
                                        "pressure.control_delta",
                                        "pressure.include_walls",
                                        "pressure.target",
                                        "run.duration",
                                        "run.periods",
                                        "run.sample_every",
                                        "run.trajectory_every",
                                        "switch.after_periods",
                                        "switch.before_periods",
                                        "switch.cycles",
                                        "switch.half_periods",
                                        "switch.hop_periods",
                                        "switch.mode",
                                        "switch.window_periods",
                                        "vacf.duration",
                                        "vacf.k0_per_n",
                                        "vacf.sample_every",
                                        "vacf.seed",
                                        "no.such_key",
                                        "lattice",
                                        "lattice.nx.deeper"};

const std::vector<std::string> kValues = {"0",
                                          "1",
                                          "-1",
                                          "2",
                                          "3",
                                          "6",
                                          "5",
                                          "7",
                                          "8",
                                          "256",
                                          "4294967302",
                                          "-4294967291",
                                          "9223372036854775807",
                                          "-9223372036854775808",
                                          "1e308",
                                          "-1e308",
                                          "1e-308",
                                          "1e-300",
                                          "nan",
                                          "inf",
                                          "-inf",
                                          "+inf",
                                          "0.5",
                                          "-0.5",
                                          "1e20",
                                          "1e9",
                                          "1e-12",
                                          "0.1",
                                          "0.032",
                                          "14.9",
                                          "\"walls\"",
                                          "\"periodic\"",
                                          "\"uniform\"",
                                          "\"b\"",
                                          "\"c\"",
                                          "\"d\"",
                                          "\"list\"",
                                          "\"single\"",
                                          "\"all\"",
                                          "\"square\"",
                                          "\"step\"",
                                          "\"linear\"",
                                          "\"md\"",
                                          "\"partial\"",
                                          "\"dense\"",
                                          "\"even\"",
                                          "\"\"",
                                          "true",
                                          "false",
                                          "[1, 2]",
                                          "[]",
                                          "[inf]",
                                          "[1e-8, 1e-6]",
                                          "[[\"a=1\"]]",
                                          "[\"x\"]",
                                          "{ a = 1 }",
                                          "1979-05-27",
                                          "0x10",
                                          "1_000",
                                          "frob",
                                          "=",
                                          "[",
                                          "\"unterminated"};

// Values that many keys accept, so the fuzz also walks the accepting paths.
const std::vector<std::string> kPlausible = {"1",    "2",    "4",    "6",    "8",
                                             "10",   "0.01", "0.05", "0.1",  "0.3",
                                             "1e-3", "1e-6", "0",    "true", "false"};

std::string pick(std::mt19937_64& rng, const std::vector<std::string>& v) {
    return v[std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng)];
}

std::string random_value(std::mt19937_64& rng) {
    std::uniform_int_distribution<int> kind(0, 9);
    std::ostringstream o;
    o.precision(17);
    switch (kind(rng)) {
    case 0:
        o << std::uniform_int_distribution<long>(-20, 200)(rng);
        return o.str();
    case 1: {
        const double e = std::uniform_real_distribution<double>(-320.0, 320.0)(rng);
        o << (rng() % 2 ? "" : "-") << std::pow(10.0, e);
        return o.str();
    }
    case 2:
        o << std::uniform_real_distribution<double>(0.0, 2.0)(rng);
        return o.str();
    default:
        return pick(rng, kValues);
    }
}

// A TOML text built from the device with random keys replaced, added or broken.
std::string random_scene(std::mt19937_64& rng) {
    std::string text = builtin_device_scene();
    const int n = std::uniform_int_distribution<int>(0, 6)(rng);
    for (int i = 0; i < n; ++i) {
        const std::string key = pick(rng, kKeys);
        const std::size_t dot = key.find('.');
        if (rng() % 8 == 0) { // raw garbage somewhere
            const std::size_t at = std::uniform_int_distribution<std::size_t>(0, text.size())(rng);
            text.insert(at, pick(rng, kValues));
        } else if (dot == std::string::npos) {
            text = key + " = " + random_value(rng) + "\n" + text;
        } else { // a new table at the end (may duplicate one: a parse error to handle)
            text += "\n[" + key.substr(0, dot) + "]\n" + key.substr(dot + 1) + " = " +
                    random_value(rng) + "\n";
        }
    }
    return text;
}

} // namespace

TEST(Fuzz, SceneLoaderAndOverridesNeverCrashAndAcceptOnlyFiniteScenes) {
    // Fixed seed; GRAINS_FUZZ_SEED explores others by hand.
    const char* seed_env = std::getenv("GRAINS_FUZZ_SEED");
    std::mt19937_64 rng(seed_env ? std::strtoull(seed_env, nullptr, 10) : 20261216);
    const auto t0 = std::chrono::steady_clock::now();
    int accepted = 0, refused = 0;
    std::vector<std::string> failures; // every violation, not only the first
#define FUZZ_CHECK(cond)                                                                           \
    if (!(cond)) {                                                                                 \
        failures.push_back("case " + std::to_string(c) + ": " #cond " failed:" + where);           \
        continue;                                                                                  \
    }
    const int cases = 6000;
    for (int c = 0; c < cases; ++c) {
        const bool from_text = c % 2 == 0;
        const std::string text = from_text ? random_scene(rng) : builtin_device_scene();
        std::vector<std::string> sets;
        const int ns = std::uniform_int_distribution<int>(from_text ? 0 : 1, 4)(rng);
        const bool plausible = c % 3 == 1;
        for (int i = 0; i < ns; ++i)
            sets.push_back(pick(rng, kKeys) + "=" +
                           (plausible ? pick(rng, kPlausible) : random_value(rng)));
        if (rng() % 20 == 0)
            sets.push_back(random_value(rng)); // no '=' at all
        std::string where;
        for (const auto& s : sets)
            where += " --set '" + s + "'";
        try {
            const Scene sc = parse_scene(text, "fuzz.toml", sets);
            const std::int64_t n = static_cast<std::int64_t>(sc.lattice.nx) * sc.lattice.ny;
            FUZZ_CHECK(n >= 1);
            FUZZ_CHECK(std::isfinite(sc.pressure.target) && std::isfinite(sc.law.eps) &&
                       std::isfinite(sc.lattice.sigma));
            if (n > 20000) { // validated; building a huge lattice is not this test's job
                ++accepted;
                continue;
            }
            const Snapshot s = build_snapshot(sc);
            FUZZ_CHECK(static_cast<std::int64_t>(s.size()) == n);
            bool finite = true;
            for (std::size_t i = 0; i < s.size(); ++i)
                finite = finite && std::isfinite(s.x[i]) && std::isfinite(s.y[i]) &&
                         s.mass[i] > 0.0 && std::isfinite(s.mass[i]);
            FUZZ_CHECK(finite);
            const TimeStepChoice ts = choose_time_step(sc, s);
            FUZZ_CHECK(std::isnormal(ts.dt) && ts.dt > 0.0);
            FUZZ_CHECK(std::isnormal(ts.dt_limit) && ts.dt_limit > 0.0);
            FUZZ_CHECK(std::isfinite(ts.omega_max_estimate));
            for (Measurement m :
                 {Measurement::run, Measurement::gain, Measurement::switching, Measurement::vacf}) {
                try {
                    check_measurement(sc, m);
                } catch (const SceneError&) {
                }
            }
            ++accepted;
        } catch (const SceneError& e) {
            ++refused;
            FUZZ_CHECK(std::string(e.what()).find("fuzz.toml") != std::string::npos);
        } catch (const std::exception& e) {
            failures.push_back("case " + std::to_string(c) + where + ": uncaught " +
                               typeid(e).name() + ": " + e.what());
        }
    }
#undef FUZZ_CHECK
    std::string shown;
    for (std::size_t i = 0; i < std::min<std::size_t>(failures.size(), 20); ++i)
        shown += failures[i] + "\n";
    EXPECT_TRUE(failures.empty()) << failures.size() << " failures:\n" << shown;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(accepted + refused + static_cast<int>(failures.size()) >= cases, true);
    EXPECT_GT(accepted, cases / 20) << "the fuzz must reach the accepting paths too";
    EXPECT_LT(s, 60.0);
    std::printf("fuzz: %d cases, %d accepted, %d refused, %.1f s\n", cases, accepted, refused, s);
}
