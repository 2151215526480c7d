// Engine benchmarks: ns per particle-step and bytes per particle as counters.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>

#include "barostat_method.hpp"
#include "body_state.hpp"
#include "crystal.hpp"
#include "dft.hpp"
#include "model/cell_grid.hpp"
#include "relax.hpp"

using namespace grains;

namespace {

void report(benchmark::State& state, double seconds, long steps, std::size_t n, std::size_t bytes) {
    state.counters["ns_per_particle_step"] = 1e9 * seconds / (static_cast<double>(steps) * n);
    state.counters["bytes_per_particle"] = static_cast<double>(bytes) / n;
    state.counters["N"] = static_cast<double>(n);
}

// Steps per call of advance: ~2e6 particle-steps, and never fewer than 50, since each call opens
// with a kick and drift pass and closes with a kick pass that a long run pays once (at N = 1e6
// two steps a call made those passes a third of the step's passes; a production run advances
// thousands of steps a call, and compare-lammps times LAMMPS over 500).
long steps_per_iteration(std::size_t n) {
    return std::max(50L, 2000000L / static_cast<long>(n));
}

// Advances sim by per_iter steps per benchmark iteration; returns the seconds spent stepping.
double timed_advance(benchmark::State& state, Simulation& sim, long per_iter, long& steps) {
    double seconds = 0.0;
    for (auto _ : state) {
        const auto t0 = std::chrono::steady_clock::now();
        sim.advance(per_iter);
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        steps += per_iter;
    }
    return seconds;
}

// What the crystal leaves out of the force loop: BM_Step is a thermal scene (absolute positions,
// one diameter); the general loop reads reference positions and diameters (one grain is made
// one ulp larger so the diameters are not all equal).
struct CrystalScene {
    int threads = 1;
    double damping = 0.0;
    bool absolute = true;
    bool one_diameter = true;
    bool hertzian = false; // the Hertzian law in place of the linear spring
};

// The BM_Step scene advanced in chunks of ~2e6 particle-steps per iteration.
void run_crystal(benchmark::State& state, const CrystalScene& c) {
    const Snapshot s = bench::compressed_crystal(state.range(0));
    State st = State::from_snapshot(s);
    if (!c.one_diameter)
        st.diameter[0] = std::nextafter(st.diameter[0], 2.0);
    bench::thermalize(st, 1e-3, 42);
    Simulation sim = c.hertzian ? Simulation(std::move(st), HertzianSpring{1.0}, 0.01, c.threads)
                                : Simulation(std::move(st), LinearSpring{1.0}, 0.01, c.threads);
    if (c.absolute)
        sim.use_absolute_positions();
    sim.set_damping(c.damping);
    sim.advance(20); // build lists, warm caches
    const long per_iter = steps_per_iteration(s.size());
    long steps = 0;
    const double seconds = timed_advance(state, sim, per_iter, steps);
    report(state, seconds, steps, s.size(), sim.report().bytes);
    state.counters["list_builds"] = static_cast<double>(sim.forces().list().builds());
    const auto checks =
        sim.report().drift_checks; // the share of drifts that never read build positions
    state.counters["drifts_bounded"] =
        static_cast<double>(checks.bounded) /
        std::max(1L, checks.bounded + checks.measured + checks.remeasured);
    state.SetLabel(sim.report().kernel);
}

void BM_Step(benchmark::State& state) {
    run_crystal(state, CrystalScene{static_cast<int>(state.range(1))});
}
BENCHMARK(BM_Step)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {1, 2}})
    ->ArgNames({"N", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

// The same crystal under the Hertzian law (its own AVX-512 form: one square root a contact).
void BM_StepHertz(benchmark::State& state) {
    CrystalScene c;
    c.hertzian = true;
    run_crystal(state, c);
}
BENCHMARK(BM_StepHertz)
    ->Arg(100000)
    ->ArgName("N")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);
// The general force loop on the same crystal: reference + displacement positions and
// per-grain diameters, as a driven device needs.
void BM_StepGeneral(benchmark::State& state) {
    run_crystal(state, CrystalScene{1, 0.0, false, false});
}
BENCHMARK(BM_StepGeneral)
    ->Arg(100000)
    ->Arg(1000000)
    ->ArgName("N")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

// The same crystal with damping switched on: the damped kernel costs its exp factors; with
// b = 0 the dispatch picks the undamped one, so an unused feature costs nothing (BM_Step).
void BM_StepDamped(benchmark::State& state) {
    run_crystal(state, CrystalScene{1, 1e-6});
}
BENCHMARK(BM_StepDamped)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

// Features a scene may not use, each switched on and off again before timing (or present but
// idle), against the plain crystal in the same run: an unused feature must cost nothing.
enum class Unused { none, damping, drive, sampler, totals, walls };

void BM_StepUnused(benchmark::State& state) {
    const auto feature = static_cast<Unused>(state.range(1));
    Snapshot s = bench::compressed_crystal(state.range(0));
    if (feature == Unused::walls) { // walls beyond the top and bottom rows: none touches them
        s.box.periodic_y = false;
        s.box.Ly += 1.0;
        for (double& y : s.y)
            y += 0.5;
    }
    State st = State::from_snapshot(s);
    bench::thermalize(st, 1e-3, 42);
    Simulation sim(std::move(st), LinearSpring{1.0}, 0.01, 1);
    sim.use_absolute_positions();
    switch (feature) {
    case Unused::damping:
        sim.set_damping(1e-6);
        sim.advance(5);
        sim.set_damping(0.0);
        break;
    case Unused::drive:
        sim.start_drive(Drive{0, 1e-6, 1.0, 0.0, false});
        sim.advance(5);
        sim.stop_drive();
        sim.use_absolute_positions(); // the drive returned the state to a reference
        break;
    case Unused::sampler: // a positions-only sampler that is never due
        sim.set_sampler(
            1L << 40, [](Simulation&) {}, false);
        break;
    case Unused::totals: // the barostat computes energy and virial every step; cleared
        sim.add_method<BarostatMethod>(BoxBarostat{1e-3});
        sim.advance(5);
        sim.remove_method<BarostatMethod>();
        break;
    default:
        break;
    }
    sim.advance(20);
    const long per_iter = steps_per_iteration(s.size());
    long steps = 0;
    const double seconds = timed_advance(state, sim, per_iter, steps);
    report(state, seconds, steps, s.size(), sim.report().bytes);
    state.SetLabel(sim.report().kernel);
}
BENCHMARK(BM_StepUnused)
    ->ArgsProduct({{100000}, {0, 1, 2, 3, 4, 5}})
    ->ArgNames({"N", "feature"}) // 0 none, 1 damping, 2 drive, 3 sampler, 4 totals, 5 walls
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

// STREAM triad a = b + q c over arrays far larger than the caches: the memory bandwidth the
// roofline in bench/README.md compares the step with (three arrays of 8 bytes per element, plus
// the write-allocate read of a).
void BM_Triad(benchmark::State& state) {
    const std::size_t n = static_cast<std::size_t>(state.range(0));
    std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
    const double q = 3.0;
    for (auto _ : state) {
        double* __restrict pa = a.data();
        const double* __restrict pb = b.data();
        const double* __restrict pc = c.data();
        for (std::size_t i = 0; i < n; ++i)
            pa[i] = pb[i] + q * pc[i];
        benchmark::DoNotOptimize(a.data());
        benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 4 * 8 *
                            static_cast<std::int64_t>(n));
}
BENCHMARK(BM_Triad)->Arg(1 << 24)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CellListBuild(benchmark::State& state) {
    const Snapshot s = bench::compressed_crystal(state.range(0));
    CellGrid g;
    for (auto _ : state) {
        g.build(
            s.box, 1.3, s.size(), [&](std::size_t i) { return s.x[i]; },
            [&](std::size_t i) { return s.y[i]; });
        benchmark::DoNotOptimize(g.cell_of(0));
    }
    state.counters["ns_per_particle"] =
        benchmark::Counter(static_cast<double>(s.size()) * state.iterations() * 1e-9,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CellListBuild)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMicrosecond);

void BM_VerletListBuild(benchmark::State& state) {
    const Snapshot s = bench::compressed_crystal(state.range(0));
    State st = State::from_snapshot(s);
    VerletList list(0.3);
    Exec ex;
    for (auto _ : state)
        list.build(st, ex);
    state.counters["ns_per_particle"] =
        benchmark::Counter(static_cast<double>(s.size()) * state.iterations() * 1e-9,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_VerletListBuild)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);

// The N = 30 device at p = 0.1, driven and damped as in the paper (target: <= 150 ns per step).
void BM_DeviceStep(benchmark::State& state) {
    LatticeSpec l{6, 5, 1.0, true};
    Snapshot s = hexagonal_lattice(l);
    MassSpec m;
    m.pattern = MassPattern::d;
    m.alternate_even_rows = true;
    m.m_small = 0.01;
    m.ratio = 10;
    assign_masses(s, l, m);
    const double dt = 2 * M_PI / (14.9 * 256);
    Simulation sim(State::from_snapshot(s), LinearSpring{}, dt);
    relax_to_pressure(sim, PressureTarget{0.1, true, -1, 1e-6, 60});
    sim.state().rebase();
    sim.invalidate_structure();
    sim.set_damping(1e-3);
    sim.use_fixed_network(state.range(0) != 0);
    const std::size_t in = lattice_index(l, 0, 0), out = lattice_index(l, 4, 0);
    sim.start_drive(Drive{static_cast<int>(in), 1e-6, 14.9, 0.0, false});
    // Sampled every step as the gain measurement does: both ports' x into their omega bins.
    StreamingDft f_out(14.9, dt), f_in(14.9, dt);
    sim.set_sampler(
        1,
        [&](Simulation& x) {
            f_out.add(x.state().ux[out]);
            f_in.add(x.state().ux[in]);
        },
        false);
    long steps = 0;
    const double seconds = timed_advance(state, sim, 10000, steps);
    benchmark::DoNotOptimize(f_out.value());
    benchmark::DoNotOptimize(f_in.value());
    state.counters["ns_per_step"] = 1e9 * seconds / steps;
    state.counters["fixed_network_active"] = sim.forces().fixed_network_active();
    report(state, seconds, steps, s.size(), sim.report().bytes);
}
// Arg 0: Verlet list kernel; 1: fixed contact network.
BENCHMARK(BM_DeviceStep)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("fixed")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The N = 30 mixture: 9 of 30 grains carry Arg knobs (0: the same scene as plain disks, built
// the same way, as the peer), on a walled lattice with small velocities and spins, damped.
void BM_KnobbedStep(benchmark::State& state) {
    const Snapshot l = hexagonal_lattice(LatticeSpec{6, 5, 1.0, true});
    std::vector<BodySpec> b(l.size());
    for (std::size_t i = 0; i < l.size(); ++i) {
        b[i].x = l.x[i];
        b[i].y = l.y[i];
        b[i].vx = 1e-2 * std::sin(2.1 * i + 0.3);
        b[i].vy = 1e-2 * std::cos(1.3 * i + 0.1);
        b[i].omega = 1e-2 * std::sin(0.7 * i);
        b[i].geometry = KnobGeometry{i % 10 < 3 ? static_cast<int>(state.range(0)) : 0, 1.0, 0.5};
    }
    Simulation sim(make_body_state(l.box, 1.0, b), LinearSpring{}, 2e-3);
    sim.set_damping(1e-3);
    sim.set_rotational_damping(1e-3);
    long steps = 0;
    const double seconds = timed_advance(state, sim, 10000, steps);
    state.counters["ns_per_step"] = 1e9 * seconds / steps;
    state.counters["sites"] = static_cast<double>(sim.state().size());
    report(state, seconds, steps, l.size(), sim.report().bytes);
}
BENCHMARK(BM_KnobbedStep)
    ->Arg(0)
    ->Arg(3)
    ->Arg(6)
    ->ArgName("knobs")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

} // namespace

BENCHMARK_MAIN();
