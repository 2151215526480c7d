#include <cstdio>
#include <stdexcept>

#include "checks.hpp"
#include "commands.hpp"
#include "measure.hpp"
#include "output.hpp"

namespace grains {

int cmd_spectrum(const CommonOptions& o) {
    check_output(o);
    const Scene sc = load_scene_or_builtin(o);
    PreparedScene p = prepare_scene(sc, o.threads);
    SpectrumData d;
    nlohmann::json j = measure_spectrum(sc, p, &d);
    require_finite(j, "grains spectrum");
    if (d.omega.empty())
        throw std::runtime_error("the spectrum has no modes");
    print_packing(j);
    std::printf("spectrum (%s): %zu modes, omega_max %.6g", j["method"].get<std::string>().c_str(),
                d.omega.size(), d.omega.back());
    if (j.contains("gap_width"))
        std::printf(", widest gap %.6g [%.6g, %.6g]", j["gap_width"].get<double>(),
                    j["gap_low"].get<double>(), j["gap_high"].get<double>());
    std::printf("\n          max residual %.2e, %.4f s\n", j["max_residual"].get<double>(),
                j["wall_seconds"].get<double>());
    if (j.contains("target_omega"))
        std::printf("          omega = %.6g lies %s [%.6g, %.6g]\n",
                    j["target_omega"].get<double>(),
                    j["target_in_gap"].get<bool>() ? "in a gap" : "in a band, between the modes",
                    j["target_gap_low"].get<double>(), j["target_gap_high"].get<double>());
    if (!o.out.empty()) {
        open_out_dir(o.out);
        std::vector<std::vector<double>> rows;
        for (std::size_t k = 0; k < d.omega.size(); ++k)
            rows.push_back({static_cast<double>(k + 1), d.omega[k]});
        write_csv(o.out + "/spectrum.csv", "k,omega", rows);
        write_json(o.out + "/summary.json", j);
        plot("spectrum", o.out);
    }
    return 0;
}

} // namespace grains
