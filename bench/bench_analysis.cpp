// Analysis benchmarks: Hessian assembly, dense and partial spectra, VACF transform, Voronoi N_kk.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "../tests/helpers.hpp"
#include "crystal.hpp"
#include "hessian.hpp"
#include "partial_spectrum.hpp"
#include "spectrum.hpp"
#include "vacf.hpp"
#include "voronoi_nkk.hpp"

using namespace grains;

namespace {

// The tests' pattern (d) lattice between walls (p ~ 1e-3), about n grains.
Snapshot device_like(long n) {
    int ny = static_cast<int>(std::lround(std::sqrt(n / (std::sqrt(3.0) / 2.0))));
    ny += ny % 2;
    int nx = static_cast<int>(std::lround(static_cast<double>(n) / ny));
    nx += nx % 2;
    return test::pattern_d_lattice(nx, ny);
}

void BM_Hessian(benchmark::State& state) {
    const Snapshot s = device_like(state.range(0));
    for (auto _ : state) {
        auto h = sparse_hessian(s, LinearSpring{});
        benchmark::DoNotOptimize(h.nonZeros());
    }
    state.counters["N"] = static_cast<double>(s.size());
}
BENCHMARK(BM_Hessian)->Arg(100)->Arg(1000)->Arg(3000)->Unit(benchmark::kMicrosecond);

void run_dense_spectrum(benchmark::State& state, bool keep_vectors) {
    const Snapshot s = device_like(state.range(0));
    double res = 0.0;
    for (auto _ : state) {
        const Spectrum sp = dense_spectrum(s, LinearSpring{}, keep_vectors);
        res = sp.max_residual;
    }
    state.counters["N"] = static_cast<double>(s.size());
    state.counters["max_residual"] = res;
}

// Eigenvalues only (band gaps, stability).
void BM_DenseSpectrum(benchmark::State& state) {
    run_dense_spectrum(state, false);
}
BENCHMARK(BM_DenseSpectrum)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DenseSpectrum)->Arg(3000)->Unit(benchmark::kMillisecond)->Iterations(1);

// With the eigenvectors kept (the VACF and mode-shape path), their residuals checked.
void BM_DenseSpectrumVectors(benchmark::State& state) {
    run_dense_spectrum(state, true);
}
BENCHMARK(BM_DenseSpectrumVectors)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DenseSpectrumVectors)->Arg(3000)->Unit(benchmark::kMillisecond)->Iterations(1);

template <class Solve> void run_partial_spectrum(benchmark::State& state, Solve solve) {
    const Snapshot s = device_like(state.range(0));
    double res = 0.0, lo = 0.0, hi = 0.0;
    for (auto _ : state) {
        const PartialSpectrum ps = solve(s, LinearSpring{}, 14.9, 4); // 2 edges a side
        res = ps.max_residual;
        lo = ps.gap_at_target.low;
        hi = ps.gap_at_target.high;
    }
    state.counters["N"] = static_cast<double>(s.size());
    state.counters["max_residual"] = res;
    state.counters["gap_low"] = lo;
    state.counters["gap_high"] = hi;
}

// Edges by Lanczos at the target, confirmed by inertia (a handful of LDL^T factorisations:
// MUMPS's at 1e5 when the build has it, Eigen's at 1e4).
void BM_PartialSpectrum(benchmark::State& state) {
    run_partial_spectrum(state, [](const Snapshot& s, const LinearSpring& law, double w, int n) {
        return partial_spectrum(s, law, w, n);
    });
}
BENCHMARK(BM_PartialSpectrum)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PartialSpectrum)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(1);

// The earlier path (inertia bisection, about 50 factorisations), for the same-run comparison.
void BM_PartialSpectrumBisection(benchmark::State& state) {
    run_partial_spectrum(state, partial_spectrum_by_bisection);
}
BENCHMARK(BM_PartialSpectrumBisection)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(1);

// VACF transform of a 100-grain record of 20000 samples (the vCorr (b) size).
void BM_VACF(benchmark::State& state) {
    const std::size_t m = 20000, dof = 200;
    std::vector<std::vector<double>> s(m, std::vector<double>(dof));
    for (std::size_t t = 0; t < m; ++t)
        for (std::size_t c = 0; c < dof; ++c)
            s[t][c] = std::cos(0.01 * (c + 1) * t + c);
    for (auto _ : state) {
        const VacfSpectrum v = vacf_spectrum(s, 0.02, m / 2);
        benchmark::DoNotOptimize(v.d.data());
    }
}
BENCHMARK(BM_VACF)->Unit(benchmark::kMillisecond);

// N_kk of the 21 + 9 device (walls, light grains knobbed), and of a liquid-like periodic
// mixture of 1e4 grains: a hexagonal lattice with every centre moved by up to 0.2 sigma and
// every third grain knobbed.
void BM_VoronoiNkk(benchmark::State& state) {
    const long n = state.range(0);
    Snapshot s;
    std::vector<bool> knobbed;
    if (n <= 30) {
        const LatticeSpec l{6, 5, 1.0, true};
        s = hexagonal_lattice(l);
        MassSpec m;
        m.pattern = MassPattern::d;
        m.alternate_even_rows = true;
        m.m_small = 0.01;
        m.ratio = 10;
        assign_masses(s, l, m);
        for (double mi : s.mass)
            knobbed.push_back(mi < 0.05);
    } else {
        const int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
        s = hexagonal_lattice(LatticeSpec{side, side + side % 2, 1.0, false});
        std::uint64_t h = 88172645463325252ull; // xorshift64: reproducible jitter
        auto u = [&] {
            h ^= h << 13;
            h ^= h >> 7;
            h ^= h << 17;
            return static_cast<double>(h >> 11) * 0x1p-53 - 0.5;
        };
        for (std::size_t i = 0; i < s.size(); ++i) {
            s.x[i] = s.box.wrap_x(s.x[i] + 0.4 * u());
            s.y[i] = s.box.wrap_y(s.y[i] + 0.4 * u());
            knobbed.push_back(i % 3 == 0);
        }
    }
    std::size_t nkk = 0;
    for (auto _ : state) {
        const VoronoiNkk r = voronoi_nkk(s, knobbed);
        nkk = r.n_kk;
        benchmark::DoNotOptimize(r.neighbours.data());
    }
    state.counters["N"] = static_cast<double>(s.size());
    state.counters["N_kk"] = static_cast<double>(nkk);
}
BENCHMARK(BM_VoronoiNkk)->Arg(30)->Arg(10000)->Unit(benchmark::kMicrosecond);

} // namespace

BENCHMARK_MAIN();
