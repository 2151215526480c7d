#pragma once
// Everything one command owns beside its results: its clock (from its start), its output
// folders (locks, staged files, deferred plots), the line its interrupts print to resume it, and
// its ranks' timing record. Made when the command starts and dropped when it ends, so that a
// process that runs several commands one after another (a Python session) gives each a fresh
// one; a second at once is refused (protocols/command_local.hpp).
#include "io/output_folder.hpp"
#include "io/part_checkpoint.hpp"
#include "parallel/run_timing.hpp"
#include "protocols/command_local.hpp"
#include "protocols/phase_timer.hpp"

namespace grains {

struct CommandContext {
    CommandLocal<AppClock>::Scope clock;
    CommandOutputs outputs;
    CommandLocal<ResumeLine>::Scope resume;
    CommandLocal<RankRecord>::Scope ranks;
};

} // namespace grains
