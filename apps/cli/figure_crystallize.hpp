#pragma once
// The crystallisation figures of `grains figure`: NkkvsT (N_kk/N against T, one curve per
// figure.variants entry, binned in log T over initial conditions) and Knobs_config (cooled
// snapshots nearest the asked-for N_kk, written to snapshots.json and drawn).
#include <string>

#include "cli/commands.hpp"

namespace grains {

int figure_nkkvst(const CommonOptions& o, const SceneText& t, const Scene& base,
                  const std::string& name);
int figure_knobs_config(const CommonOptions& o, const SceneText& t, const Scene& base,
                        const std::string& name);

} // namespace grains
