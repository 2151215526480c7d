#include "protocols/cooling_run.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "protocols/knobbed_mixture.hpp"
#include "protocols/melt.hpp"

namespace grains {

PathSummary summarise_path(const std::vector<PathSample>& path) {
    double liquid = 0.0, edges = 0.0, psi6 = 0.0;
    long n = 0;
    for (const PathSample& s : path) {
        if (s.phase == 0) {
            liquid += s.nkk_over_n;
            edges += static_cast<double>(s.edges);
            psi6 += s.psi6;
            ++n;
        }
    }
    const PathSample& last = path.back();
    PathSummary r;
    r.start_temperature = path.front().temperature;
    r.liquid_samples = n;
    r.liquid_nkk_over_n = n > 0 ? liquid / static_cast<double>(n) : 0.0;
    r.liquid_mean_edges = n > 0 ? edges / static_cast<double>(n) : 0.0;
    r.liquid_psi6 = n > 0 ? psi6 / static_cast<double>(n) : 0.0;
    r.final_psi6 = last.psi6;
    r.final_nkk_over_n = last.nkk_over_n;
    r.final_nkk = last.nkk;
    r.final_temperature = last.temperature;
    r.final_area = last.area;
    return r;
}

CrystallizeRun run_cooling_ic(const Scene& sc, const Snapshot& lattice, std::size_t ic,
                              const SampleObserver& observe) {
    const Scene::Crystallize& c = sc.crystallize;
    const double sigma = sc.lattice.sigma;
    const Mixture m = make_mixture(sc, lattice, ic, 0);
    const RestartPoint start = start_point(
        sc, lattice.box, m, crystallize_dt(sc, make_body_state(lattice.box, sc.law.eps, m.bodies)));
    Simulation sim = start_trajectory(sc, lattice.box, start, false);
    const double dt = start.dt;
    CrystallizeRun r;
    r.ic = ic;
    r.dt = dt;
    std::vector<PathSample>& path = r.path;
    // The first sample is the random placement itself, so a zero melt time still has a liquid.
    r.melt = melt(sim, sc, m, ic, 0, path, true, observe);
    start_cooling(sim, sc);
    const double t_melt = sim.time();
    std::string stopped_by = "budget";
    // Per N_kk seen while cooling, the coldest configuration with it (Knobs_config draws some).
    std::map<long, MixtureSnapshot> by_nkk;
    while (sim.time() - t_melt < c.max_time * (1.0 - 1e-12)) {
        const long left = static_cast<long>(std::ceil((c.max_time - (sim.time() - t_melt)) / dt));
        sim.advance(std::max(1L, std::min(c.sample_every, left)));
        const PathSample s = sample_of(sim, m, sigma, sim.time(), 1, 0);
        path.push_back(s);
        if (observe)
            observe(sim, s);
        if (!c.snapshot_nkk.empty())
            by_nkk[s.nkk] = snapshot_of(sim, m, sc, ic, sim.time());
        if (s.temperature < c.stop_temperature && pressure_settled(sc, sim)) {
            stopped_by = c.constant_pressure ? "temperature and pressure" : "temperature";
            break;
        }
    }
    for (auto& [nkk, snap] : by_nkk)
        r.snapshots.push_back(std::move(snap));
    r.steps = sim.step_index();
    r.cooling_time = sim.time() - t_melt;
    r.stopped_by = stopped_by;
    resolved_barostat(sim, r.baro_mass, r.baro_damping);
    r.has_barostat = c.constant_pressure;
    return r;
}

} // namespace grains
