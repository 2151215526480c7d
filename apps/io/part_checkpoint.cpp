#include "io/part_checkpoint.hpp"

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <vector>

#include "io/crystallize_checkpoint_check.hpp"
#include "io/output.hpp"
#include "io/scene_schema.hpp"
#include "parallel/partition.hpp"
#include "protocols/command_local.hpp"

namespace grains {

namespace {

// The live command's line, or an empty one outside a command (where nothing is kept).
const ResumeLine& resume_line() {
    static const ResumeLine none;
    const ResumeLine* r = CommandLocal<ResumeLine>::current();
    return r ? *r : none;
}

// What the parts kept in DIR and the folders below it have finished, read back from their
// checkpoints (for an interrupt between two parts, when no part's own record is at hand): each
// checkpoint, by its path relative to DIR, with the parts it holds finished, and under
// "finished" the folders (relative to DIR, "." for DIR) whose checkpoint holds any.
nlohmann::json finished_in(const std::string& dir) {
    namespace fs = std::filesystem;
    std::map<std::string, nlohmann::json> checkpoints;
    std::set<std::string> folders;
    std::error_code ec;
    for (fs::recursive_directory_iterator
             it(dir, fs::directory_options::skip_permission_denied, ec),
         end;
         !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (!name.ends_with("_checkpoint.json") || !it->is_regular_file(ec))
            continue;
        std::ifstream in(it->path());
        const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
        if (!j.is_object() || !j.contains("finished") || !j["finished"].is_object())
            continue;
        nlohmann::json done = nlohmann::json::array();
        for (const auto& [k, unused] : j["finished"].items()) {
            const bool index = !k.empty() && k.size() < 10 &&
                               k.find_first_not_of("0123456789") == std::string::npos;
            done.push_back(index ? nlohmann::json(std::stoul(k)) : nlohmann::json(k));
        }
        const std::string folder =
            fs::relative(it->path().parent_path(), dir, ec).lexically_normal().generic_string();
        checkpoints[(fs::path(folder) / name).lexically_normal().generic_string()] = done;
        if (!done.empty())
            folders.insert(folder);
    }
    nlohmann::json s = {{"version", GRAINS_VERSION},
                        {"interrupted_between_parts", true},
                        {"finished", nlohmann::json::array()},
                        {"checkpoints", nlohmann::json::object()}};
    for (const std::string& f : folders)
        s["finished"].push_back(f);
    for (const auto& [path, done] : checkpoints)
        s["checkpoints"][path] = done;
    return s;
}

} // namespace

void set_resume_folder_once(const std::string& dir) {
    ResumeLine* r = CommandLocal<ResumeLine>::current();
    if (r && r->folder_fixed)
        return;
    set_resume_folder(dir);
    if (r)
        r->folder_fixed = true;
}

void set_resume_folder(const std::string& dir) {
    if (ResumeLine* r = CommandLocal<ResumeLine>::current())
        r->folder = dir;
    if (!partition::is_root() || dir.empty())
        return;
    // Between two parts no part's notice is in charge: this one keeps what their checkpoints
    // hold.
    cover_gaps("interrupted: the finished parts are kept in '" + dir +
                   "' and the folders below it (summary.json says which); continue with: " +
                   resume_command(dir),
               [dir](int sig) { write_interrupted_summary(dir, finished_in(dir), sig); });
}

void record_command_line(int argc, char** argv) {
    if (ResumeLine* r = CommandLocal<ResumeLine>::current())
        r->args.assign(argv, argv + argc);
}

std::string resume_command(const std::string& dir) {
    const std::vector<std::string>& args = resume_line().args;
    const std::string& folder = resume_line().folder;
    std::string out;
    bool has_resume = false;
    for (const std::string& a : args)
        has_resume = has_resume || a == "--resume" || a.rfind("--resume=", 0) == 0;
    for (std::size_t i = 0; i < args.size(); ++i) {
        // --resume DIR is also the output folder: the line names it once, not as --out too.
        if (!has_resume && args[i] == "--out" && i + 1 < args.size()) {
            ++i;
            continue;
        }
        if (!has_resume && args[i].rfind("--out=", 0) == 0)
            continue;
        if (!out.empty())
            out.push_back(' ');
        out.append(shell_word(args[i]));
    }
    if (out.empty())
        out = "grains";
    if (!has_resume) {
        out.append(" --resume ");
        out.append(shell_word(folder.empty() ? dir : folder));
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
    // A part's folder below the command's (a figure's curveN): the summary goes to the command's
    // folder, the one the user resumes, and says what every part there has finished (the parts
    // before this one are done), with the running part's folder and its own record.
    std::string at = dir;
    const std::string& folder = resume_line().folder;
    if (!folder.empty() && folder != dir) {
        at = folder;
        nlohmann::json whole = finished_in(at);
        whole.erase("interrupted_between_parts");
        whole["part_folder"] = dir;
        whole["part"] = std::move(summary);
        summary = std::move(whole);
    }
    summary["status"] = "interrupted";
    summary["interrupted_by"] = sig == SIGINT ? "SIGINT" : "SIGTERM";
    summary["resume"] = resume_command(dir);
    // In place at once: the process ends by the signal right after, with no staging to finish.
    AtomicFile f((std::filesystem::path(at) / "summary.json").string(),
                 AtomicFile::Commit::in_place);
    f.write(summary.dump(2) + "\n");
    f.commit();
}

KeptParts::KeptParts(const std::string& dir, bool resume, const std::string& file,
                     const std::string& part, nlohmann::json fingerprint, std::size_t n_parts,
                     std::size_t n_counted)
    : dir_(dir), part_(part), n_parts_(n_parts), n_counted_(std::min(n_counted, n_parts)) {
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
    if (!on())
        return;
    try {
        ck_->save_finished(i, result);
    } catch (const OutputError& e) {
        throw_resumable(e);
    }
}

// The checkpoint on disk is the last one written whole: it resumes once there is room.
void KeptParts::throw_resumable(const OutputError& e) const {
    const std::size_t n = ck_->written_finished();
    throw OutputError(std::string(e.what()) + "; the " + std::to_string(n) + " " + part_ +
                      (n == 1 ? "" : "s") + " written before are kept in '" + dir_ +
                      "': make room and continue with: " + resume_command(dir_));
}

void KeptParts::disarm() {
    notice_.reset();
    if (!on())
        return;
    // A signal from here on takes its default action: what is saved goes to the file first.
    try {
        ck_->flush();
    } catch (const OutputError& e) {
        throw_resumable(e);
    }
}

void KeptParts::arm(const std::string& what, InterruptedSummary summary,
                    const std::string& kept_in) {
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
        "interrupted: " +
        (kept_in.empty() ? "the finished " + part_ + "s of " + what + " are kept in '" + dir_ + "'"
                         : kept_in) +
        " (summary.json says which); continue with: " + resume_command(dir_);
    notice_ = std::make_unique<InterruptNotice>(message, [this, summary](int sig) {
        write_interrupted_summary(dir_, summary(ck_->finished_on_disk()), sig);
    });
}

KeptParts::InterruptedSummary KeptParts::listed(nlohmann::json head, std::string list,
                                                PartEntry entry) {
    return [head = std::move(head), list = std::move(list),
            entry = std::move(entry)](const std::map<std::size_t, nlohmann::json>& done) {
        nlohmann::json s = head;
        s["finished"] = nlohmann::json::array();
        s[list] = nlohmann::json::array();
        for (const auto& [i, r] : done) {
            s["finished"].push_back(i);
            s[list].push_back(entry ? entry(i, r) : r);
        }
        return s;
    };
}

void KeptParts::say_resumed(const std::string& command) const {
    if (resumed() == 0 || !partition::is_root())
        return;
    std::size_t counted = 0;
    for (std::size_t i = 0; i < n_counted_; ++i)
        counted += finished(i) ? 1 : 0;
    const std::size_t more = resumed() - counted;
    std::fprintf(stderr, "%s: resuming %s: %zu of %zu %ss finished%s\n", command.c_str(),
                 dir_.c_str(), counted, n_counted_, part_.c_str(),
                 more ? (", and " + std::to_string(more) + " more (refinement)").c_str() : "");
}

void KeptParts::keep_files() const {
    if (!on())
        return;
    try {
        ck_->keep_files();
    } catch (const OutputError& e) {
        throw_resumable(e);
    }
}

} // namespace grains
