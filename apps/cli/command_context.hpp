#pragma once
// Everything one command owns beside its results: its clock (from its start), its output
// folders (locks, staged files, deferred plots), the line its interrupts print to resume it, and
// its ranks' timing record. Made when the command starts and dropped when it ends, so that a
// process that runs several commands one after another (a Python session) gives each a fresh
// one; a second at once is refused (protocols/command_local.hpp).
#include "io/interrupt_notice.hpp"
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
    // Last, so it ends first: the interrupt notice that covers the gaps between a command's
    // parts (it writes that command's summary) ends with the command, before its resume line.
    struct GapsUncovered {
        GapsUncovered() = default;
        GapsUncovered(const GapsUncovered&) = delete;
        GapsUncovered& operator=(const GapsUncovered&) = delete;
        ~GapsUncovered() { uncover_gaps(); }
    } gaps;
};

} // namespace grains
