// The partial spectrum (edges by shift-and-invert Lanczos, confirmed by inertia) against the
// earlier bisection path kept as its reference: the same edges, modes and count below the target
// on the test packings and at N ~ 1e4, the dense modes on a small device; bit-identical for 1 vs 2
// threads, in process and through the spectrum command.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "helpers.hpp"
#include "partial_spectrum.hpp"
#include "run_binary.hpp"
#include "spectrum.hpp"

using grains::test::same_bits;

using namespace grains;

namespace {

// Ascending modes, those within 1e-10 (relative) of the previous one dropped.
std::vector<double> distinct(std::vector<double> w) {
    w.erase(std::unique(w.begin(), w.end(),
                        [](double x, double y) { return std::abs(y - x) <= 1e-10 * std::abs(y); }),
            w.end());
    return w;
}

// Eigen's LDL^T, and MUMPS's when the build has it.
std::vector<LdltBackend> backends() {
    std::vector<LdltBackend> b{LdltBackend::eigen};
    if (mumps_built())
        b.push_back(LdltBackend::mumps);
    return b;
}

void expect_agrees_with_reference(const Snapshot& s, double target, int n_modes,
                                  LdltBackend backend = LdltBackend::eigen) {
    SCOPED_TRACE("target " + std::to_string(target) + ", " + std::to_string(n_modes) +
                 " modes, backend " + std::to_string(static_cast<int>(backend)));
    const PartialSpectrum got = partial_spectrum(s, LinearSpring{}, target, n_modes, backend);
    const PartialSpectrum ref = partial_spectrum_by_bisection(s, LinearSpring{}, target, n_modes);
    ASSERT_TRUE(ref.converged);
    EXPECT_TRUE(got.converged);
    EXPECT_EQ(got.modes_below_target, ref.modes_below_target);
    EXPECT_NEAR(got.gap_at_target.low, ref.gap_at_target.low,
                1e-10 * std::abs(ref.gap_at_target.low));
    EXPECT_NEAR(got.gap_at_target.high, ref.gap_at_target.high,
                1e-10 * std::abs(ref.gap_at_target.high));
    // Repeated modes come out equal only to Spectra's accuracy, so each list keeps them once or
    // twice as rounding falls; the distinct modes must agree.
    const std::vector<double> a = distinct(got.omega), b = distinct(ref.omega);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t q = 0; q < b.size(); ++q)
        EXPECT_NEAR(a[q], b[q], 1e-10 * std::abs(b[q])) << q;
    EXPECT_LT(got.max_residual, 1e-8);
}

} // namespace

TEST(PartialSpectrum, AgreesWithBisectionOnPatternDDevice) {
    const Snapshot s = test::pattern_d_lattice(16, 14);
    for (LdltBackend backend : backends())
        for (double target : {14.9, 6.0, 3.0, 16.5})
            for (int n_modes : {4, 12})
                expect_agrees_with_reference(s, target, n_modes, backend);
}

TEST(PartialSpectrum, AgreesWithBisectionOnRandomPacking) {
    // Overlapping random grains, unrelaxed: no lattice symmetry, and negative modes below zero.
    const Snapshot s = test::random_packing(300, 15.0, 15.0, false, 7);
    for (LdltBackend backend : backends())
        for (double target : {0.5, 1.0, 1.5})
            expect_agrees_with_reference(s, target, 8, backend);
}

TEST(PartialSpectrum, SmallDeviceHasTheDenseModesNearestEachEdge) {
    // Against the dense spectrum, not the reference: at 5.0 the reference misses one copy of the
    // repeated mode at 4.4138 and returns the next one down instead.
    Snapshot s = test::device_lattice();
    for (double& d : s.diameter)
        d *= 1 + 1e-6;
    const std::vector<double> lam = dense_spectrum(s, LinearSpring{}).lambda;
    const long per_side = 3;
    for (double target : {5.0, 12.0}) {
        SCOPED_TRACE(target);
        const PartialSpectrum got = partial_spectrum(s, LinearSpring{}, target, 2 * per_side);
        const auto hi = std::lower_bound(lam.begin(), lam.end(), target * target);
        ASSERT_TRUE(hi != lam.begin() && hi != lam.end());
        EXPECT_EQ(got.modes_below_target, hi - lam.begin());
        // The per_side modes nearest each edge, repeated modes counted each time.
        std::vector<double> want;
        for (const double edge : {*(hi - 1), *hi}) {
            std::vector<double> by_distance = lam;
            std::sort(by_distance.begin(), by_distance.end(),
                      [&](double a, double b) { return std::abs(a - edge) < std::abs(b - edge); });
            for (long q = 0; q < per_side; ++q)
                want.push_back(std::sqrt(by_distance[static_cast<std::size_t>(q)]));
        }
        std::sort(want.begin(), want.end());
        const std::vector<double> a = distinct(got.omega), b = distinct(want);
        ASSERT_EQ(a.size(), b.size());
        for (std::size_t q = 0; q < b.size(); ++q)
            EXPECT_NEAR(a[q], b[q], 1e-10 * b[q]) << q;
        EXPECT_NEAR(got.gap_at_target.low, std::sqrt(*(hi - 1)), 1e-10 * std::sqrt(*(hi - 1)));
        EXPECT_NEAR(got.gap_at_target.high, std::sqrt(*hi), 1e-10 * std::sqrt(*hi));
        EXPECT_LT(got.max_residual, 1e-8);
    }
}

TEST(PartialSpectrum, AgreesWithBisectionAtTenThousandGrains) {
    const Snapshot s = test::pattern_d_lattice(94, 108); // BM_PartialSpectrum/10000's 10152 grains
    const PartialSpectrum ref = partial_spectrum_by_bisection(s, LinearSpring{}, 14.9, 4);
    for (LdltBackend backend : backends()) {
        SCOPED_TRACE(static_cast<int>(backend));
        const PartialSpectrum got = partial_spectrum(s, LinearSpring{}, 14.9, 4, backend);
        EXPECT_TRUE(got.converged);
        EXPECT_EQ(got.modes_below_target, ref.modes_below_target);
        EXPECT_NEAR(got.gap_at_target.low, ref.gap_at_target.low, 1e-10 * ref.gap_at_target.low);
        EXPECT_NEAR(got.gap_at_target.high, ref.gap_at_target.high, 1e-10 * ref.gap_at_target.high);
        const std::vector<double> a = distinct(got.omega), b = distinct(ref.omega);
        ASSERT_EQ(a.size(), b.size());
        for (std::size_t q = 0; q < b.size(); ++q)
            EXPECT_NEAR(a[q], b[q], 1e-10 * std::abs(b[q])) << q;
        EXPECT_LT(got.max_residual, 1e-8);
    }
}

TEST(PartialSpectrum, BitIdenticalFor1And2Threads) {
    const Snapshot s = test::pattern_d_lattice(48, 42);
    for (LdltBackend backend : backends()) {
        SCOPED_TRACE(static_cast<int>(backend));
        std::vector<PartialSpectrum> runs;
        for (int threads : {1, 2}) {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
            runs.push_back(partial_spectrum(s, LinearSpring{}, 14.9, 8, backend));
        }
        EXPECT_TRUE(same_bits(runs[0].omega, runs[1].omega));
        EXPECT_EQ(runs[0].gap_at_target.low, runs[1].gap_at_target.low);
        EXPECT_EQ(runs[0].gap_at_target.high, runs[1].gap_at_target.high);
        EXPECT_EQ(runs[0].max_residual, runs[1].max_residual);
        EXPECT_EQ(runs[0].modes_below_target, runs[1].modes_below_target);
    }
}

TEST(PartialSpectrum, SpectrumCommandWritesTheSameModesFor1And2Threads) {
    namespace fs = std::filesystem;
    const fs::path base =
        fs::temp_directory_path() / ("grains_partial_threads_" + std::to_string(getpid()));
    fs::remove_all(base);
    fs::create_directories(base);
    std::vector<std::string> csv;
    for (const char* t : {"1", "2"}) {
        const fs::path out = base / t;
        const fs::path log = base / (std::string("log") + t);
        ASSERT_EQ(
            test_support::run_binary(
                GRAINS_BINARY,
                {"spectrum", GRAINS_SOURCE_DIR "/scenes/paper/BandGap.toml", "--set",
                 "lattice.nx=30", "--set", "lattice.ny=30", "--set", "analysis.method=partial",
                 "--set", "analysis.target_omega=14.9", "--threads", t, "--out", out.string()},
                log),
            0)
            << test_support::slurp(log);
        csv.push_back(test_support::slurp(out / "spectrum.csv"));
    }
    EXPECT_GT(std::count(csv[0].begin(), csv[0].end(), '\n'), 4);
    EXPECT_EQ(csv[0], csv[1]);
    fs::remove_all(base);
}
