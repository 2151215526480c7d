#include "barostat.hpp"

#include <algorithm>
#include <cmath>

#include "body_state.hpp"

namespace grains {

double body_mv2(const State& st) {
    double mv2 = 0.0;
    for (std::size_t i = 0; i < st.size(); ++i)
        mv2 += (st.vx[i] * st.vx[i] + st.vy[i] * st.vy[i]) / st.inv_mass[i];
    return mv2;
}

BarostatDefaults barostat_defaults(const State& st, const LinearSpring& law, const ForceTotals& t,
                                   double target_pressure) {
    BarostatDefaults d;
    const double a = st.box.area();
    double m = 0.0;
    for (double im : st.inv_mass)
        if (std::isfinite(im))
            m += 1.0 / im;
    const double k_springs = static_cast<double>(t.pair_contacts) * law.eps / (4.0 * a);
    d.bulk_modulus = std::max(k_springs + body_mv2(st) / (2.0 * a), target_pressure);
    d.mass = m / a;
    d.damping = 2.0 * std::sqrt(d.bulk_modulus * d.mass / a);
    return d;
}

void scale_body_velocities(State& st, double f) {
    for (std::size_t i = 0; i < st.size(); ++i)
        if (std::isfinite(st.inv_mass[i])) {
            st.vx[i] *= f;
            st.vy[i] *= f;
        }
    for (std::size_t b = 0; b < st.bodies.size(); ++b)
        set_site_velocities(st, b);
}

void scale_box_and_positions(State& st, double s) {
    st.box.Lx *= s;
    st.box.Ly *= s;
    const double g = s - 1.0;
    for (std::size_t i = 0; i < st.size(); ++i)
        if (std::isfinite(st.inv_mass[i])) {
            st.ux[i] += g * (st.xr[i] + st.ux[i]);
            st.uy[i] += g * (st.yr[i] + st.uy[i]);
        }
    place_sites(st);
}

} // namespace grains
