#include "body_state.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace grains {

State make_body_state(const Box& box, double eps, const std::vector<BodySpec>& bodies) {
    State st;
    st.box = box;
    st.eps = eps;
    RigidBodies& rb = st.bodies;
    auto add_site = [&](double x, double y, double d, double inv_mass, double vx, double vy) {
        st.xr.push_back(box.wrap_x(x));
        st.yr.push_back(box.wrap_y(y));
        st.ux.push_back(0.0);
        st.uy.push_back(0.0);
        st.vx.push_back(vx);
        st.vy.push_back(vy);
        st.fx.push_back(0.0);
        st.fy.push_back(0.0);
        st.inv_mass.push_back(inv_mass);
        st.diameter.push_back(d);
    };
    std::uint32_t id = 0;
    for (std::size_t i = 0; i < bodies.size(); ++i, ++id) {
        const BodySpec& b = bodies[i];
        validate(b.geometry);
        if (!(std::isfinite(b.mass) && b.mass > 0.0))
            throw std::invalid_argument("body " + std::to_string(i) + ": mass must be > 0");
        const double inertia =
            b.inertia > 0.0 ? b.inertia : default_moment_of_inertia(b.mass, b.geometry.sigma);
        if (!std::isfinite(inertia))
            throw std::invalid_argument("body " + std::to_string(i) + ": inertia not finite");
        const auto core = static_cast<std::uint32_t>(st.xr.size());
        add_site(b.x, b.y, b.geometry.sigma, 1.0 / b.mass, b.vx, b.vy);
        rb.body_of.push_back(id);
        rb.ox.push_back(0.0);
        rb.oy.push_back(0.0);
        if (b.geometry.n_knobs == 0)
            continue;
        rb.first.push_back(core);
        rb.count.push_back(static_cast<std::uint32_t>(b.geometry.n_sites()));
        rb.theta.push_back(b.theta);
        rb.cos_theta.push_back(std::cos(b.theta));
        rb.sin_theta.push_back(std::sin(b.theta));
        rb.omega.push_back(b.omega);
        rb.inertia.push_back(inertia);
        const double r = b.geometry.offset_length(), dk = b.geometry.knob_diameter();
        const double c = std::cos(b.theta), s = std::sin(b.theta);
        for (int k = 0; k < b.geometry.n_knobs; ++k) {
            const double a = 2.0 * std::numbers::pi * k / b.geometry.n_knobs;
            const double ox = r * std::cos(a), oy = r * std::sin(a);
            const double rx = c * ox - s * oy, ry = s * ox + c * oy;
            add_site(b.x + rx, b.y + ry, dk, std::numeric_limits<double>::infinity(),
                     b.vx - b.omega * ry, b.vy + b.omega * rx);
            rb.body_of.push_back(id);
            rb.ox.push_back(ox);
            rb.oy.push_back(oy);
        }
    }
    rb.fx.assign(rb.size(), 0.0);
    rb.fy.assign(rb.size(), 0.0);
    rb.torque.assign(rb.size(), 0.0);
    if (rb.empty()) { // plain disks only: no body layer at all
        rb.body_of.clear();
        rb.ox.clear();
        rb.oy.clear();
    }
    return st;
}

void place_body_sites(State& st, std::size_t b) {
    RigidBodies& rb = st.bodies;
    const Box& box = st.box;
    const std::size_t i0 = rb.first[b], end = i0 + rb.count[b];
    const double c = std::cos(rb.theta[b]), s = std::sin(rb.theta[b]), w = rb.omega[b];
    // The only place the angle's cosine and sine are taken: forces and virials reuse them.
    rb.cos_theta[b] = c;
    rb.sin_theta[b] = s;
    for (std::size_t k = i0 + 1; k < end; ++k) {
        const double rx = c * rb.ox[k] - s * rb.oy[k], ry = s * rb.ox[k] + c * rb.oy[k];
        // Reference and displacement differences apart: the move is small, the image exact.
        double dx = (st.xr[i0] - st.xr[k]) + (st.ux[i0] - st.ux[k]) + rx;
        double dy = (st.yr[i0] - st.yr[k]) + (st.uy[i0] - st.uy[k]) + ry;
        if (box.periodic_x)
            dx -= box.Lx * std::nearbyint(dx / box.Lx);
        if (box.periodic_y)
            dy -= box.Ly * std::nearbyint(dy / box.Ly);
        st.ux[k] += dx;
        st.uy[k] += dy;
        st.vx[k] = st.vx[i0] - w * ry;
        st.vy[k] = st.vy[i0] + w * rx;
    }
}

void set_site_velocities(State& st, std::size_t b) {
    RigidBodies& rb = st.bodies;
    const std::size_t i0 = rb.first[b], end = i0 + rb.count[b];
    const double c = rb.cos_theta[b], s = rb.sin_theta[b], w = rb.omega[b];
    for (std::size_t k = i0 + 1; k < end; ++k) {
        const double rx = c * rb.ox[k] - s * rb.oy[k], ry = s * rb.ox[k] + c * rb.oy[k];
        st.vx[k] = st.vx[i0] - w * ry;
        st.vy[k] = st.vy[i0] + w * rx;
    }
}

void place_sites(State& st) {
    for (std::size_t b = 0; b < st.bodies.size(); ++b)
        place_body_sites(st, b);
}

void sum_body_force(State& st, std::size_t b) {
    RigidBodies& rb = st.bodies;
    const std::size_t i0 = rb.first[b], end = i0 + rb.count[b];
    const double c = rb.cos_theta[b], s = rb.sin_theta[b];
    double fx = st.fx[i0], fy = st.fy[i0], t = 0.0;
    for (std::size_t k = i0 + 1; k < end; ++k) {
        const double rx = c * rb.ox[k] - s * rb.oy[k], ry = s * rb.ox[k] + c * rb.oy[k];
        fx += st.fx[k];
        fy += st.fy[k];
        t += rx * st.fy[k] - ry * st.fx[k];
    }
    rb.fx[b] = fx;
    rb.fy[b] = fy;
    rb.torque[b] = t;
}

void sum_body_forces(State& st) {
    for (std::size_t b = 0; b < st.bodies.size(); ++b)
        sum_body_force(st, b);
}

namespace {

template <class Law> void add_molecular_virial_of(const State& st, const Law& law, ForceTotals& t) {
    // f . (R_A - R_B) = f . (r_a - r_b) - f . (o_a - o_b): summed over pairs, the correction is
    // -sum_sites o . f_pair. A wall's F d_A = F d_a - o_y F_y likewise. Cores have o = 0.
    const RigidBodies& rb = st.bodies;
    for (std::size_t b = 0; b < rb.size(); ++b) {
        const std::size_t i0 = rb.first[b], end = i0 + rb.count[b];
        const double c = rb.cos_theta[b], s = rb.sin_theta[b];
        for (std::size_t k = i0 + 1; k < end; ++k) {
            const double rx = c * rb.ox[k] - s * rb.oy[k], ry = s * rb.ox[k] + c * rb.oy[k];
            double fw = 0.0;
            for_each_wall_contact(
                st.box, st.yr[k] + st.uy[k], st.diameter[k],
                [&](const WallContact& w) { fw += wall_ghost_force(law, w, st.diameter[k]); });
            t.virial_pairs -= rx * st.fx[k] + ry * (st.fy[k] - fw);
            t.virial_walls -= ry * fw;
        }
    }
}

} // namespace

void add_molecular_virial(const State& st, const PairLaw& law, ForceTotals& t) {
    law.visit([&](const auto& l) { add_molecular_virial_of(st, l, t); });
}

double kinetic_energy(const State& st) {
    double k = 0.0;
    for (std::size_t i = 0; i < st.size(); ++i)
        k += 0.5 * (st.vx[i] * st.vx[i] + st.vy[i] * st.vy[i]) / st.inv_mass[i];
    const RigidBodies& rb = st.bodies; // knob sites are massless: 1/inv_mass = 0 above
    for (std::size_t b = 0; b < rb.size(); ++b)
        k += 0.5 * rb.inertia[b] * rb.omega[b] * rb.omega[b];
    return k;
}

double virial_pressure(const State& st, const ForceTotals& t, bool include_walls) {
    const double vir = t.virial_pairs + (include_walls ? t.virial_walls : 0.0);
    return vir / (2.0 * st.box.area());
}

double body_mv2(const State& st) {
    double mv2 = 0.0;
    for (std::size_t i = 0; i < st.size(); ++i)
        mv2 += (st.vx[i] * st.vx[i] + st.vy[i] * st.vy[i]) / st.inv_mass[i];
    return mv2;
}

double pressure_with_kinetic(const State& st, const ForceTotals& t, bool include_walls) {
    return virial_pressure(st, t, include_walls) + body_mv2(st) / (2.0 * st.box.area());
}

KineticTemperature kinetic_temperature(const State& st, bool momentum_fixed) {
    KineticTemperature k;
    for (std::size_t i = 0; i < st.size(); ++i) // knob sites are massless: they add zero
        if (std::isfinite(st.inv_mass[i]))
            k.translational += 0.5 * (st.vx[i] * st.vx[i] + st.vy[i] * st.vy[i]) / st.inv_mass[i];
    const RigidBodies& rb = st.bodies;
    for (std::size_t b = 0; b < rb.size(); ++b)
        k.rotational += 0.5 * rb.inertia[b] * rb.omega[b] * rb.omega[b];
    k.bodies = st.size() - (rb.sites() - rb.size());
    k.dof_translational = 2 * static_cast<long>(k.bodies) - (momentum_fixed ? 2 : 0);
    k.dof_rotational = static_cast<long>(rb.size());
    const long dof = k.dof_translational + k.dof_rotational;
    k.temperature = dof > 0 ? 2.0 * (k.translational + k.rotational) / dof : 0.0;
    return k;
}

void remove_total_momentum(State& st) {
    double m = 0.0, px = 0.0, py = 0.0;
    for (std::size_t i = 0; i < st.size(); ++i)
        if (std::isfinite(st.inv_mass[i])) {
            m += 1.0 / st.inv_mass[i];
            px += st.vx[i] / st.inv_mass[i];
            py += st.vy[i] / st.inv_mass[i];
        }
    for (std::size_t i = 0; i < st.size(); ++i)
        if (std::isfinite(st.inv_mass[i])) {
            st.vx[i] -= px / m;
            st.vy[i] -= py / m;
        }
    for (std::size_t b = 0; b < st.bodies.size(); ++b)
        set_site_velocities(st, b);
}

} // namespace grains
