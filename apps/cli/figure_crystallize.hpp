#pragma once
// The crystallisation figures of `grains figure`: NkkvsT (N_kk/N against T, one curve per
// figure.variants entry, binned in log T over initial conditions) and Knobs_config (cooled
// snapshots nearest the asked-for N_kk, written to snapshots.json and drawn), and NkkvsT's
// paired comparison over a grid of protocols (NkkvsT_protocols).
#include <string>

#include "cli/commands.hpp"

namespace grains {

int figure_nkkvst(const CommonOptions& o, const SceneText& t, const Scene& base,
                  const std::string& name);
// NkkvsT's curves at every point of figure.grid (one entry of each list): the paired
// difference umbrella less cooling per n, protocols.csv and summary.json, with the cost.
int figure_nkkvst_protocols(const CommonOptions& o, const SceneText& t, const Scene& base,
                            const std::string& name);
int figure_knobs_config(const CommonOptions& o, const SceneText& t, const Scene& base,
                        const std::string& name);

} // namespace grains
