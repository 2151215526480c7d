#include <cstdio>
#include <fstream>
#include <sstream>

#include "checks.hpp"
#include "commands.hpp"
#include "output.hpp"
#include "prepare_scene.hpp"

namespace grains {

void check_output(const CommonOptions& o) {
    if (o.out_given || !o.out.empty())
        check_out_dir(o.out);
}

SceneText read_scene_text(const CommonOptions& o) {
    if (o.scene.empty() && !o.scene_given)
        return {builtin_device_scene(), "<built-in device>"};
    return {read_scene_file(o.scene), o.scene};
}

Scene load_scene_or_builtin(const CommonOptions& o) {
    const SceneText t = read_scene_text(o);
    return parse_scene(t.text, t.source, o.sets);
}

void print_packing(const nlohmann::json& j) {
    std::printf("grains %s  scene %s\n", j["version"].get<std::string>().c_str(),
                j["scene_source"].get<std::string>().c_str());
    std::printf("  N                     %zu\n", j["n_grains"].get<std::size_t>());
    std::printf("  contacts              %zu (%zu pair + %zu wall)\n",
                j["n_contacts"].get<std::size_t>(), j["n_pair_contacts"].get<std::size_t>(),
                j["n_wall_contacts"].get<std::size_t>());
    std::printf(
        "  pressure              %.6g (target %.6g, walls in virial: %.6g, without: %.6g)\n",
        j["pressure"].get<double>(), j["pressure_target"].get<double>(),
        j["pressure_with_walls"].get<double>(), j["pressure_without_walls"].get<double>());
    std::printf("  Delta sigma / sigma   %.6g\n", j["delta_sigma_over_sigma"].get<double>());
    std::printf("  packing fraction      %.6f\n", j["packing_fraction"].get<double>());
    std::printf("  omega_max estimate    %.4f\n", j["omega_max_estimate"].get<double>());
    std::printf("  stable dt (2/omega)   %.6g   chosen dt %.6g\n", j["dt_stable"].get<double>(),
                j["dt"].get<double>());
    std::printf("  set-up                %.3f s\n", j["setup_seconds"].get<double>());
    if (j.contains("warning"))
        std::fprintf(stderr, "grains: warning: %s\n", j["warning"].get<std::string>().c_str());
}

int cmd_info(const CommonOptions& o) {
    check_output(o);
    const Scene sc = load_scene_or_builtin(o);
    const PreparedScene p = prepare_scene(sc, o.threads);
    const nlohmann::json j = describe(sc, p);
    require_finite(j, "grains info");
    print_packing(j);
    if (!o.out.empty()) {
        open_out_dir(o.out);
        write_json(o.out + "/summary.json", j);
    }
    return 0;
}

} // namespace grains
