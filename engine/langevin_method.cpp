#include "langevin_method.hpp"

#include <cmath>
#include <stdexcept>

#include "body_state.hpp"
#include "max_displacement.hpp"
#include "random_stream.hpp"

namespace grains {

namespace {
constexpr std::uint64_t kLangevinPurpose = 0x4c414e47;     // "LANG": apart from other streams
constexpr std::uint64_t kLangevinBodyPurpose = 0x4c414e42; // "LANB": a body's three kicks

double largest(const std::vector<double>& v) {
    double m = 0.0;
    for (double x : v)
        m = x > m ? x : m;
    return m;
}
} // namespace

void LangevinMethod::attach(const MethodSetup& s) {
    if (!std::isfinite(t_.rotational_friction) || t_.rotational_friction == 0.0)
        throw std::invalid_argument("Langevin rotational friction must be > 0 and finite (< 0: "
                                    "gamma I / M per body)");
    if (!s.st.bodies.empty() && s.rotational_damping > 0.0)
        throw std::invalid_argument("the Langevin friction replaces the rotational damping on the "
                                    "rigid bodies: set it to 0");
    if (!(t_.temperature >= 0.0) || !std::isfinite(t_.temperature))
        throw std::invalid_argument("Langevin temperature must be >= 0 and finite");
    if (!(t_.friction > 0.0) || !std::isfinite(t_.friction))
        throw std::invalid_argument("Langevin friction must be > 0 and finite");
    if (s.damping > 0.0)
        throw std::invalid_argument("the Langevin friction replaces the damping b on its grains: "
                                    "set the damping to 0");
    for (const IntegrationMethod* m : s.others)
        if (m->replaces_verlet())
            throw std::invalid_argument(std::string("the Langevin thermostat and ") + m->name() +
                                        " would move the same grains");
}

void LangevinMethod::begin_run(State& st, ForceField&, const Exec& ex, double dt) {
    const std::size_t n = st.size();
    c_.resize(n);
    noise_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double c = std::exp(-t_.friction * dt * st.inv_mass[i]);
        c_[i] = c;
        noise_[i] = std::sqrt((1.0 - c * c) * t_.temperature * st.inv_mass[i]);
    }
    const RigidBodies& rb = st.bodies;
    spin_c_.resize(rb.size());
    spin_noise_.resize(rb.size());
    for (std::size_t b = 0; b < rb.size(); ++b) {
        const double gamma_rot = t_.rotational_friction > 0.0
                                     ? t_.rotational_friction
                                     : t_.friction * rb.inertia[b] * st.inv_mass[rb.first[b]];
        const double c = std::exp(-gamma_rot * dt / rb.inertia[b]);
        spin_c_[b] = c;
        spin_noise_[b] = std::sqrt((1.0 - c * c) * t_.temperature / rb.inertia[b]);
    }
    chunk_d2_.assign(ex.n_chunks(n), 0.0);
    body_d2_.assign(ex.n_chunks(rb.size()), 0.0);
}

double LangevinMethod::step_one(const Step& s) {
    State& st = s.st;
    const double hdt = s.hdt;
    const double* uxr = s.forces.ux_ref();
    const double* uyr = s.forces.uy_ref();
    const bool pending = s.pending;
    const auto index = static_cast<std::uint64_t>(s.index);
    s.ex.for_chunks(st.size(), [&](std::size_t cb, std::size_t ce, std::size_t c) {
        MaxDisplacement2 md;
        group_.for_ranges_in(cb, ce, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                const double ax = hdt * st.inv_mass[i] * st.fx[i];
                const double ay = hdt * st.inv_mass[i] * st.fy[i];
                double vx = st.vx[i], vy = st.vy[i];
                if (pending) { // the previous step's closing B
                    vx += ax;
                    vy += ay;
                }
                vx += ax; // B
                vy += ay;
                double x = st.ux[i] + hdt * vx, y = st.uy[i] + hdt * vy; // A
                RandomStream rng(StreamKey{t_.seed, t_.stream, index, i, kLangevinPurpose});
                vx = c_[i] * vx + noise_[i] * rng.normal(); // O
                vy = c_[i] * vy + noise_[i] * rng.normal();
                x += hdt * vx; // A
                y += hdt * vy;
                st.ux[i] = x;
                st.uy[i] = y;
                st.vx[i] = vx;
                st.vy[i] = vy;
                const double dx = x - uxr[i], dy = y - uyr[i];
                md.add(dx * dx + dy * dy);
            }
        });
        chunk_d2_[c] = md.value();
    });
    const double grains = largest(chunk_d2_);
    if (st.bodies.empty())
        return grains;
    const double bodies = step_bodies(s);
    return bodies > grains ? bodies : grains; // +inf from either stays
}

// B A O A on each body's (x, y, theta), its sites placed after the drift; bodies are
// independent, so chunks over bodies give the same result for any thread count.
double LangevinMethod::step_bodies(const Step& s) {
    State& st = s.st;
    RigidBodies& rb = st.bodies;
    const double hdt = s.hdt;
    const double* uxr = s.forces.ux_ref();
    const double* uyr = s.forces.uy_ref();
    const auto index = static_cast<std::uint64_t>(s.index);
    s.ex.for_chunks(rb.size(), [&](std::size_t cb, std::size_t ce, std::size_t c) {
        MaxDisplacement2 md;
        for (std::size_t b = cb; b < ce; ++b) {
            sum_body_force(st, b);
            const std::size_t i0 = rb.first[b], end = i0 + rb.count[b];
            const double ax = hdt * st.inv_mass[i0] * rb.fx[b];
            const double ay = hdt * st.inv_mass[i0] * rb.fy[b];
            const double aw = hdt * rb.torque[b] / rb.inertia[b];
            double vx = st.vx[i0], vy = st.vy[i0], w = rb.omega[b];
            if (s.pending) { // the previous step's closing B
                vx += ax;
                vy += ay;
                w += aw;
            }
            vx += ax; // B
            vy += ay;
            w += aw;
            st.ux[i0] += hdt * vx; // A
            st.uy[i0] += hdt * vy;
            rb.theta[b] += hdt * w;
            RandomStream rng(StreamKey{t_.seed, t_.stream, index, b, kLangevinBodyPurpose});
            vx = c_[i0] * vx + noise_[i0] * rng.normal(); // O
            vy = c_[i0] * vy + noise_[i0] * rng.normal();
            w = spin_c_[b] * w + spin_noise_[b] * rng.normal();
            st.ux[i0] += hdt * vx; // A
            st.uy[i0] += hdt * vy;
            rb.theta[b] += hdt * w;
            st.vx[i0] = vx;
            st.vy[i0] = vy;
            rb.omega[b] = w;
            place_body_sites(st, b);
            for (std::size_t k = i0; k < end; ++k) {
                const double dx = st.ux[k] - uxr[k], dy = st.uy[k] - uyr[k];
                md.add(dx * dx + dy * dy);
            }
        }
        body_d2_[c] = md.value();
    });
    return largest(body_d2_);
}

void LangevinMethod::kick_bodies(const Step& s) const {
    State& st = s.st;
    RigidBodies& rb = st.bodies;
    const double hdt = s.hdt;
    s.ex.for_chunks(rb.size(), [&](std::size_t cb, std::size_t ce, std::size_t) {
        for (std::size_t b = cb; b < ce; ++b) {
            sum_body_force(st, b);
            const std::size_t i0 = rb.first[b];
            st.vx[i0] += hdt * st.inv_mass[i0] * rb.fx[b];
            st.vy[i0] += hdt * st.inv_mass[i0] * rb.fy[b];
            rb.omega[b] += hdt * rb.torque[b] / rb.inertia[b];
            set_site_velocities(st, b);
        }
    });
}

void LangevinMethod::step_two(const Step& s) {
    State& st = s.st;
    const double hdt = s.hdt;
    s.ex.for_chunks(st.size(), [&](std::size_t cb, std::size_t ce, std::size_t) {
        group_.for_ranges_in(cb, ce, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                st.vx[i] += hdt * st.inv_mass[i] * st.fx[i];
                st.vy[i] += hdt * st.inv_mass[i] * st.fy[i];
            }
        });
    });
    if (!st.bodies.empty())
        kick_bodies(s);
}

} // namespace grains
