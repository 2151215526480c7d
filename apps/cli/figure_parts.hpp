#pragma once
// A figure's curves kept as each finishes (part_checkpoint.hpp): DIR/figure_checkpoint.json,
// read back by `grains figure NAME --resume DIR`; an interrupt writes summary.json marked
// interrupted with the finished curves and prints the command that resumes.
#include <cstddef>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "io/part_checkpoint.hpp"
#include "measurements/measurements.hpp"

namespace grains {

// Armed: an interrupt from now on keeps the finished curves.
std::unique_ptr<KeptParts> figure_parts(const CommonOptions& o, const Scene& base,
                                        const std::string& name, std::size_t n_curves);

// A finished curve's result: kept and printed when every number in it is finite (a curve that
// is not fails later as it always did, and runs again on a resume).
void keep_finite_part(KeptParts& kept, std::size_t i, const nlohmann::json& part,
                      std::size_t n_curves, const std::string& label);

// A crystallisation inside a figure keeps its initial conditions in DIR/SUB (SUB empty: DIR)
// and resumes them when --resume was given and that checkpoint is there.
void keep_crystallize_part(MeasureInput& in, const CommonOptions& o, const std::string& sub);

} // namespace grains
