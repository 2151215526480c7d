#include <cstdio>
#include <fstream>
#include <sstream>

#include "cli/commands.hpp"
#include "io/checks.hpp"
#include "io/output.hpp"
#include "io/output_folder.hpp"
#include "io/scene_description.hpp"
#include "io/scene_file.hpp"
#include "protocols/prepare_scene.hpp"

namespace grains {

void check_output(const CommonOptions& o) {
    if (o.out_given || !o.out.empty()) {
        check_out_dir(o.out);
        lock_out_dir(o.out); // one writer per folder, from here to the last rename
    }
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

int cmd_info(const CommonOptions& o) {
    check_output(o);
    const Scene sc = load_scene_or_builtin(o);
    const PreparedScene p = prepare_scene(sc, o.threads);
    const nlohmann::json j = describe(sc, p);
    require_finite(j, "grains info");
    print_packing(j);
    if (!o.out.empty()) {
        open_out_dir(o.out);
        write_summary(o.out, j);
    }
    return 0;
}

} // namespace grains
