#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "checks.hpp"
#include "commands.hpp"
#include "dft.hpp"
#include "measure.hpp"
#include "output.hpp"

namespace grains {

void print_gain_row(const char* label, const nlohmann::json& g) {
    std::printf("%-5s p = %-9.4g G = %-12.5g +- %-10.2g |u1| = %-11.4g |u3| = %-11.4g %7.2f s  "
                "(linear response %.5g, A0* = %.3g%s)\n",
                label, g["pressure"].get<double>(), g["gain"].get<double>(),
                g["error_estimate"].get<double>(), g["F1_amplitude"].get<double>(),
                g["F3_amplitude"].get<double>(), g["wall_seconds"].get<double>(),
                g["gain_linear"].get<double>(), g["a0_break_linear"].get<double>(),
                g.value("contacts_changed", false)
                    ? "; contacts changed: time-step error not bounded"
                    : "");
}

int cmd_gain(const CommonOptions& o, const std::string& method) {
    check_output(o);
    const SceneText t = read_scene_text(o);
    std::vector<std::string> sets = o.sets;
    if (!method.empty())
        sets.push_back("gain.method=" + method);
    std::vector<Scene> scenes{parse_scene(t.text, t.source, sets)};
    const Scene on = scenes.front(); // a copy: scenes grows below
    check_measurement(on, Measurement::gain);
    if (on.gain.p_off > 0.0) {
        std::ostringstream s;
        s.precision(17);
        s << "pressure.target=" << on.gain.p_off;
        std::vector<std::string> off = sets;
        off.push_back(s.str());
        scenes.push_back(parse_scene(t.text, t.source, off));
        check_measurement(scenes.back(), Measurement::gain);
    }
    std::vector<nlohmann::json> res(scenes.size());
    std::vector<GainData> data(scenes.size());
    const auto t0 = std::chrono::steady_clock::now();
    tbb::task_arena arena(o.threads);
    arena.execute([&] {
        tbb::parallel_for(std::size_t(0), scenes.size(), [&](std::size_t i) {
            PreparedScene p = prepare_scene(scenes[i], 1);
            res[i] = measure_gain(scenes[i], p, &data[i], i == 0);
        });
    });
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (std::size_t i = 0; i < res.size(); ++i)
        require_finite(res[i], i == 0 ? "grains gain (on state)" : "grains gain (off state)");
    nlohmann::json summary;
    summary["version"] = GRAINS_VERSION;
    summary["scene_source"] = t.source;
    summary["scene"] = toml_to_json(on.resolved);
    summary["on"] = res[0];
    std::printf("gain at omega0 = %g, A0 = %g, b = %g, %s, T = %g periods (port 3 = grain %d, port "
                "1 = grain %d)\n",
                on.drive.omega, on.drive.amplitude, on.dynamics.damping, on.gain.method.c_str(),
                on.gain.periods, res[0]["ports"]["input"].get<int>(),
                res[0]["ports"]["output"].get<int>());
    print_gain_row(scenes.size() > 1 ? "on" : "", res[0]);
    if (scenes.size() > 1) {
        summary["off"] = res[1];
        print_gain_row("off", res[1]);
        const double gon = res[0]["gain"], goff = res[1]["gain"];
        const double ratio = gon / goff;
        const double rel = res[0]["error_estimate"].get<double>() / gon +
                           res[1]["error_estimate"].get<double>() / goff;
        summary["gain_ratio"] = ratio;
        summary["gain_ratio_error"] = ratio * rel;
        std::printf("on/off gain ratio %.5g +- %.2g (log10 %.2f)\n", ratio, ratio * rel,
                    std::log10(ratio));
    }
    summary["wall_seconds"] = wall;
    require_finite(summary, "grains gain");
    std::printf("total %.2f s on %d thread(s)\n", wall, o.threads);
    if (!o.out.empty()) {
        open_out_dir(o.out);
        write_json(o.out + "/summary.json", summary);
        if (on.gain.record) {
            for (std::size_t i = 0; i < scenes.size(); ++i) {
                std::vector<std::vector<double>> rows;
                const FourierSpectrum f1 = fourier_spectrum(data[i].u1, data[i].delta);
                const FourierSpectrum f3 = fourier_spectrum(data[i].u3, data[i].delta);
                for (std::size_t l = 0; l < f1.f.size(); ++l)
                    rows.push_back({f1.omega[l], std::abs(f1.f[l]), std::abs(f3.f[l])});
                write_csv(o.out + (i == 0 ? "/fourier_on.csv" : "/fourier_off.csv"), "omega,F1,F3",
                          rows);
            }
        }
    }
    return 0;
}

} // namespace grains
