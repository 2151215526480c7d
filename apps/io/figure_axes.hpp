#pragma once
// What a figure writes about its axes and title, so that scripts/plot.py draws them from the
// data and never from key names: a scene key's axis label (its schema symbol and unit, in
// matplotlib's mathtext), and a title template's {key} fields filled from the resolved scene.
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

namespace grains {

// A schema unit ("1 / time", "eps / sigma^2") as a reader writes it, in the units of
// docs/model.md (sigma, eps, the mass m; time sqrt(m sigma^2 / eps)); "" for a pure number.
std::string unit_label(std::string_view unit);

// {"key", "symbol", "unit", "label"} of a scene key as a figure's axis: the label is the
// symbol and, for a key with units, the unit in brackets ("drive frequency $\omega_0$
// [$\sqrt{\epsilon/m\sigma^2}$]"). A key without a symbol is named by its meaning.
nlohmann::json axis_json(const std::string& key);

// The text with every "{KEY}" replaced by the value of the dotted KEY in the resolved scene
// (numbers as %g, strings as they are, booleans true/false); "{{" and "}}" stand for braces.
// Throws std::invalid_argument naming a KEY the scene does not hold, or an unclosed brace.
std::string fill_title(const std::string& text, const toml::table& resolved);

} // namespace grains
