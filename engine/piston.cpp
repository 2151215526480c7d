#include "piston.hpp"

#include <cmath>

#include "barostat.hpp"
#include "model/walls.hpp"

namespace grains {

PistonDefaults piston_defaults(const State& st, const PairLaw& law, const ForceTotals& t,
                               double target_pressure) {
    const BarostatDefaults b = barostat_defaults(st, law, t, target_pressure);
    PistonDefaults d;
    d.stiffness = b.bulk_modulus * st.box.Lx / st.box.Ly;
    d.mass = b.mass * st.box.area(); // b.mass is M / A
    d.damping = 2.0 * std::sqrt(d.stiffness * d.mass);
    return d;
}

namespace {

template <class Law> double top_wall_force_of(const State& st, const Law& law) {
    const Box& box = st.box;
    double f = 0.0;
    for (std::size_t i = 0; i < st.size(); ++i) {
        const double y = st.yr[i] + st.uy[i], sigma = st.diameter[i];
        if (2.0 * (box.Ly - y) >= sigma)
            continue; // the common case: far from the top wall
        for_each_wall_contact(box, y, sigma, [&](const WallContact& w) {
            if (w.normal < 0.0)
                f -= wall_ghost_force(law, w, sigma); // minus the wall's force on the site
        });
    }
    return f;
}

} // namespace

double top_wall_force(const State& st, const PairLaw& law) {
    return law.visit([&](const auto& l) { return top_wall_force_of(st, l); });
}

} // namespace grains
