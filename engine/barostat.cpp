#include "barostat.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "body_state.hpp"
#include "model/contacts.hpp"
#include "time_step.hpp"

namespace grains {

namespace {

// Sum over pair contacts of the law's k s^2 (its contact modulus): the count times eps for a
// law whose every contact has the same one, else summed over the contacts between bodies.
template <class Law>
double contact_modulus_sum(const State& st, const Law& law, const ForceTotals& t) {
    if constexpr (Law::uniform_contact_modulus) {
        return static_cast<double>(t.pair_contacts) * law.eps;
    } else {
        const std::vector<std::size_t> owner = stability_rows(st).owner;
        double sum = 0.0;
        for_each_pair_contact(st.snapshot(), [&](const PairContact& c) {
            if (owner[c.i] != owner[c.j])
                sum += law.contact_modulus(c.r, c.s);
        });
        return sum;
    }
}

template <class Law>
DiagonalStress diagonal_stress_of(const State& st, const VerletList& list, const Law& law) {
    const Box& box = st.box;
    double wxx = 0.0, wyy = 0.0; // each pair seen from both sides: halved below
    for (std::size_t i = 0; i < st.size(); ++i)
        for (std::uint32_t k = 0; k < list.count(i); ++k) {
            const std::size_t j = list.neighbour(i, k);
            // Reference and displacement differences apart, as the force kernel takes them.
            const double dx = box.image_dx((st.xr[i] - st.xr[j]) + (st.ux[i] - st.ux[j]));
            const double dy = box.image_dy((st.yr[i] - st.yr[j]) + (st.uy[i] - st.uy[j]));
            const double s = 0.5 * (st.diameter[i] + st.diameter[j]), r2 = dx * dx + dy * dy;
            if (!(r2 < s * s) || r2 == 0.0)
                continue;
            const double f = law.force_divr(std::sqrt(r2), s);
            wxx += f * dx * dx;
            wyy += f * dy * dy;
        }
    DiagonalStress p{0.5 * wxx, 0.5 * wyy};
    // Molecular virial: f . (R_A - R_B) = f . (r_a - r_b) - f . (o_a - o_b), per component.
    const RigidBodies& rb = st.bodies;
    for (std::size_t b = 0; b < rb.size(); ++b) {
        const double c = rb.cos_theta[b], sn = rb.sin_theta[b];
        for (std::size_t k = rb.first[b] + 1; k < rb.first[b] + rb.count[b]; ++k) {
            p.xx -= (c * rb.ox[k] - sn * rb.oy[k]) * st.fx[k];
            p.yy -= (sn * rb.ox[k] + c * rb.oy[k]) * st.fy[k];
        }
    }
    for (std::size_t i = 0; i < st.size(); ++i)
        if (std::isfinite(st.inv_mass[i])) {
            p.xx += st.vx[i] * st.vx[i] / st.inv_mass[i];
            p.yy += st.vy[i] * st.vy[i] / st.inv_mass[i];
        }
    p.xx /= box.area();
    p.yy /= box.area();
    return p;
}

} // namespace

BarostatDefaults barostat_defaults(const State& st, const PairLaw& law, const ForceTotals& t,
                                   double target_pressure) {
    BarostatDefaults d;
    const double a = st.box.area();
    double m = 0.0;
    for (double im : st.inv_mass)
        if (std::isfinite(im))
            m += 1.0 / im;
    const double k_springs =
        law.visit([&](const auto& l) { return contact_modulus_sum(st, l, t); }) / (4.0 * a);
    d.bulk_modulus = std::max(k_springs + body_mv2(st) / (2.0 * a), target_pressure);
    d.mass = m / a;
    d.damping = 2.0 * std::sqrt(d.bulk_modulus * d.mass / a);
    return d;
}

DiagonalStress diagonal_stress(const State& st, const VerletList& list, const PairLaw& law) {
    return law.visit([&](const auto& l) { return diagonal_stress_of(st, list, l); });
}

void check_pressure_body(const char* what, double omega, double rate, double dt) {
    if (!(omega * dt <= 0.5) || !(rate * dt <= 2.0)) {
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "%s: its mass and damping give omega dt = %.3g and (damping / mass) dt = "
                      "%.3g at the time step %.4g; they must stay at most 0.5 and 2 (a heavier "
                      "or less damped piston)",
                      what, omega * dt, rate * dt, dt);
        throw std::invalid_argument(buf);
    }
}

void scale_body_velocities(State& st, double f) {
    scale_body_velocities(st, f, f);
}

void scale_body_velocities(State& st, double fx, double fy) {
    for (std::size_t i = 0; i < st.size(); ++i)
        if (std::isfinite(st.inv_mass[i])) {
            st.vx[i] *= fx;
            st.vy[i] *= fy;
        }
    for (std::size_t b = 0; b < st.bodies.size(); ++b)
        set_site_velocities(st, b);
}

void scale_box_and_positions(State& st, double s) {
    scale_box_and_positions(st, s, s);
}

void scale_box_and_positions(State& st, double sx, double sy) {
    st.box.Lx *= sx;
    st.box.Ly *= sy;
    const double gx = sx - 1.0, gy = sy - 1.0;
    for (std::size_t i = 0; i < st.size(); ++i)
        if (std::isfinite(st.inv_mass[i])) {
            st.ux[i] += gx * (st.xr[i] + st.ux[i]);
            st.uy[i] += gy * (st.yr[i] + st.uy[i]);
        }
    place_sites(st);
}

} // namespace grains
