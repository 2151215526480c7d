#pragma once
// --quiet: no progress on stderr (bars, each finished part's line, the relaxation's reports);
// warnings, notes and errors are printed all the same. Set once, before any work.

namespace grains {

void set_progress_shown(bool shown);
bool progress_shown();

} // namespace grains
