#pragma once
// A relaxed scene as the summaries report it, and the packing block every command prints first.
#include <nlohmann/json.hpp>

#include "protocols/prepare_scene.hpp"

namespace grains {

// The fields of grains info's summary.json.
nlohmann::json describe(const Scene& sc, const PreparedScene& p);
// The packing block every command prints first (from describe()'s JSON).
void print_packing(const nlohmann::json& j);

} // namespace grains
