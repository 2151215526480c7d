#pragma once
// Where the installed data lives (the paper scenes and the plot script): GRAINS_DATA_DIR if set,
// else share/grains beside the executable (P/bin/grains -> P/share/grains; the build tree keeps
// a copy at build/share/grains). No source path is compiled in, so an installed grains runs from
// any directory with the source tree gone.
#include <filesystem>

namespace grains {

// Throws std::runtime_error naming every place it looked when none holds scenes/paper.
std::filesystem::path data_dir();

} // namespace grains
