// Switch benchmarks: a paper-scale MD gain point and a linear-response G(omega) curve.
#include <benchmark/benchmark.h>

#include <chrono>

#include "io/scene_file.hpp"
#include "linear_response.hpp"
#include "measurements/measure.hpp"
#include "protocols/prepare_scene.hpp"

using namespace grains;

namespace {

// omega0 T / 2 pi = 5.9e4, 256 steps per period (Delta = dt, omega0 Delta / 2 pi = 3.9e-3),
// N = 30 at p = 0.1 on the fixed contact network: one iteration is one whole gain measurement.
void BM_GainPoint(benchmark::State& state) {
    const Scene sc = parse_scene(builtin_device_scene(), "device", {"gain.p_off=0"});
    double g = 0.0, err = 0.0, ns = 0.0;
    for (auto _ : state) {
        state.PauseTiming();
        PreparedScene p = prepare_scene(sc, 1);
        state.ResumeTiming();
        const nlohmann::json j = measure_gain(sc, p);
        g = j["gain"];
        err = j["error_estimate"];
        ns = j["ns_per_step"];
    }
    state.counters["gain"] = g;
    state.counters["error_estimate"] = err;
    state.counters["ns_per_step"] = ns;
}
BENCHMARK(BM_GainPoint)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// G(omega) at 1000 frequencies from 1 to 25 by complex sparse LU, device at p = 0.1.
void BM_LinearResponseSpectrum(benchmark::State& state) {
    const Scene sc = parse_scene(builtin_device_scene(), "device", {});
    PreparedScene p = prepare_scene(sc, 1);
    const Snapshot s = p.sim->state().snapshot();
    std::vector<double> w;
    for (int k = 0; k < 1000; ++k)
        w.push_back(1.0 + 24.0 * k / 999.0);
    for (auto _ : state) {
        const LinearResponse lr =
            linear_response(s, sc.law, {s.ports.input, s.ports.output, false, 1e-3}, w);
        benchmark::DoNotOptimize(lr.points.data());
    }
    state.counters["us_per_frequency"] =
        benchmark::Counter(1000.0 * state.iterations() * 1e-6,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_LinearResponseSpectrum)->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
