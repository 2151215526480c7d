#include "linear_response.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Sparse>
#include <Eigen/SparseLU>

#include "hessian.hpp"
#include "model/contacts.hpp"

namespace grains {

namespace {

// -omega^2 m + i omega b, or with dt > 0 its discrete counterpart: velocity Verlet with damping
// factors c = exp(-b dt / 2m) before and after the kicks gives, for x_n = X z^n, z = e^{i omega
// dt}, (x_{n+1} - x_n) - c^2 (x_n - x_{n-1}) = (dt^2 / 2)(1 + c^2) a_n, i.e. the term
// m (z - 1)(z - c^2) / (z (dt^2 / 2)(1 + c^2)) -> -omega^2 m + i omega b as dt -> 0.
std::complex<double> inertia_term(double w, double m, double b, double dt) {
    using C = std::complex<double>;
    if (dt <= 0.0)
        return C(-w * w * m, w * b);
    const double c2 = std::exp(-b * dt / m);
    const C z = std::polar(1.0, w * dt);
    return m * (z - 1.0) * (z - c2) / (z * (0.5 * dt * dt * (1.0 + c2)));
}

} // namespace

LinearResponse linear_response(const Snapshot& s, const PairLaw& law,
                               const LinearResponseSetup& setup,
                               const std::vector<double>& omegas) {
    const auto t0 = std::chrono::steady_clock::now();
    using C = std::complex<double>;
    const long n = 2 * static_cast<long>(s.size());
    if (setup.input < 0 || setup.output < 0 || setup.input == setup.output)
        throw std::invalid_argument("linear_response: input and output must be two grains");
    const long in_x = 2L * setup.input, in_y = in_x + 1;
    // Free coordinates: all but the prescribed ones.
    std::vector<long> free_of(static_cast<std::size_t>(n), -1), coord;
    for (long c = 0; c < n; ++c)
        if (c != in_x && !(setup.hold_input_y && c == in_y)) {
            free_of[static_cast<std::size_t>(c)] = static_cast<long>(coord.size());
            coord.push_back(c);
        }
    const long nf = static_cast<long>(coord.size());
    std::vector<Eigen::Triplet<double>> kt;
    Eigen::VectorXd rhs_k = Eigen::VectorXd::Zero(nf); // -K_{f, in_x}
    assemble_hessian(s, law, [&](long r, long c, double v) {
        const long fr = free_of[static_cast<std::size_t>(r)],
                   fc = free_of[static_cast<std::size_t>(c)];
        if (fr >= 0 && fc >= 0)
            kt.emplace_back(fr, fc, v);
        else if (fr >= 0 && c == in_x)
            rhs_k(fr) -= v;
    });
    Eigen::SparseMatrix<double> k(nf, nf);
    k.setFromTriplets(kt.begin(), kt.end());
    Eigen::VectorXd mass(nf);
    for (long f = 0; f < nf; ++f)
        mass(f) = s.mass[static_cast<std::size_t>(coord[static_cast<std::size_t>(f)] / 2)];

    // Contacts for the breaking amplitude: normal displacement amplitude vs overlap.
    struct Contact {
        long i, j;
        double nx, ny, overlap;
    };
    std::vector<Contact> contacts;
    for_each_pair_contact(s, [&](const PairContact& c) {
        contacts.push_back(
            {static_cast<long>(c.i), static_cast<long>(c.j), c.dx / c.r, c.dy / c.r, c.s - c.r});
    });
    struct WallC {
        long i;
        double overlap;
    };
    std::vector<WallC> walls;
    for_each_wall_contact(s, [&](std::size_t i, const WallContact& w) {
        walls.push_back({static_cast<long>(i), s.diameter[i] - w.gap});
    });

    LinearResponse out;
    Eigen::SparseLU<Eigen::SparseMatrix<C>> lu;
    bool analysed = false;
    for (double w : omegas) {
        Eigen::SparseMatrix<C> a = k.cast<C>();
        for (long f = 0; f < nf; ++f)
            a.coeffRef(f, f) += inertia_term(w, mass(f), setup.damping, setup.dt);
        a.makeCompressed();
        if (!analysed) {
            lu.analyzePattern(a);
            analysed = true;
        }
        lu.factorize(a);
        if (lu.info() != Eigen::Success)
            throw std::runtime_error("linear_response: singular system at omega = " +
                                     std::to_string(w));
        const Eigen::VectorXcd uf = lu.solve(rhs_k.cast<C>());
        Eigen::VectorXcd u = Eigen::VectorXcd::Zero(n); // full displacement, unit input amplitude
        for (long f = 0; f < nf; ++f)
            u(coord[static_cast<std::size_t>(f)]) = uf(f);
        u(in_x) = 1.0;
        LinearResponsePoint pt;
        pt.omega = w;
        pt.u_out = u(2L * setup.output);
        pt.gain = std::abs(pt.u_out);
        pt.a0_break = std::numeric_limits<double>::infinity();
        for (std::size_t c = 0; c < contacts.size(); ++c) {
            const Contact& q = contacts[c];
            const C dn =
                q.nx * (u(2 * q.i) - u(2 * q.j)) + q.ny * (u(2 * q.i + 1) - u(2 * q.j + 1));
            const double a = q.overlap / std::abs(dn);
            if (a < pt.a0_break) {
                pt.a0_break = a;
                pt.breaking_contact = static_cast<int>(c);
            }
        }
        for (const WallC& q : walls) {
            const double a = q.overlap / (2.0 * std::abs(u(2 * q.i + 1))); // ghost gap moves 2:1
            if (a < pt.a0_break) {
                pt.a0_break = a;
                pt.breaking_contact = -2;
            }
        }
        out.points.push_back(pt);
    }
    out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

} // namespace grains
