// The dense eigensolver (LAPACK when built with it) against Eigen's own solver on the test
// packings; its eigenvectors' residuals and orthonormality; bit-identical spectra when repeated
// and for 1 vs 2 grains threads, in process and through the spectrum command.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <tbb/global_control.h>

#include "blas_threads.hpp"
#include "dense_eigensolver.hpp"
#include "helpers.hpp"
#include "hessian.hpp"
#include "run_binary.hpp"
#include "spectrum.hpp"

using grains::test::same_bits;

using namespace grains;

namespace {

struct Packing {
    const char* name;
    Snapshot s;
};

Snapshot inflated(Snapshot s, double factor) {
    for (double& d : s.diameter)
        d *= factor;
    return s;
}

// Hexagonal lattice between walls with light and heavy grains (m_L / m_S = 10), just compressed.
Snapshot pattern_lattice(int nx, int ny, MassPattern pattern) {
    LatticeSpec l{nx, ny, 1.0, true};
    Snapshot s = hexagonal_lattice(l);
    MassSpec m;
    m.pattern = pattern;
    m.m_small = 0.01;
    m.ratio = 10;
    assign_masses(s, l, m);
    return inflated(s, 1 + 1e-3);
}

// The N = 100 pattern: light and heavy rows.
Snapshot pattern_100() {
    return pattern_lattice(10, 10, MassPattern::b);
}

// 80 grains of diameter 1 or 1.4 (mass ~ area) at random, overlapping: negative modes too.
Snapshot random_bidisperse(unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Snapshot s;
    s.box = Box{9.0, 9.0, true, true};
    for (int i = 0; i < 80; ++i) {
        const double d = u(rng) < 0.5 ? 1.0 : 1.4;
        s.x.push_back(9.0 * u(rng));
        s.y.push_back(9.0 * u(rng));
        s.diameter.push_back(d);
        s.mass.push_back(d * d);
    }
    return s;
}

std::vector<Packing> test_packings() {
    return {{"device p~1e-3", inflated(test::device_lattice(), 1 + 1e-3)},
            {"device p~0.1", inflated(test::device_lattice(), 1.1)},
            {"pattern N=100", pattern_100()},
            {"random bidisperse", random_bidisperse(5)}};
}

// M^-1/2 H M^-1/2, built independently of dense_spectrum.
Eigen::MatrixXd dynamical_matrix(const Snapshot& s) {
    const Eigen::MatrixXd h = dense_hessian(s, LinearSpring{});
    Eigen::MatrixXd d = h;
    for (long i = 0; i < d.rows(); ++i)
        for (long j = 0; j < d.cols(); ++j)
            d(i, j) = h(i, j) / std::sqrt(s.mass[i / 2] * s.mass[j / 2]);
    return d;
}

bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return a.rows() == b.rows() && a.cols() == b.cols() &&
           std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// 400 grains, 800 modes: big enough that OpenBLAS splits its work between threads.
Snapshot device_400() {
    return pattern_lattice(20, 20, MassPattern::d);
}

} // namespace

TEST(DenseEigensolver, AgreesWithEigensSolverOnTestPackings) {
    for (const Packing& p : test_packings()) {
        SCOPED_TRACE(p.name);
        const Eigen::MatrixXd d = dynamical_matrix(p.s);
        const SymmetricEigen ref = symmetric_eigen_reference(d, false);
        const double scale = ref.values.cwiseAbs().maxCoeff();
        ASSERT_GT(scale, 0.0);
        for (bool vectors : {false, true}) {
            const SymmetricEigen got = symmetric_eigen(d, vectors);
            ASSERT_EQ(got.values.size(), ref.values.size());
            EXPECT_LT((got.values - ref.values).cwiseAbs().maxCoeff() / scale, 1e-10) << vectors;
        }
        // The spectrum the app uses agrees too, with and without vectors.
        for (bool keep : {false, true}) {
            const Spectrum sp = dense_spectrum(p.s, LinearSpring{}, keep);
            ASSERT_EQ(sp.lambda.size(), static_cast<std::size_t>(ref.values.size()));
            for (long k = 0; k < ref.values.size(); ++k)
                EXPECT_NEAR(sp.lambda[k], ref.values(k), 1e-10 * scale) << k;
            EXPECT_LT(sp.max_residual, 1e-10) << keep;
        }
    }
}

TEST(DenseEigensolver, EigenvectorsHaveSmallResidualsAndAreOrthonormal) {
    for (const Packing& p : test_packings()) {
        SCOPED_TRACE(p.name);
        const Eigen::MatrixXd d = dynamical_matrix(p.s);
        const SymmetricEigen got = symmetric_eigen(d, true);
        const long n = d.rows();
        ASSERT_EQ(got.vectors.rows(), n);
        ASSERT_EQ(got.vectors.cols(), n);
        const double scale = got.values.cwiseAbs().maxCoeff();
        const Eigen::MatrixXd r = d * got.vectors - got.vectors * got.values.asDiagonal();
        for (long k = 0; k < n; ++k)
            EXPECT_LT(r.col(k).norm() / scale, 1e-12) << k;
        const Eigen::MatrixXd gram = got.vectors.transpose() * got.vectors;
        EXPECT_LT((gram - Eigen::MatrixXd::Identity(n, n)).cwiseAbs().maxCoeff(), 1e-12);
        for (long k = 1; k < n; ++k)
            EXPECT_LE(got.values(k - 1), got.values(k)) << "ascending";
    }
}

TEST(DenseEigensolver, EigenvaluesKeepTheTraceAndFrobeniusNorm) {
    // Sum lambda = tr D and sum lambda^2 = ||D||_F^2, D built here: the eigenvalues-only path.
    for (const Packing& p : test_packings()) {
        SCOPED_TRACE(p.name);
        const Eigen::MatrixXd d = dynamical_matrix(p.s);
        const SymmetricEigen got = symmetric_eigen(d, false);
        EXPECT_NEAR(got.values.sum(), d.trace(), 1e-12 * got.values.cwiseAbs().sum());
        EXPECT_NEAR(got.values.squaredNorm(), d.squaredNorm(), 1e-12 * d.squaredNorm());
        EXPECT_EQ(got.vectors.size(), 0);
    }
}

TEST(DenseEigensolver, RepeatedSpectraAreBitIdentical) {
    const Snapshot s = device_400();
    for (bool keep : {false, true}) {
        const Spectrum a = dense_spectrum(s, LinearSpring{}, keep);
        const Spectrum b = dense_spectrum(s, LinearSpring{}, keep);
        EXPECT_TRUE(same_bits(a.lambda, b.lambda)) << keep;
        EXPECT_TRUE(same_bits(a.vectors, b.vectors)) << keep;
        EXPECT_EQ(a.max_residual, b.max_residual);
    }
}

TEST(DenseEigensolver, SpectrumIsBitIdenticalFor1And2Threads) {
    const Snapshot s = device_400();
    std::vector<Spectrum> runs;
    for (int threads : {1, 2}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        runs.push_back(dense_spectrum(s, LinearSpring{}, true));
    }
    EXPECT_TRUE(same_bits(runs[0].lambda, runs[1].lambda));
    EXPECT_TRUE(same_bits(runs[0].vectors, runs[1].vectors));
}

TEST(DenseEigensolver, SpectrumCommandWritesTheSameModesFor1And2Threads) {
    // The whole command at 800 modes: OpenBLAS's threads must not follow --threads.
    namespace fs = std::filesystem;
    const fs::path base =
        fs::temp_directory_path() / ("grains_dense_threads_" + std::to_string(getpid()));
    fs::remove_all(base);
    fs::create_directories(base);
    std::vector<std::string> csv;
    for (const char* t : {"1", "2"}) {
        const fs::path out = base / t;
        ASSERT_EQ(
            test_support::run_binary(GRAINS_BINARY,
                                     {"spectrum", GRAINS_SOURCE_DIR "/scenes/paper/BandGap.toml",
                                      "--set", "lattice.nx=20", "--set", "lattice.ny=20",
                                      "--threads", t, "--out", out.string()},
                                     base / (std::string("log") + t)),
            0)
            << test_support::slurp(base / (std::string("log") + t));
        csv.push_back(test_support::slurp(out / "spectrum.csv"));
    }
    EXPECT_GT(std::count(csv[0].begin(), csv[0].end(), '\n'), 800);
    EXPECT_EQ(csv[0], csv[1]);
    fs::remove_all(base);
}

extern "C" __attribute__((weak)) int openblas_get_num_threads();

// BLAS thread leases: leases of one count run side by side, one of another count waits until
// they end (the count never changes under a running call), one inside another of its thread
// joins it; the dense solve's count depends on the size alone.
TEST(BlasThreads, LeasesOfOneCountShareAndAnotherCountWaits) {
    std::atomic<bool> b_in{false};
    std::thread b;
    {
        const BlasThreads a(1);
        if (openblas_get_num_threads) {
            EXPECT_EQ(openblas_get_num_threads(), 1);
        }
        // Another lease of 1, on another thread, does not wait for a.
        std::thread c([] { const BlasThreads same(1); });
        c.join();
        // One of 2 waits while a lives.
        b = std::thread([&] {
            const BlasThreads other(2);
            if (openblas_get_num_threads) {
                EXPECT_EQ(openblas_get_num_threads(), 2);
            }
            b_in = true;
        });
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        EXPECT_FALSE(b_in.load());
        // Nested on this thread: joins a, whatever count it asks.
        const BlasThreads nested(2);
        if (openblas_get_num_threads) {
            EXPECT_EQ(openblas_get_num_threads(), 1);
        }
    }
    b.join();
    EXPECT_TRUE(b_in.load());
    EXPECT_EQ(dense_eigen_blas_threads(60), 1);
    EXPECT_EQ(dense_eigen_blas_threads(1023), 1);
    EXPECT_EQ(dense_eigen_blas_threads(1024),
              static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
}
