#include <chrono>
#include <cstdio>
#include <mutex>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "checks.hpp"
#include "commands.hpp"
#include "measure.hpp"
#include "output.hpp"

namespace grains {

int cmd_vacf(const CommonOptions& o) {
    return vacf_sweep(o, nlohmann::json::object());
}

int vacf_sweep(const CommonOptions& o, const nlohmann::json& extra) {
    check_output(o);
    const Scene sc = load_scene_or_builtin(o);
    check_measurement(sc, Measurement::vacf);
    const auto t0 = std::chrono::steady_clock::now();
    PreparedScene p = prepare_scene(sc, 1);
    nlohmann::json summary = describe(sc, p);
    print_packing(summary);
    const Snapshot relaxed = p.sim->state().snapshot();
    announce_dense_spectrum(relaxed.size());
    const Spectrum modes = dense_spectrum(relaxed, sc.law, true);
    // Constant-energy MD: the time step from the stability estimate only (no drive).
    const double dt =
        sc.dynamics.dt > 0.0 ? sc.dynamics.dt : sc.dynamics.dt_safety * p.time_step.dt_limit;
    const std::vector<double>& ks = sc.vacf.k0_per_n;
    std::vector<nlohmann::json> res(ks.size());
    std::vector<VacfData> data(ks.size());
    Progress bar("vacf", static_cast<double>(ks.size()));
    std::mutex m;
    std::size_t done = 0;
    tbb::task_arena arena(o.threads);
    arena.execute([&] {
        tbb::parallel_for(std::size_t(0), ks.size(), [&](std::size_t i) {
            res[i] = measure_vacf(sc, relaxed, modes, dt, ks[i], &data[i]);
            std::lock_guard<std::mutex> lk(m);
            bar.update(static_cast<double>(++done));
        });
    });
    bar.finish();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double wmax = modes.omega.back();
    std::vector<std::vector<double>> rows;
    double onset = 0.0;
    std::printf("%-12s %-16s %-14s %-12s %s\n", "K0/N", "contact changes", "|dE|/K0", "resolution",
                "wall s");
    for (std::size_t i = 0; i < ks.size(); ++i) {
        for (std::size_t l = 0; l < data[i].omega.size(); ++l)
            if (data[i].omega[l] <= 1.5 * wmax)
                rows.push_back({ks[i], data[i].omega[l], data[i].d[l]});
        const std::size_t ch = res[i]["contact_changes"].get<std::size_t>();
        if (ch > 0 && (onset == 0.0 || ks[i] < onset))
            onset = ks[i];
        std::printf("%-12.3g %-16zu %-14.3g %-12.4g %.2f\n", ks[i], ch,
                    res[i]["energy_drift_over_k0"].get<double>(),
                    res[i]["frequency_resolution"].get<double>(),
                    res[i]["wall_seconds"].get<double>());
    }
    if (onset > 0.0)
        std::printf("vacf: %zu energies in %.2f s; contacts start to change at K0/N = %.3g\n",
                    ks.size(), wall, onset);
    else
        std::printf("vacf: %zu energies in %.2f s; no contact changed in range\n", ks.size(), wall);
    summary["points"] = res;
    summary["onset_k0_per_n"] = onset;
    summary["omega_max"] = wmax;
    summary["omega_plot_max"] = 1.2 * wmax;
    summary["eigenfrequencies"] = modes.omega;
    summary["wall_seconds"] = wall;
    summary["dt"] = dt;
    summary.update(extra);
    require_finite(summary, "grains vacf");
    if (!o.out.empty()) {
        open_out_dir(o.out);
        write_csv(o.out + "/vacf.csv", "k0_per_n,omega,D", rows);
        write_json(o.out + "/summary.json", summary);
        plot("vacf", o.out);
    }
    return 0;
}

} // namespace grains
