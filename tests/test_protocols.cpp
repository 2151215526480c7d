// The protocols on scenes built in code: no scene file, no output folder, no JSON. Each result
// is checked against something independent of the protocol (linear response, a recount of the
// Voronoi pairs, the same run uninterrupted).
#include <cmath>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "linear_response.hpp"
#include "protocols/cooling_run.hpp"
#include "protocols/driven_gain.hpp"
#include "protocols/prepare_scene.hpp"
#include "protocols/umbrella_sampling.hpp"
#include "spectrum.hpp"
#include "voronoi_nkk.hpp"

namespace grains {
namespace {

// The N = 30 device of scenes/device.toml, written as the struct.
Scene device() {
    Scene sc;
    sc.source = "<test device>";
    sc.lattice.nx = 6;
    sc.lattice.ny = 5;
    sc.masses.pattern = MassPattern::d;
    sc.masses.m_small = 0.01;
    sc.masses.ratio = 10.0;
    sc.masses.alternate_even_rows = true;
    sc.pressure.target = 0.1;
    sc.dynamics.damping = 1e-3;
    sc.drive = {true, 1e-6, 14.9, false};
    return sc;
}

// A periodic knobbed mixture at constant pressure (scenes/crystallize_umbrella.toml, shorter).
Scene mixture(bool umbrella) {
    Scene sc;
    sc.source = "<test mixture>";
    sc.lattice.nx = 5;
    sc.lattice.ny = 6;
    sc.lattice.walls = false;
    sc.lx = 6.15;
    sc.ly = 6.4;
    Scene::Crystallize& c = sc.crystallize;
    c.constant_pressure = true;
    c.pressure = 5e-3;
    c.melt_time = 100.0;
    c.max_time = 800.0;
    c.umbrella = umbrella;
    c.copies = 3;
    c.round_time = 100.0;
    return sc;
}

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

void expect_gain_matches_linear_response(Scene sc) {
    sc.gain.periods = 4000;
    PreparedScene p = prepare_scene(sc, 1);
    const Snapshot relaxed = p.sim->state().snapshot();
    const DrivenGain d = run_driven_gain(sc, *p.sim);
    LinearResponseSetup lrs{relaxed.ports.input, relaxed.ports.output, false, sc.dynamics.damping};
    const double g_lin = linear_response(relaxed, sc.law, lrs, {sc.drive.omega}).points[0].gain;
    lrs.dt = d.dt;
    const double g_lin_dt = linear_response(relaxed, sc.law, lrs, {sc.drive.omega}).points[0].gain;
    // The bound measure_gain reports: the window's part and the time step's.
    const double bound = 2.0 * std::max(std::abs(d.gain - d.gain_first_half),
                                        std::abs(d.gain - d.gain_second_half)) +
                         d.side_bins + std::abs(g_lin_dt - g_lin);
    EXPECT_GT(d.gain, 0.0);
    EXPECT_LE(std::abs(d.gain - g_lin), bound) << "G = " << d.gain << ", linear " << g_lin;
    EXPECT_LT(bound, 0.2 * g_lin); // a bound that says something
    EXPECT_EQ(d.samples, static_cast<long>(d.steps / sc.gain.sample_every));
    EXPECT_NEAR(d.f3_amplitude, sc.drive.amplitude, 1e-3 * sc.drive.amplitude);
    // Every force evaluation ran the scene's law.
    const KernelCounts k = p.sim->timings().kernels;
    long own = 0, other = 0;
    for (std::size_t l = 0; l < kPairLawCount; ++l)
        for (long n : k.n[l])
            (l == sc.law.kind ? own : other) += n;
    EXPECT_GT(own, d.steps);
    EXPECT_EQ(other, 0);
}

TEST(Protocols, DrivenGainMatchesLinearResponseWithinItsOwnBound) {
    expect_gain_matches_linear_response(device());
}

// The device with Hertzian contacts relaxes to its pressure, is mechanically stable, has a gap,
// and its MD gain at a frequency inside a band (the Hertzian device's spectrum ends near 12)
// agrees with its linear response.
TEST(Protocols, HertzianDeviceRelaxesHasAGapAndItsGainMatchesLinearResponse) {
    Scene sc = device();
    sc.law = HertzianSpring{1.0};
    PreparedScene p = prepare_scene(sc, 1);
    const Snapshot relaxed = p.sim->state().snapshot();
    const ContactSummary c = summarize_contacts(relaxed, sc.law);
    EXPECT_NEAR(c.pressure, sc.pressure.target, 1e-6 * sc.pressure.target);
    const Spectrum sp = dense_spectrum(relaxed, sc.law);
    EXPECT_TRUE(sp.stable());
    EXPECT_LT(sp.max_residual, 1e-8);
    double widest = 0.0;
    for (std::size_t k = 1; k < sp.omega.size(); ++k)
        if (sp.omega[k - 1] > 1e-6)
            widest = std::max(widest, sp.omega[k] - sp.omega[k - 1]);
    EXPECT_GT(widest, 1.0) << "a band gap";
    // Not the linear device: its spectrum ends lower (softer contacts at these overlaps).
    const Scene linear = device();
    const Snapshot linear_device = prepare_scene(linear, 1).sim->state().snapshot();
    EXPECT_LT(sp.omega.back(), 0.9 * dense_spectrum(linear_device, linear.law).omega.back());
    sc.drive.omega = 7.0;
    expect_gain_matches_linear_response(sc);
}

TEST(Protocols, CoolingSnapshotsAgreeWithAnIndependentVoronoiCount) {
    Scene sc = mixture(false);
    sc.crystallize.snapshot_nkk = {0.0}; // any: keep one snapshot per N_kk seen
    const Snapshot lattice = build_snapshot(sc);
    const CrystallizeRun r = run_cooling_ic(sc, lattice, 0);
    ASSERT_GE(r.path.size(), 3u);
    ASSERT_FALSE(r.snapshots.empty());
    for (std::size_t k = 1; k < r.path.size(); ++k) {
        EXPECT_GT(r.path[k].time, r.path[k - 1].time);
        EXPECT_GE(r.path[k].phase, r.path[k - 1].phase); // melt, then cooling
    }
    EXPECT_TRUE(r.has_barostat);
    EXPECT_GT(r.baro_mass, 0.0);
    for (const MixtureSnapshot& s : r.snapshots) {
        std::vector<double> x, y;
        std::vector<bool> knobbed;
        for (const MixtureSnapshot::Body& b : s.bodies) {
            x.push_back(b.x);
            y.push_back(b.y);
            knobbed.push_back(b.knobbed);
        }
        Box box;
        box.Lx = s.lx;
        box.Ly = s.ly;
        box.periodic_x = s.periodic_x;
        box.periodic_y = s.periodic_y;
        VoronoiOptions o;
        o.sigma = s.sigma;
        const VoronoiNkk v = voronoi_nkk(x, y, box, knobbed, o);
        EXPECT_EQ(static_cast<long>(v.n_kk), s.nkk);
        EXPECT_EQ(v.kk_edges, s.kk_pairs);
    }
    const PathSummary sum = summarise_path(r.path);
    EXPECT_EQ(sum.final_nkk, r.path.back().nkk);
    EXPECT_TRUE(same_bits(sum.final_area, r.path.back().area));
    EXPECT_GT(sum.liquid_samples, 0);
}

TEST(Protocols, UmbrellaResumedFromItsProgressEqualsTheUninterruptedRun) {
    const Scene sc = mixture(true);
    const Snapshot lattice = build_snapshot(sc);
    struct Stop {};
    for (std::size_t ic = 0; ic < 4; ++ic) {
        UmbrellaProgress saved;
        bool stopped = false;
        UmbrellaHooks first;
        first.on_round = [&](const UmbrellaProgress& p) {
            saved = p;
            stopped = true;
            throw Stop{};
        };
        try {
            (void)run_umbrella_ic(sc, lattice, ic, first);
        } catch (const Stop&) {
        }
        if (!stopped)
            continue; // no round continued the run on this initial condition: try the next
        const CrystallizeRun whole = run_umbrella_ic(sc, lattice, ic);
        UmbrellaHooks again;
        again.resume = &saved;
        const CrystallizeRun resumed = run_umbrella_ic(sc, lattice, ic, again);
        ASSERT_EQ(whole.path.size(), resumed.path.size());
        for (std::size_t k = 0; k < whole.path.size(); ++k) {
            EXPECT_TRUE(same_bits(whole.path[k].time, resumed.path[k].time)) << k;
            EXPECT_TRUE(same_bits(whole.path[k].temperature, resumed.path[k].temperature)) << k;
            EXPECT_EQ(whole.path[k].nkk, resumed.path[k].nkk) << k;
        }
        EXPECT_EQ(whole.steps, resumed.steps);
        EXPECT_EQ(whole.stopped_by, resumed.stopped_by);
        ASSERT_EQ(whole.winners.size(), resumed.winners.size());
        ASSERT_GE(whole.winners.size(), 1u);
        // Every won round lowered N_kk by at least one pair (delta_n N = 0.3 < 1) below the
        // round's start: round 0's is the winner's liquid at the end of its melt.
        long before = 0;
        for (const PathSample& s : whole.path)
            if (s.phase == 0)
                before = s.nkk;
        for (const RoundWinner& w : whole.winners) {
            EXPECT_LE(w.nkk, before - 1);
            EXPECT_LT(w.copy, static_cast<std::size_t>(sc.crystallize.copies));
            before = w.nkk;
        }
        return;
    }
    FAIL() << "no initial condition won a round that continued";
}

} // namespace
} // namespace grains
