#include "cli/figure_parts.hpp"

#include <cstdio>
#include <filesystem>
#include <map>

#include "io/checks.hpp"
#include "parallel/partition.hpp"
#include "protocols/progress_shown.hpp"

namespace grains {

std::unique_ptr<KeptParts> figure_parts(const CommonOptions& o, const Scene& base,
                                        const std::string& name, std::size_t n_curves) {
    auto kept = std::make_unique<KeptParts>(o.out, o.resume, "figure_checkpoint.json", "curve",
                                            part_fingerprint(base, {{"figure", name}}), n_curves);
    kept->say_resumed("figure " + name);
    const std::vector<std::string> labels = base.figure.labels;
    kept->arm("figure " + name,
              KeptParts::listed({{"version", GRAINS_VERSION},
                                 {"figure", name},
                                 {"checkpoint", "figure_checkpoint.json"},
                                 {"curves_total", n_curves}},
                                "variants", [labels](std::size_t i, const nlohmann::json& r) {
                                    nlohmann::json v = r.value("summary", nlohmann::json::object());
                                    v["label"] = i < labels.size() ? labels[i] : "";
                                    return v;
                                }));
    return kept;
}

void keep_finite_part(KeptParts& kept, std::size_t i, const nlohmann::json& part,
                      std::size_t n_curves, const std::string& label) {
    try {
        require_finite(part, label);
    } catch (const std::exception&) {
        return;
    }
    kept.save(i, part);
    if (partition::is_root() && progress_shown())
        std::fprintf(stderr, "figure: curve %zu of %zu finished: %s\n", i + 1, n_curves,
                     label.c_str());
}

void keep_crystallize_part(MeasureInput& in, const CommonOptions& o, const std::string& sub) {
    if (o.out.empty())
        return;
    const std::filesystem::path dir =
        sub.empty() ? std::filesystem::path(o.out) : std::filesystem::path(o.out) / sub;
    in.checkpoint_dir = dir.string();
    if (!sub.empty())
        in.part_of = "the figure's finished curves are kept in '" + o.out + "'";
    in.resume = o.resume && std::filesystem::exists(dir / "crystallize_checkpoint.json");
}

} // namespace grains
