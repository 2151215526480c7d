#pragma once
// The finished parts of a long command (a sweep's points, a figure's curves), kept as each
// finishes in a checkpoint of the same format as the crystallisation's (crystallize_checkpoint
// .hpp: written whole after every part, one file per MPI rank, a checksum, the resolved scene
// kept so a refused resume names the keys that differ). `--resume DIR` reads the finished parts
// back and runs only the rest; an interrupt (SIGINT, SIGTERM) writes DIR/summary.json marked
// "interrupted" with the finished parts, prints where they are and the command that resumes,
// and ends the process by the signal.
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/crystallize_checkpoint.hpp"
#include "io/interrupt_notice.hpp"
#include "protocols/errors.hpp"
#include "protocols/scene.hpp"

namespace grains {

// What the command's interrupts print to continue it, one per command (CommandLocal<ResumeLine>):
// its arguments and the folder its resume names.
struct ResumeLine {
    std::vector<std::string> args;
    std::string folder;
    bool folder_fixed = false; // set_resume_folder_once has named it
};

// The command line the live command runs (main records it), and the command that continues a
// run kept in DIR: the same arguments with --resume DIR (each quoted for a POSIX shell as
// needed; outside a command, "grains --resume DIR").
void record_command_line(int argc, char** argv);
std::string resume_command(const std::string& dir);
// The folder a command's resume names when its parts live below it (a figure's curves in
// DIR/curveN): resume_command then names this one, whatever folder the part's is. The _once
// form names it only the first time in a command (a figure's curves do not rename it).
void set_resume_folder(const std::string& dir);
void set_resume_folder_once(const std::string& dir);

// The run a part checkpoint belongs to: the resolved scene with the command's own choices
// (`command`, e.g. the swept key and its values) under the key "command", so a resume with
// another --values is refused naming command.values.
nlohmann::json part_fingerprint(const Scene& sc, const nlohmann::json& command);

// DIR/summary.json of an interrupted run, written whole in place at once: `summary` with
// "status": "interrupted", "interrupted_by" (SIGINT or SIGTERM) and "resume" (the command);
// for a part below the resume folder, that folder's summary.json with "part_folder": DIR.
void write_interrupted_summary(const std::string& dir, nlohmann::json summary, int sig);

class KeptParts {
  public:
    // `dir` empty: nothing is kept (and nothing resumed). `file` is the checkpoint's name in
    // `dir`, `part` what a part is called in messages ("point", "curve").
    // `n_counted` (default n_parts): the parts a resume's message counts ("K of N points");
    // those after it (a sweep's refinement points) are kept and counted apart.
    KeptParts(const std::string& dir, bool resume, const std::string& file, const std::string& part,
              nlohmann::json fingerprint, std::size_t n_parts,
              std::size_t n_counted = static_cast<std::size_t>(-1));
    bool on() const { return ck_ && ck_->on(); }
    const std::string& dir() const { return dir_; }
    // A finished part read back by --resume (nullptr: run it).
    const nlohmann::json* finished(std::size_t i) const;
    std::size_t resumed() const { return on() ? ck_->resumed_finished() : 0; }
    // Thread-safe: the part is written to the checkpoint at once.
    void save(std::size_t i, const nlohmann::json& result);
    // From now on an interrupt writes summary.json from `summary(finished parts)` (rank 0),
    // prints the folder and the resume command, and ends by the signal.
    using InterruptedSummary =
        std::function<nlohmann::json(const std::map<std::size_t, nlohmann::json>& finished)>;
    // `kept_in`, where given, says what is kept where in place of "the finished parts of WHAT
    // are kept in DIR" (a figure's curve: the figure's folder holds the curves before it).
    void arm(const std::string& what, InterruptedSummary summary, const std::string& kept_in = "");
    // The usual interrupted summary: `head` with "finished" (the finished indices) and, under
    // `list`, each finished part as `entry(i, part)` makes it (the part itself without one).
    using PartEntry = std::function<nlohmann::json(std::size_t i, const nlohmann::json& part)>;
    static InterruptedSummary listed(nlohmann::json head, std::string list,
                                     PartEntry entry = nullptr);
    // On a resume, "COMMAND: resuming DIR: K of N PARTs finished" on stderr (rank 0).
    void say_resumed(const std::string& command) const;
    // Ends the interrupt's notice, the checkpoint flushed (an OutputError says how to resume).
    void disarm();
    // After the run: the checkpoint files are this run's output, kept beside its results.
    void keep_files() const;

  private:
    [[noreturn]] void throw_resumable(const OutputError& e) const;
    std::string dir_, part_;
    std::size_t n_parts_ = 0, n_counted_ = 0;
    std::unique_ptr<CrystallizeCheckpoint> ck_;
    std::unique_ptr<InterruptNotice> notice_;
};

} // namespace grains
