#pragma once
// What the drawing figures (Knobs, EigenFreq, ThreePort) share: the scenes of their variants and
// the head of their summary.json.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"

namespace grains {

// One scene per figure.variants entry (the command's --set first), all validated before any
// is relaxed; refuses variants and labels that are empty or of different lengths.
std::vector<Scene> variant_scenes(const CommonOptions& o, const SceneText& t, const Scene& base,
                                  const std::string& kind);

// figure, title and the names of the PNG and SVG the plot draws.
nlohmann::json drawing_summary(const std::string& name, const Scene& sc);

} // namespace grains
