#include "protocols/inherent_structure.hpp"

#include <algorithm>
#include <cmath>

#include "body_state.hpp"

namespace grains {

InherentNkk inherent_nkk(const Simulation& sim, const Scene& sc, const Box& lattice_box,
                         const Mixture& m) {
    const Scene::Crystallize& c = sc.crystallize;
    double bm = 0.0, bd = -1.0;
    resolved_barostat(sim, bm, bd);
    RestartPoint p = restart_point_of(sim, m, 0.0, bm, bd);
    for (BodySpec& b : p.bodies)
        b.vx = b.vy = b.omega = 0.0;
    Scene quench = sc;
    quench.crystallize.damping = c.quench_damping;
    quench.crystallize.rotational_damping = c.quench_damping;
    Simulation q = start_trajectory(quench, lattice_box, p, true);
    const bool fixed = momentum_fixed(lattice_box);
    const long steps = static_cast<long>(std::ceil(c.quench_time / q.dt()));
    const long chunk = std::max(1L, std::min(c.sample_every, steps));
    InherentNkk r;
    for (long done = 0; done < steps && !r.at_rest; done += chunk) {
        q.advance(std::min(chunk, steps - done));
        r.temperature = kinetic_temperature(q.state(), fixed).temperature;
        r.at_rest = r.temperature < 1e-6 * c.start_temperature && pressure_settled(sc, q);
    }
    r.time = q.time();
    r.nkk = static_cast<long>(mixture_nkk(q.state(), m, sc.lattice.sigma).n_kk);
    return r;
}

} // namespace grains
