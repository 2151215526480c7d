#include "langevin_method.hpp"

#include <cmath>
#include <stdexcept>

#include "max_displacement.hpp"
#include "random_stream.hpp"

namespace grains {

namespace {
constexpr std::uint64_t kLangevinPurpose = 0x4c414e47; // "LANG": apart from other streams
} // namespace

void LangevinMethod::attach(const MethodSetup& s) {
    if (!s.st.bodies.empty())
        throw std::invalid_argument("the Langevin thermostat moves plain grains only: this scene "
                                    "has rigid bodies (use the Bussi thermostat)");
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
    chunk_d2_.assign(ex.n_chunks(n), 0.0);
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
    double m = 0.0;
    for (double v : chunk_d2_)
        m = v > m ? v : m;
    return m;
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
}

} // namespace grains
