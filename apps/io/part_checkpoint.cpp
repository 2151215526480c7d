#include "io/part_checkpoint.hpp"

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "io/crystallize_checkpoint_check.hpp"
#include "io/output.hpp"
#include "io/scene_schema.hpp"
#include "parallel/partition.hpp"

namespace grains {

namespace {

std::vector<std::string>& command_line() {
    static std::vector<std::string> args;
    return args;
}

// An argument as a POSIX shell reads it back: bare when it holds only safe bytes, else quoted.
std::string shell_word(const std::string& s) {
    const bool plain =
        !s.empty() && s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklm"
                                          "nopqrstuvwxyz0123456789_-+=/.,:@%") == std::string::npos;
    if (plain)
        return s;
    std::string q = "'";
    for (char c : s)
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string& resume_folder() {
    static std::string dir;
    return dir;
}

} // namespace

void set_resume_folder(const std::string& dir) {
    resume_folder() = dir;
}

void record_command_line(int argc, char** argv) {
    command_line().assign(argv, argv + argc);
}

std::string resume_command(const std::string& dir) {
    const std::vector<std::string>& args = command_line();
    std::string out;
    bool has_resume = false;
    for (const std::string& a : args) {
        has_resume = has_resume || a == "--resume" || a.rfind("--resume=", 0) == 0;
        if (!out.empty())
            out.push_back(' ');
        out.append(shell_word(a));
    }
    if (out.empty())
        out = "grains";
    if (!has_resume) {
        out.append(" --resume ");
        out.append(shell_word(resume_folder().empty() ? dir : resume_folder()));
    }
    return out;
}

nlohmann::json part_fingerprint(const Scene& sc, const nlohmann::json& command) {
    nlohmann::json resolved = toml_to_json(sc.resolved);
    resolved["command"] = command;
    return fingerprint_of(sc.source, std::move(resolved));
}

void write_interrupted_summary(const std::string& dir, nlohmann::json summary, int sig) {
    if (!partition::is_root())
        return;
    summary["status"] = "interrupted";
    summary["interrupted_by"] = sig == SIGINT ? "SIGINT" : "SIGTERM";
    summary["resume"] = resume_command(dir);
    // A part's folder below the command's (a figure's curveN): the summary goes to the command's
    // folder, the one the user resumes, and names the part's.
    std::string at = dir;
    if (!resume_folder().empty() && resume_folder() != dir) {
        summary["part_folder"] = dir;
        at = resume_folder();
    }
    // In place at once: the process ends by the signal right after, with no staging to finish.
    AtomicFile f((std::filesystem::path(at) / "summary.json").string(),
                 AtomicFile::Commit::in_place);
    f.write(summary.dump(2) + "\n");
    f.commit();
}

KeptParts::KeptParts(const std::string& dir, bool resume, const std::string& file,
                     const std::string& part, nlohmann::json fingerprint, std::size_t n_parts)
    : dir_(dir), part_(part) {
    if (dir.empty())
        return;
    CheckpointOptions o;
    o.dir = dir;
    o.resume = resume;
    o.file = file;
    o.format = "grains " + part + " checkpoint 1";
    o.part = part;
    // A part is what the command itself wrote: an object, never a failure (those run again).
    ck_ = std::make_unique<CrystallizeCheckpoint>(
        o, std::move(fingerprint), n_parts, [](std::size_t, const nlohmann::json& e, bool done) {
            if (!done)
                throw CheckpointFieldError("", "a part keeps no state in progress");
            if (!e.is_object() || e.contains("error"))
                throw CheckpointFieldError("", "is not a finished part's result");
        });
}

const nlohmann::json* KeptParts::finished(std::size_t i) const {
    return on() ? ck_->finished(i) : nullptr;
}

void KeptParts::save(std::size_t i, const nlohmann::json& result) {
    if (on())
        ck_->save_finished(i, result);
}

void KeptParts::arm(const std::string& what, InterruptedSummary summary) {
    if (!partition::is_root())
        return;
    if (!on()) {
        notice_ = std::make_unique<InterruptNotice>(
            "interrupted: " + what +
            " kept nothing (no --out folder); give --out DIR to keep "
            "finished " +
            part_ + "s");
        return;
    }
    const std::string message =
        "interrupted: the finished " + part_ + "s of " + what + " are kept in '" + dir_ +
        "' (summary.json says which); continue with: " + resume_command(dir_);
    notice_ = std::make_unique<InterruptNotice>(message, [this, summary](int sig) {
        write_interrupted_summary(dir_, summary(ck_->finished_now()), sig);
    });
}

void KeptParts::keep_files() const {
    if (on())
        ck_->keep_files();
}

} // namespace grains
