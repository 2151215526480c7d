// Gains: closed-form transfer functions, the streaming DFT against FFTW, linear response against
// MD, amplitude independence, switching-time extraction, contact breaking, single-grain control.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "dft.hpp"
#include "helpers.hpp"
#include "hessian.hpp"
#include "io/scene_file.hpp"
#include "linear_response.hpp"
#include "measurements/measure.hpp"
#include "protocols/prepare_scene.hpp"
#include "switching.hpp"

using namespace grains;
using C = std::complex<double>;

namespace {

// Three grains on a ring along x (periodic cell 3a, a < sigma): grain 0 is driven; the x motion
// of grains 1, 2 is a two-mass chain: [(2k - w^2 m1 + i w b) -k; -k (2k - w^2 m2 + i w b)] U = k.
Snapshot ring3(double m1, double m2) {
    const double a = 0.95;
    Snapshot s;
    s.box = Box{3 * a, 6.0, true, true};
    for (int i = 0; i < 3; ++i) {
        s.x.push_back((i + 0.5) * a);
        s.y.push_back(3.0);
        s.diameter.push_back(1.0);
    }
    s.mass = {1.0, m1, m2};
    return s;
}

C chain_u1(double w, double m1, double m2, double b) {
    const double k = 1.0; // eps / s^2
    const C a11(2 * k - w * w * m1, w * b), a22(2 * k - w * w * m2, w * b);
    const C det = a11 * a22 - k * k;
    return (k * a22 + k * k) / det;
}

double md_gain(const Snapshot& s, double w, double b, double a0, double periods, int out = 1) {
    const double period = 2 * M_PI / w;
    Simulation sim(State::from_snapshot(s), LinearSpring{}, period / 256);
    sim.set_damping(b);
    sim.start_drive(Drive{0, a0, w, 0.0, false});
    StreamingDft f1(w, sim.dt()), f3(w, sim.dt());
    f1.add(0.0);
    f3.add(0.0);
    const long n = static_cast<long>(periods * 256);
    for (long k = 1; k < n; ++k) {
        sim.advance(1);
        f1.add(sim.state().ux[out]);
        f3.add(sim.state().ux[0]);
    }
    return std::abs(f1.value()) / std::abs(f3.value());
}

} // namespace

TEST(Transfer, SingleOscillatorClosedForm) {
    // Equal masses: U1 = U2 and the chain is one damped oscillator, U = k / (k - w^2 m + i w b).
    const Snapshot s = ring3(1.0, 1.0);
    const double b = 0.05;
    std::vector<double> ws = {0.3, 0.9, 1.0, 1.1, 2.5};
    const LinearResponse lr = linear_response(s, LinearSpring{}, {0, 1, false, b}, ws);
    for (std::size_t q = 0; q < ws.size(); ++q) {
        const double w = ws[q];
        const double exact = std::abs(1.0 / C(1.0 - w * w, w * b));
        EXPECT_NEAR(lr.points[q].gain / exact, 1.0, 1e-10) << w;
    }
    // MD (velocity Verlet, 256 steps per period) against the same closed form, off resonance.
    for (double w : {0.6, 1.6}) {
        const double exact = std::abs(1.0 / C(1.0 - w * w, w * b));
        EXPECT_NEAR(md_gain(s, w, b, 1e-6, 400) / exact, 1.0, 2e-3) << w;
    }
}

TEST(Transfer, TwoMassChainClosedForm) {
    const double m1 = 1.0, m2 = 3.0, b = 0.02;
    const Snapshot s = ring3(m1, m2);
    std::vector<double> ws;
    for (double w = 0.2; w < 2.0; w += 0.13)
        ws.push_back(w);
    const LinearResponse lr = linear_response(s, LinearSpring{}, {0, 1, false, b}, ws);
    for (std::size_t q = 0; q < ws.size(); ++q)
        EXPECT_NEAR(lr.points[q].gain / std::abs(chain_u1(ws[q], m1, m2, b)), 1.0, 1e-10) << ws[q];
    // MD between the two resonances (0.67, 1.49), where a 1e-5 frequency error moves G little.
    const double w = 1.1;
    EXPECT_NEAR(md_gain(s, w, b, 1e-6, 600) / std::abs(chain_u1(w, m1, m2, b)), 1.0, 2e-3);
}

TEST(Dft, StreamingBinEqualsFftwBin) {
    const std::size_t m = 40000;
    const double delta = 0.01, T = m * delta;
    const int l = 237;
    const double w = 2 * M_PI * l / T;
    std::vector<double> x(m);
    StreamingDft d(w, delta);
    for (std::size_t n = 0; n < m; ++n) {
        x[n] = 1e-9 * std::sin(w * n * delta + 0.4) + 3e-10 * std::cos(2.7 * n * delta) + 1e-12 * n;
        d.add(x[n]);
    }
    const FourierSpectrum f = fourier_spectrum(x, delta);
    EXPECT_NEAR(f.omega[l], w, 1e-12);
    EXPECT_NEAR(std::abs(d.value() - f.f[l]) / std::abs(f.f[l]), 0.0, 1e-10);
}

TEST(Dft, TwoSignalBinIsTwoOneSignalBinsBitForBit) {
    const double delta = 0.01, w = 3.7;
    StreamingDft a(w, delta), b(w, delta), ab(w, delta);
    for (std::size_t n = 0; n < 5000; ++n) { // past several anchors
        const double x = std::sin(0.31 * n) + 1e-3 * n, y = std::cos(1.7 * n);
        a.add(x);
        b.add(y);
        ab.add(x, y);
    }
    EXPECT_EQ(ab.value(), a.value());
    EXPECT_EQ(ab.value2(), b.value());
    EXPECT_EQ(ab.samples(), 5000u);
}

TEST(Gain, LinearResponseMatchesMdOnDevice) {
    const Scene sc = parse_scene(builtin_device_scene(), "dev", {"gain.periods=10000"});
    PreparedScene p = prepare_scene(sc, 1);
    const nlohmann::json j = measure_gain(sc, p);
    EXPECT_FALSE(j["contacts_changed"].get<bool>());
    EXPECT_EQ(j["fixed_network_fallback_step"].get<long>(), -1);
    EXPECT_NEAR(j["gain"].get<double>() / j["gain_linear"].get<double>(), 1.0, 0.01);
    EXPECT_LT(j["error_estimate"].get<double>(), 0.03 * j["gain"].get<double>());
}

TEST(Gain, IndependentOfAmplitudeInLinearRegime) {
    std::vector<double> g;
    for (const char* a : {"drive.amplitude=1e-9", "drive.amplitude=1e-6"}) {
        const Scene sc = parse_scene(builtin_device_scene(), "dev", {"gain.periods=300", a});
        PreparedScene p = prepare_scene(sc, 1);
        g.push_back(measure_gain(sc, p)["gain"].get<double>());
    }
    EXPECT_NEAR(g[0] / g[1], 1.0, 1e-6);
}

TEST(Gain, FixedNetworkAndVerletListAgree) {
    std::vector<double> g;
    for (const char* f : {"gain.fixed_network=true", "gain.fixed_network=false"}) {
        const Scene sc = parse_scene(builtin_device_scene(), "dev", {"gain.periods=200", f});
        PreparedScene p = prepare_scene(sc, 1);
        g.push_back(measure_gain(sc, p)["gain"].get<double>());
    }
    EXPECT_NEAR(g[0] / g[1], 1.0, 1e-9);
}

TEST(Gain, ContactBreakingDetected) {
    // Low pressure: linear response gives A0*; below it no contact changes, well above it they do.
    const Scene base =
        parse_scene(builtin_device_scene(), "dev", {"pressure.target=1e-6", "drive.omega=16"});
    PreparedScene p0 = prepare_scene(base, 1);
    const LinearResponse lr =
        linear_response(p0.sim->state().snapshot(), base.law,
                        {p0.lattice.ports.input, p0.lattice.ports.output, false, 1e-3}, {16.0});
    const double a_star = lr.points[0].a0_break;
    ASSERT_GT(a_star, 0.0);
    for (double f : {0.5, 2.0}) {
        std::ostringstream a;
        a << "drive.amplitude=" << f * a_star;
        const Scene sc =
            parse_scene(builtin_device_scene(), "dev",
                        {"pressure.target=1e-6", "drive.omega=16", "gain.periods=400", a.str()});
        PreparedScene p = prepare_scene(sc, 1);
        const nlohmann::json j = measure_gain(sc, p);
        EXPECT_EQ(j["contacts_changed"].get<bool>(), f > 1.0) << "A0 = " << f << " A0*";
    }
}

TEST(Switching, TimeFromSyntheticStep) {
    // Amplitude A_on before t*, then relaxing to A_off with time constant tau: the geometric mean
    // is crossed at tau ln((A_on - A_off) / (sqrt(A_on A_off) - A_off)) after t*.
    const double w = 2 * M_PI, delta = 1.0 / 64, t_star = 50, tau = 40, a_on = 1.0, a_off = 1e-3;
    std::vector<double> x;
    for (int n = 0; n < 64 * 700; ++n) { // long enough to settle at A_off
        const double t = n * delta;
        const double a = t < t_star ? a_on : a_off + (a_on - a_off) * std::exp(-(t - t_star) / tau);
        x.push_back(a * std::sin(w * t));
    }
    const WindowedAmplitude wa =
        sliding_window_amplitude(x, delta, 0.0, w, 64, 16); // 1-period windows
    const double f_on = wa.f.front(), f_off = wa.f.back();
    EXPECT_NEAR(f_on, 0.5, 1e-3); // |DFT| / M of a sine of amplitude 1
    const double ts = switching_time(wa, t_star, f_on, f_off);
    const double exact = tau * std::log((a_on - a_off) / (std::sqrt(a_on * a_off) - a_off));
    EXPECT_NEAR(ts, exact, 1.0); // within one window
}

TEST(SingleGrain, ResizeMatchesPressureFromRelaxedPacking) {
    // Shrink the control grain by 1e-4 and relax (FIRE); compare with first-order theory from
    // the relaxed packing: u = H^+ dF/dsigma_c dsigma, then the virial at (x + u, sigma + dsigma).
    const Scene sc = parse_scene(builtin_device_scene(), "dev", {"pressure.target=0.1"});
    PreparedScene p = prepare_scene(sc, 1);
    const Snapshot s0 = p.sim->state().snapshot();
    const int c = s0.ports.control;
    const double dsig = -1e-4 * s0.diameter[c];
    Snapshot flat = s0; // absolute positions, no displacement part
    for (std::size_t i = 0; i < flat.size(); ++i) {
        flat.x[i] = s0.px(i);
        flat.y[i] = s0.py(i);
    }
    flat.ux.clear();
    flat.uy.clear();
    const long n = 2 * static_cast<long>(flat.size());
    std::vector<double> fxp, fyp, fxm, fym;
    Snapshot sp = flat, sm = flat;
    sp.diameter[c] += 1e-7;
    sm.diameter[c] -= 1e-7;
    test::reference_forces(sp, fxp, fyp);
    test::reference_forces(sm, fxm, fym);
    Eigen::VectorXd g(n);
    for (long i = 0; i < n / 2; ++i) {
        g(2 * i) = (fxp[i] - fxm[i]) / 2e-7;
        g(2 * i + 1) = (fyp[i] - fym[i]) / 2e-7;
    }
    const Eigen::MatrixXd h = dense_hessian(flat, LinearSpring{});
    const Eigen::VectorXd u = h.completeOrthogonalDecomposition().solve(g * dsig); // H u = dF
    Snapshot pred = flat;
    pred.diameter[c] += dsig;
    for (long i = 0; i < n / 2; ++i) {
        pred.x[i] += u(2 * i);
        pred.y[i] += u(2 * i + 1);
    }
    const double p_pred = summarize_contacts(pred, LinearSpring{}).pressure;
    const double p0 = summarize_contacts(flat, LinearSpring{}).pressure;
    Simulation& sim = *p.sim;
    const std::vector<double> sigma0 = sim.state().diameter;
    const RelaxResult r =
        relax_at_delta(sim, sigma0, c, dsig / s0.diameter[c], true, FireParams{1e-13});
    EXPECT_NEAR((r.pressure - p0) / (p_pred - p0), 1.0, 1e-3);
    EXPECT_LT(r.pressure, p0);
}
