#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "body_state.hpp"
#include "events.hpp"
#include "io/part_checkpoint.hpp"
#include "io/scene_description.hpp"
#include "measurements/measure.hpp"
#include "measurements/measurements.hpp"
#include "parallel/parallel_jobs.hpp"
#include "parallel/partition.hpp"
#include "parallel/run_timing.hpp"
#include "protocols/progress_shown.hpp"
#include "vacf.hpp"

namespace grains {

nlohmann::json measure_vacf(const Scene& sc, const Snapshot& relaxed, const Spectrum& modes,
                            double dt, double k0_per_n, VacfData* data) {
    const auto t0 = std::chrono::steady_clock::now();
    const double k0 = k0_per_n * static_cast<double>(relaxed.size());
    Simulation sim(State::from_snapshot(relaxed), sc.law, dt, 1, scene_skin(sc), command_ledger());
    const std::vector<double> v =
        equipartition_velocities(modes.vectors, modes.lambda, modes.zero_tol, relaxed.mass, k0,
                                 static_cast<std::uint64_t>(sc.vacf.seed));
    for (std::size_t i = 0; i < relaxed.size(); ++i) {
        sim.state().vx[i] = v[2 * i];
        sim.state().vy[i] = v[2 * i + 1];
    }
    const double e0 = sim.compute_forces_and_totals().energy + kinetic_energy(sim.state());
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
    const double e1 = sim.compute_forces_and_totals().energy + kinetic_energy(sim.state());
    const VacfSpectrum vs = [&] {
        PhaseTimer timer(AppPhase::analysis);
        return vacf_spectrum(samples, dt * every, samples.size() / 2);
    }();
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

namespace {

// D(omega) of the relaxed packing for every vacf.k0_per_n, the energies in parallel.
MeasureResult run_vacf(const MeasureInput& in) {
    const Scene& sc = in.scene;
    const auto t0 = std::chrono::steady_clock::now();
    PreparedScene p = prepare_scene(sc, 1);
    MeasureResult r;
    nlohmann::json& summary = r.summary;
    summary = describe(sc, p);
    const Snapshot relaxed = p.sim->state().snapshot();
    announce_dense_spectrum(relaxed.size(), true);
    const Spectrum modes = [&] {
        PhaseTimer timer(AppPhase::analysis);
        return dense_spectrum(relaxed, sc.law, true);
    }();
    // Constant-energy MD: the time step from the stability estimate only (no drive).
    const double dt =
        sc.dynamics.dt > 0.0 ? sc.dynamics.dt : sc.dynamics.dt_safety * p.time_step.dt_limit;
    const std::vector<double>& ks = sc.vacf.k0_per_n;
    std::vector<VacfData> data(ks.size());
    // Each K0 is kept as it finishes (vacf_checkpoint.json in --out); --resume runs the rest.
    KeptParts kept(in.checkpoint_dir, in.resume, "vacf_checkpoint.json", "point",
                   part_fingerprint(sc, {{"vacf", 1}}), ks.size());
    kept.say_resumed("vacf");
    kept.arm("vacf",
             KeptParts::listed(
                 {{"version", GRAINS_VERSION}, {"checkpoint", "vacf_checkpoint.json"}}, "points",
                 [](std::size_t, const nlohmann::json& r) { return r["point"]; }));
    const std::vector<JobResult> jobs = run_parallel_jobs(
        ks.size(), in.threads, "vacf",
        [&](std::size_t i) {
            if (const nlohmann::json* done = kept.finished(i)) {
                data[i].omega = (*done)["omega"].get<std::vector<double>>();
                data[i].d = (*done)["d"].get<std::vector<double>>();
                return (*done)["point"];
            }
            nlohmann::json r = measure_vacf(sc, relaxed, modes, dt, ks[i], &data[i]);
            kept.save(i, {{"point", r}, {"omega", data[i].omega}, {"d", data[i].d}});
            if (in.progress && partition::is_root() && progress_shown())
                std::fprintf(stderr, "vacf: point %zu of %zu finished: k0_per_n = %g\n", i + 1,
                             ks.size(), ks[i]);
            return r;
        },
        in.progress);
    kept.disarm();
    rethrow_first_error(jobs);
    if (partition::is_root())
        kept.keep_files();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double wmax = modes.omega.back();
    CsvTable t{"vacf.csv", "k0_per_n,omega,D", {}};
    double onset = 0.0;
    nlohmann::json res = nlohmann::json::array();
    for (std::size_t i = 0; i < ks.size(); ++i) {
        for (std::size_t l = 0; l < data[i].omega.size(); ++l)
            if (data[i].omega[l] <= 1.5 * wmax)
                t.rows.push_back({ks[i], data[i].omega[l], data[i].d[l]});
        if (jobs[i].value["contact_changes"].get<std::size_t>() > 0 &&
            (onset == 0.0 || ks[i] < onset))
            onset = ks[i];
        res.push_back(jobs[i].value);
    }
    summary["points"] = res;
    summary["onset_k0_per_n"] = onset;
    summary["omega_max"] = wmax;
    summary["omega_plot_max"] = 1.2 * wmax;
    summary["eigenfrequencies"] = modes.omega;
    summary["wall_seconds"] = wall;
    summary["dt"] = dt;
    r.tables.push_back(std::move(t));
    return r;
}

void report_vacf(const MeasureInput&, const MeasureResult& r) {
    const nlohmann::json& s = r.summary;
    print_packing(s);
    std::printf("%-12s %-16s %-14s %-12s %s\n", "K0/N", "contact changes", "|dE|/K0", "resolution",
                "wall s");
    for (const nlohmann::json& p : s["points"])
        std::printf("%-12.3g %-16zu %-14.3g %-12.4g %.2f\n", p["k0_per_n"].get<double>(),
                    p["contact_changes"].get<std::size_t>(),
                    p["energy_drift_over_k0"].get<double>(),
                    p["frequency_resolution"].get<double>(), p["wall_seconds"].get<double>());
    const double onset = s["onset_k0_per_n"], wall = s["wall_seconds"];
    if (onset > 0.0)
        std::printf("vacf: %zu energies in %.2f s; contacts start to change at K0/N = %.3g\n",
                    s["points"].size(), wall, onset);
    else
        std::printf("vacf: %zu energies in %.2f s; no contact changed in range\n",
                    s["points"].size(), wall);
}

} // namespace

MeasurementEntry vacf_measurement() {
    MeasurementEntry m;
    m.name = "vacf";
    m.help = "velocity-autocorrelation spectra D(omega) vs K0/N";
    m.check = Measurement::vacf;
    m.run = run_vacf;
    m.report = report_vacf;
    m.plot = "vacf";
    m.keeps_parts = true;
    // Undriven: of the drive only its presence and frequency (the time step's steps per period).
    m.reads = device_keys();
    m.reads.insert(m.reads.end(),
                   {"drive.enabled", "drive.omega", "vacf.", "knobs.n", "knobs.count"});
    // The onset of contact changes against one parameter.
    SweepTable& s = m.sweep;
    s.columns = {{"pressure", json_number("pressure"), "pressure", "%-12.6g"},
                 {"omega_max", json_number("omega_max"), "omega_max", "%-10.5g"},
                 {"onset_k0_per_n", json_number("onset_k0_per_n"), "onset K0/N", "%-12.3g"},
                 {"wall_seconds", json_number("wall_seconds"), "wall s", "%.2f"}};
    s.network = true;
    s.point = [](const MeasureInput& in) {
        nlohmann::json j = run_vacf(in).summary;
        for (const char* k : {"scene", "eigenfrequencies"})
            j.erase(k);
        return j;
    };
    s.summary_fields = [](const Scene& base) {
        return nlohmann::json{{"scene_source", base.source}};
    };
    return m;
}

} // namespace grains
