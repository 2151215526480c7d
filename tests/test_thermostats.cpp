// The Langevin (BAOAB) and Bussi thermostats, one body of tests for both: the Maxwell
// distribution (<v^4> = 3 <v^2>^2 per component), <T> on a harmonic crystal and on an ideal gas,
// the configurational temperature on the crystal, and 1 vs 2 threads bit for bit. Every error
// bar comes from blocking (thermal_helpers.hpp); a check passes within 3 of them, and each bar
// is asserted small enough (1% of T or less) that a thermostat a few percent off would fail.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "barostat_method.hpp"
#include "body_state.hpp"
#include "bussi_method.hpp"
#include "helpers.hpp"
#include "langevin_method.hpp"
#include "model/lattice.hpp"
#include "simulation.hpp"
#include "thermal_helpers.hpp"

using namespace grains;

namespace {

enum class Thermostat { langevin, bussi };

const char* name_of(Thermostat t) {
    return t == Thermostat::langevin ? "Langevin" : "Bussi";
}

void add_thermostat(Simulation& sim, Thermostat t, double T, std::uint64_t seed) {
    if (t == Thermostat::langevin)
        sim.add_method<LangevinMethod>(LangevinThermostat{T, 1.0, seed, 0});
    else
        sim.add_method<BussiMethod>(BussiThermostat{T, 1.0, seed, 0});
}

// Langevin exchanges momentum with the bath: 2 N degrees of freedom. Bussi only rescales, so
// the zero total momentum of a periodic start stays: 2 (N - 1).
double kinetic_temperature_of(const State& st, Thermostat t) {
    return kinetic_temperature(st, t == Thermostat::bussi).temperature;
}

// A fully periodic 6 x 6 hexagonal crystal of unit disks compressed by 2% (every nearest
// neighbour in contact; at T = 1e-5 no contact opens: a harmonic crystal).
State harmonic_crystal() {
    Snapshot s = hexagonal_lattice(LatticeSpec{6, 6, 1.0, false});
    for (double& d : s.diameter)
        d *= 1.02;
    for (std::size_t i = 0; i < s.size(); ++i)
        s.mass[i] = 0.5 + std::fmod(0.618034 * static_cast<double>(i), 1.0);
    return State::from_snapshot(s);
}

// 100 disks of diameter 0.05, 3 apart, with masses from 0.5 to 1.5: an ideal gas (contacts are
// rare and elastic, and change no average).
State ideal_gas() {
    Snapshot s;
    s.box = Box{30.0, 30.0, true, true};
    for (int i = 0; i < 100; ++i) {
        s.x.push_back(1.5 + 3.0 * (i % 10));
        s.y.push_back(1.5 + 3.0 * (i / 10));
        s.diameter.push_back(0.05);
        s.mass.push_back(0.5 + 0.01 * i);
    }
    return State::from_snapshot(s);
}

// A series' mean with its blocking error, and a ratio of two means with the error of the
// delta method: R = A / B has the per-sample linearisation (a - R b) / B.
struct Estimate {
    double value = 0.0, error = 0.0;
};
double mean_of(const std::vector<double>& x) {
    double m = 0.0;
    for (double v : x)
        m += v / static_cast<double>(x.size());
    return m;
}
Estimate mean_estimate(const std::vector<double>& x) {
    return {mean_of(x), test::blocking_error(x)};
}
Estimate ratio_estimate(const std::vector<double>& a, const std::vector<double>& b) {
    const double A = mean_of(a), B = mean_of(b), r = A / B;
    std::vector<double> z(a.size());
    for (std::size_t t = 0; t < a.size(); ++t)
        z[t] = (a[t] - r * b[t]) / B;
    return {r, test::blocking_error(z)};
}
// <u^4> / (3 <u^2>^2), 1 for a Gaussian: dR = (dA - 2 (A / B) dB) / (3 B^2).
Estimate kurtosis_estimate(const std::vector<double>& u4, const std::vector<double>& u2) {
    const double A = mean_of(u4), B = mean_of(u2), r = A / (3.0 * B * B);
    std::vector<double> z(u4.size());
    for (std::size_t t = 0; t < u4.size(); ++t)
        z[t] = (u4[t] - 2.0 * (A / B) * u2[t]) / (3.0 * B * B);
    return {r, test::blocking_error(z)};
}

// The mean of independent runs' results and its standard error.
Estimate over_starts(const std::vector<double>& x) {
    const test::BlockMean m = test::independent_mean(x);
    return {m.mean, m.error};
}

void expect_within(const char* what, Estimate e, double expected, double max_relative_error) {
    std::printf("  %-22s %.6g +- %.2g (expected %.6g, %.1f errors off)\n", what, e.value, e.error,
                expected, std::abs(e.value - expected) / e.error);
    EXPECT_LT(std::abs(e.value - expected), 3.0 * e.error) << what;
    EXPECT_LT(e.error, max_relative_error * std::abs(expected)) << what << ": the bar is too wide";
    EXPECT_GT(e.error, 0.0) << what;
}

// Per sample: the mean over components of u^2 and u^4 with u = v sqrt(m) (each <u^2> = T).
void add_velocity_moments(const State& st, std::vector<double>& u2, std::vector<double>& u4) {
    double s2 = 0.0, s4 = 0.0;
    for (std::size_t i = 0; i < st.size(); ++i)
        for (double v : {st.vx[i], st.vy[i]}) {
            const double u = v * v / st.inv_mass[i];
            s2 += u;
            s4 += u * u;
        }
    u2.push_back(s2 / (2.0 * static_cast<double>(st.size())));
    u4.push_back(s4 / (2.0 * static_cast<double>(st.size())));
}

// |grad U|^2 = sum |F_i|^2 and lap U = sum over contacts 2 (U'' + U'/r) (2D) = 2 (k - f/r),
// from the list's touching pairs (each seen twice) and the forces of the current positions.
void add_configurational(const Simulation& sim, std::vector<double>& grad2,
                         std::vector<double>& lap) {
    const State& st = sim.state();
    const VerletList& list = sim.forces().list();
    double g = 0.0, l = 0.0;
    for (std::size_t i = 0; i < st.size(); ++i) {
        g += st.fx[i] * st.fx[i] + st.fy[i] * st.fy[i];
        for (std::uint32_t k = 0; k < list.count(i); ++k) {
            const std::size_t j = list.neighbour(i, k);
            const double dx = st.box.image_dx((st.xr[i] - st.xr[j]) + (st.ux[i] - st.ux[j]));
            const double dy = st.box.image_dy((st.yr[i] - st.yr[j]) + (st.uy[i] - st.uy[j]));
            const double s = 0.5 * (st.diameter[i] + st.diameter[j]), r2 = dx * dx + dy * dy;
            if (!(r2 < s * s))
                continue;
            const double r = std::sqrt(r2);
            l += sim.forces().law().as<LinearSpring>().stiffness(r, s) -
                 sim.forces().law().as<LinearSpring>().force_divr(r, s);
        }
    }
    grad2.push_back(g);
    lap.push_back(l);
}

class Thermostats : public ::testing::TestWithParam<Thermostat> {};

} // namespace

// <T_kin>, the velocity kurtosis and T_conf on the harmonic crystal (masses 0.5 to 1.5: no
// degenerate modes). A global thermostat mixes the energies of a harmonic crystal's modes only
// slowly: under Bussi's, single runs scatter by about 4% in T_conf, many times their blocking
// errors. So every start is drawn from the canonical ensemble (a Langevin run of its own seed,
// then zero total momentum), which both thermostats leave invariant, and each estimate is the
// average over 32 starts with the standard error of the 32 as its error (Langevin's runs agree
// within their blocking errors). BAOAB's kinetic temperature falls short by (omega dt)^2 / 4
// per mode (< 0.2% here at omega dt < 0.09), its configurational one is exact; Verlet under
// Bussi has the same order on T_conf.
TEST_P(Thermostats, HarmonicCrystalSamplesT) {
    const Thermostat kind = GetParam();
    const double T = 1e-5;
    std::vector<double> tk_runs, kurtosis_runs, tconf_runs;
    double blocking_tconf = 0.0; // of the first start alone, for the printout
    for (int start = 0; start < 32; ++start) {
        State st = harmonic_crystal();
        test::thermal_start(st, T, 3 + start);
        Simulation sim(std::move(st), LinearSpring{}, 0.02);
        add_thermostat(sim, Thermostat::langevin, T, 1000 + start);
        sim.advance(2500); // 50 time units of m / gamma = 1: canonical
        sim.remove_method<LangevinMethod>();
        remove_total_momentum(sim.state()); // Bussi counts 2 (N - 1) degrees of freedom
        add_thermostat(sim, kind, T, 11 + start);
        std::vector<double> tk, u2, u4, grad2, lap;
        for (int k = 0; k < 4000; ++k) {
            sim.advance(5);
            tk.push_back(kinetic_temperature_of(sim.state(), kind));
            add_velocity_moments(sim.state(), u2, u4);
            add_configurational(sim, grad2, lap);
        }
        tk_runs.push_back(mean_of(tk));
        kurtosis_runs.push_back(kurtosis_estimate(u4, u2).value);
        const Estimate tc = ratio_estimate(grad2, lap);
        tconf_runs.push_back(tc.value);
        if (start == 0)
            blocking_tconf = tc.error;
    }
    std::printf("%s thermostat, harmonic crystal at T = %g, 32 starts (T_conf's blocking error "
                "within one: %.2g):\n",
                name_of(kind), T, blocking_tconf);
    expect_within("<T_kin>", over_starts(tk_runs), T, 0.01);
    expect_within("<u^4> / 3 <u^2>^2", over_starts(kurtosis_runs), 1.0, 0.01);
    expect_within("T_conf", over_starts(tconf_runs), T, 0.01);
}

// The ideal gas: Langevin from equal speeds (per component <u^4> / 3 <u^2>^2 = 1/2, far from
// Maxwell's 1), Bussi from twice the temperature (it rescales, so it keeps the start's shape,
// which is Maxwell's here: the kurtosis checks only Langevin's noise).
TEST_P(Thermostats, IdealGasSamplesT) {
    const Thermostat kind = GetParam();
    const double T = 1e-3;
    State st = ideal_gas();
    if (kind == Thermostat::langevin) {
        for (std::size_t i = 0; i < st.size(); ++i) {
            const double v = std::sqrt(2.0 * T * st.inv_mass[i]),
                         phi = 0.7 * static_cast<double>(i);
            st.vx[i] = v * std::cos(phi);
            st.vy[i] = v * std::sin(phi);
        }
    } else {
        test::thermal_start(st, 2.0 * T, 5);
    }
    Simulation sim(std::move(st), LinearSpring{}, 0.05);
    add_thermostat(sim, kind, T, 13);
    sim.advance(1000); // 50 time units (the heaviest grain's 1 / gamma is 1.5)
    std::vector<double> tk, u2, u4;
    for (int k = 0; k < 20000; ++k) {
        sim.advance(5);
        tk.push_back(kinetic_temperature_of(sim.state(), kind));
        add_velocity_moments(sim.state(), u2, u4);
    }
    std::printf("%s thermostat, ideal gas at T = %g:\n", name_of(kind), T);
    expect_within("<T_kin>", mean_estimate(tk), T, 0.01);
    if (kind == Thermostat::langevin)
        expect_within("<u^4> / 3 <u^2>^2", kurtosis_estimate(u4, u2), 1.0, 0.01);
}

INSTANTIATE_TEST_SUITE_P(Both, Thermostats,
                         ::testing::Values(Thermostat::langevin, Thermostat::bussi),
                         [](const auto& info) { return std::string(name_of(info.param)); });

// n x n knobbed bodies (three knobs), `spacing` apart in a periodic box, with small velocities
// of zero total momentum and masses 0.5 to 1.5 (inertias follow).
State knobbed_gas(int n, double spacing) {
    std::vector<BodySpec> bodies;
    for (int i = 0; i < n * n; ++i) {
        BodySpec b;
        b.x = spacing * (0.5 + i % n);
        b.y = spacing * (0.5 + i / n);
        b.theta = 0.3 * i;
        b.vx = 0.02 * std::cos(1.1 * i);
        b.vy = 0.02 * std::sin(1.1 * i);
        b.omega = 0.01 * (i % 3 - 1);
        b.mass = 0.5 + std::fmod(0.618034 * i, 1.0);
        b.geometry = KnobGeometry{3, 1.0, 0.5};
        bodies.push_back(b);
    }
    State st = make_body_state(Box{spacing * n, spacing * n, true, true}, 1.0, bodies);
    double m = 0.0, px = 0.0, py = 0.0;
    for (const BodySpec& b : bodies) {
        m += b.mass;
        px += b.mass * b.vx;
        py += b.mass * b.vy;
    }
    for (std::size_t b = 0; b < st.bodies.size(); ++b) {
        st.vx[st.bodies.first[b]] -= px / m;
        st.vy[st.bodies.first[b]] -= py / m;
        set_site_velocities(st, b);
    }
    return st;
}

// Per sample: the spin's u^2 = I omega^2 and u^4, averaged over bodies (each <u^2> = T).
void add_spin_moments(const State& st, std::vector<double>& u2, std::vector<double>& u4) {
    const RigidBodies& rb = st.bodies;
    double s2 = 0.0, s4 = 0.0;
    for (std::size_t b = 0; b < rb.size(); ++b) {
        const double u = rb.inertia[b] * rb.omega[b] * rb.omega[b];
        s2 += u;
        s4 += u * u;
    }
    u2.push_back(s2 / static_cast<double>(rb.size()));
    u4.push_back(s4 / static_cast<double>(rb.size()));
}

// Knobbed rigid bodies in a dilute gas: Langevin's BAOAB in (x, y, theta) gives translation and
// spin each the temperature T, and the spin Maxwell's distribution from a start of equal small
// spins; Bussi rescales both together, so only their sum is its (the split between them follows
// the rare collisions: far too slowly for a bar of 1.5%).
TEST_P(Thermostats, KnobbedBodiesSampleT) {
    const Thermostat kind = GetParam();
    const double T = 1e-3;
    Simulation sim(knobbed_gas(4, 3.0), LinearSpring{}, 0.01);
    add_thermostat(sim, kind, T, 21);
    sim.advance(5000); // 50 time units: m / gamma <= 1.5, I / gamma_rot the same
    std::vector<double> t, tt, tr, u2, u4;
    for (int k = 0; k < 20000; ++k) {
        sim.advance(10);
        const KineticTemperature kt = kinetic_temperature(sim.state(), kind == Thermostat::bussi);
        t.push_back(kt.temperature);
        tt.push_back(2.0 * kt.translational / static_cast<double>(kt.dof_translational));
        tr.push_back(2.0 * kt.rotational / static_cast<double>(kt.dof_rotational));
        add_spin_moments(sim.state(), u2, u4);
    }
    std::printf("%s thermostat, 16 knobbed bodies at T = %g:\n", name_of(kind), T);
    expect_within("<T_kin> (with spin)", mean_estimate(t), T, 0.01);
    if (kind == Thermostat::bussi)
        return;
    expect_within("<T> of translation", mean_estimate(tt), T, 0.015);
    expect_within("<T> of spin", mean_estimate(tr), T, 0.015);
    expect_within("spin <u^4> / 3 <u^2>^2", kurtosis_estimate(u4, u2), 1.0, 0.02);
}

// 3000 grains in a dense liquid and 2500 knobbed bodies in a gas (each two chunks of the
// parallel loops): 1 and 2 threads give the same bits, the thermostat's noise keyed on step and
// grain or body, never on the thread.
TEST_P(Thermostats, ThreadsBitIdentical) {
    const Thermostat kind = GetParam();
    State liquid = State::from_snapshot(test::random_packing(3000, 55.0, 55.0, false, 7));
    test::thermal_start(liquid, 1e-3, 9);
    for (const State& start : {liquid, knobbed_gas(50, 2.2)}) {
        auto run = [&](int threads) {
            Simulation sim(start, LinearSpring{}, 0.01, threads);
            SimulationTestAccess::set_parallel_min(sim, 1);
            add_thermostat(sim, kind, 2e-3, 17);
            sim.advance(300);
            return sim.state();
        };
        const State a = run(1), b = run(2);
        EXPECT_TRUE(test::same_bits(a.ux, b.ux));
        EXPECT_TRUE(test::same_bits(a.uy, b.uy));
        EXPECT_TRUE(test::same_bits(a.vx, b.vx));
        EXPECT_TRUE(test::same_bits(a.vy, b.vy));
        EXPECT_TRUE(test::same_bits(a.bodies.theta, b.bodies.theta));
        EXPECT_TRUE(test::same_bits(a.bodies.omega, b.bodies.omega));
    }
}

// The deterministic half of the bodies' BAOAB: at T = 0 and a vanishing friction it is velocity
// Verlet, so on knobbed bodies pressed into contact (forces and torques from the first step) it
// follows the rigid-body method step for step; only the drift taken in two halves rounds
// differently, 1e-12 here. A dropped spin kick moves them by 2e-5 (tried).
TEST(Thermostats, LangevinBodiesWithoutNoiseOrFrictionFollowTheRigidBodyMethod) {
    auto run = [](bool langevin) {
        Simulation sim(knobbed_gas(4, 1.15), LinearSpring{}, 0.002);
        if (langevin)
            sim.add_method<LangevinMethod>(LangevinThermostat{0.0, 1e-13, 1, 0});
        // The kernel's name says which method steps the bodies.
        const std::string kernel = sim.report().kernel;
        EXPECT_EQ(kernel.find("Langevin") != std::string::npos, langevin) << kernel;
        EXPECT_EQ(kernel.find("rigid") != std::string::npos, !langevin) << kernel;
        EXPECT_EQ(kernel.find("verlet") != std::string::npos, !langevin) << kernel;
        sim.advance(2000);
        return sim.state();
    };
    const State a = run(true), b = run(false), start = knobbed_gas(4, 1.15);
    double gap = 0.0, moved = 0.0, spun = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        gap = std::max({gap, std::abs(a.ux[i] - b.ux[i]), std::abs(a.uy[i] - b.uy[i]),
                        std::abs(a.vx[i] - b.vx[i]), std::abs(a.vy[i] - b.vy[i])});
        moved = std::max(moved, std::abs(b.ux[i] - start.ux[i]));
    }
    for (std::size_t k = 0; k < a.bodies.size(); ++k) {
        gap = std::max({gap, std::abs(a.bodies.theta[k] - b.bodies.theta[k]),
                        std::abs(a.bodies.omega[k] - b.bodies.omega[k])});
        spun = std::max(spun, std::abs(b.bodies.omega[k] - start.bodies.omega[k]));
    }
    std::printf("Langevin (T = 0, gamma -> 0) against the rigid-body method: largest difference "
                "%.2g; the bodies moved %.2g and their spins changed by %.2g\n",
                gap, moved, spun);
    EXPECT_LT(gap, 1e-10);
    EXPECT_GT(moved, 1e-3) << "the bodies must move for the comparison to mean anything";
    EXPECT_GT(spun, 1e-3) << "the contacts must torque the bodies";
}

// What the thermostats refuse: bad values, the damping b beside Langevin's friction, a second
// one of a kind, a prescribed drive beside Bussi (whose grain it would rescale).
TEST(Thermostats, Refusals) {
    Simulation sim(State::from_snapshot(test::random_packing(20, 6.0, 6.0, false, 1)),
                   LinearSpring{}, 0.01);
    EXPECT_THROW(sim.add_method<LangevinMethod>(LangevinThermostat{-1.0}), std::invalid_argument);
    EXPECT_THROW(sim.add_method<LangevinMethod>(LangevinThermostat{1.0, 0.0}),
                 std::invalid_argument);
    EXPECT_THROW(sim.add_method<BussiMethod>(BussiThermostat{1.0, 0.0}), std::invalid_argument);
    EXPECT_THROW(sim.add_method<BussiMethod>(BussiThermostat{NAN}), std::invalid_argument);
    EXPECT_EQ(sim.method<LangevinMethod>(), nullptr);
    sim.set_damping(0.1);
    EXPECT_THROW(sim.add_method<LangevinMethod>(LangevinThermostat{1.0}), std::invalid_argument);
    sim.set_damping(0.0);
    sim.add_method<LangevinMethod>(LangevinThermostat{1.0});
    EXPECT_THROW(sim.set_damping(0.1), std::invalid_argument);
    EXPECT_THROW(sim.add_method<LangevinMethod>(LangevinThermostat{1.0}), std::invalid_argument);
    sim.remove_method<LangevinMethod>();
    EXPECT_EQ(sim.method<LangevinMethod>(), nullptr);
    sim.add_method<BussiMethod>(BussiThermostat{1.0});
    EXPECT_THROW(sim.add_method<BussiMethod>(BussiThermostat{1.0}), std::invalid_argument);
    sim.start_drive(Drive{0, 1e-3, 1.0, 0.0, false});
    EXPECT_THROW(sim.advance(1), std::logic_error);

    // On rigid bodies Langevin's friction replaces the rotational damping as it does b.
    Simulation bodies(knobbed_gas(3, 3.0), LinearSpring{}, 0.01);
    EXPECT_THROW(bodies.add_method<LangevinMethod>(LangevinThermostat{1.0, 1.0, 0, 0, 0.0}),
                 std::invalid_argument);
    bodies.set_rotational_damping(0.1);
    EXPECT_THROW(bodies.add_method<LangevinMethod>(LangevinThermostat{1.0}), std::invalid_argument);
    bodies.set_rotational_damping(0.0);
    bodies.add_method<LangevinMethod>(LangevinThermostat{1.0});
    EXPECT_THROW(bodies.set_rotational_damping(0.1), std::invalid_argument);
}

// A thermostat with the box barostat (the barostat wraps it, as listed): 1 and 2 threads agree.
TEST(Thermostats, BussiWithBarostatThreadsBitIdentical) {
    auto run = [](int threads) {
        State st = State::from_snapshot(test::random_packing(3000, 55.0, 55.0, false, 8));
        test::thermal_start(st, 1e-3, 10);
        Simulation sim(std::move(st), LinearSpring{}, 0.02, threads);
        SimulationTestAccess::set_parallel_min(sim, 1);
        sim.add_method<BarostatMethod>(BoxBarostat{0.05});
        sim.add_method<BussiMethod>(BussiThermostat{1e-3, 1.0, 19, 0});
        sim.advance(200);
        return sim.state();
    };
    const State a = run(1), b = run(2);
    EXPECT_TRUE(test::same_bits(a.box.Lx, b.box.Lx));
    EXPECT_TRUE(test::same_bits(a.ux, b.ux));
    EXPECT_TRUE(test::same_bits(a.vx, b.vx));
}
