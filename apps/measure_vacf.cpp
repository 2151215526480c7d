#include <chrono>
#include <cmath>

#include "events.hpp"
#include "measure.hpp"
#include "vacf.hpp"

namespace grains {

nlohmann::json measure_vacf(const Scene& sc, const Snapshot& relaxed, const Spectrum& modes,
                            double dt, double k0_per_n, VacfData* data) {
    const auto t0 = std::chrono::steady_clock::now();
    const double k0 = k0_per_n * static_cast<double>(relaxed.size());
    Simulation sim(State::from_snapshot(relaxed), sc.law, dt, 1, scene_skin(sc));
    const std::vector<double> v =
        equipartition_velocities(modes.vectors, modes.lambda, modes.zero_tol, relaxed.mass, k0,
                                 static_cast<std::uint64_t>(sc.vacf.seed));
    for (std::size_t i = 0; i < relaxed.size(); ++i) {
        sim.state().vx[i] = v[2 * i];
        sim.state().vy[i] = v[2 * i + 1];
    }
    const double e0 = sim.compute_forces_and_totals().energy + sim.kinetic_energy();
    const long every = sc.vacf.sample_every;
    const long n_samples = static_cast<long>(sc.vacf.duration / (dt * every));
    std::vector<std::vector<double>> samples;
    samples.reserve(static_cast<std::size_t>(n_samples));
    std::size_t changes = 0;
    EventQueue q;
    q.schedule({0, EventKind::sample, every, [&](Simulation& s) {
                    std::vector<double> row(2 * s.state().size());
                    for (std::size_t i = 0; i < s.state().size(); ++i) {
                        row[2 * i] = s.state().vx[i];
                        row[2 * i + 1] = s.state().vy[i];
                    }
                    samples.push_back(std::move(row));
                }});
    q.schedule({n_samples * every, EventKind::stop, 0, nullptr});
    Watchers w;
    w.contact_every = every;
    w.on_contacts_changed = [&](Simulation&, std::size_t, std::size_t) { ++changes; };
    run_events(sim, q, w);
    const double e1 = sim.compute_forces_and_totals().energy + sim.kinetic_energy();
    const VacfSpectrum vs = vacf_spectrum(samples, dt * every, samples.size() / 2);
    nlohmann::json j;
    j["k0_per_n"] = k0_per_n;
    j["contact_changes"] = changes; // sampled contact-count changes during the run
    j["energy_drift_over_k0"] = std::abs(e1 - e0) / k0; // integration error of the run
    j["frequency_resolution"] = vs.omega.size() > 1 ? vs.omega[1] : 0.0;
    j["steps"] = sim.step_index();
    j["wall_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (data) {
        data->omega = vs.omega;
        data->d = vs.d;
    }
    return j;
}

} // namespace grains
