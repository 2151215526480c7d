#include "io/output_folder.hpp"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/folder_manifest.hpp"
#include "io/interrupt_notice.hpp"
#include "io/output.hpp"
#include "parallel/partition.hpp"
#include "protocols/command_local.hpp"

namespace grains {

namespace fs = std::filesystem;

namespace {

constexpr const char* kLockName = ".grains-lock";

struct HeldFolder {
    fs::path dir;
    std::string given; // as the command line spelled it
    int fd = -1;
    bool had_result = false;       // it held files grains writes when the lock was taken
    bool grains_result = false;    // ... and a summary or checkpoint grains wrote among them
    std::vector<fs::path> created; // folders this process created, innermost first
};

} // namespace

struct OutputFolders {
    std::mutex mu;
    std::vector<HeldFolder> locked;
    std::vector<fs::path> staged;                      // folders whose files wait
    std::vector<std::pair<std::string, fs::path>> tmp; // (temporary, final), in commit order
    std::set<fs::path> written;                        // this run's files, in place or waiting
    std::vector<std::pair<std::string, std::string>> plots;
    std::vector<std::pair<fs::path, fs::path>> aside; // (file rewritten in place, its old self)
    std::vector<std::pair<fs::path, std::string>> announced; // (folder, its line), not yet said
    std::map<fs::path, FolderManifest> manifests;            // grains' files per folder, read once
    bool plots_drawn = true;                                 // false: --no-plot
};

namespace {

// The live command's folders, or nullptr outside a command.
OutputFolders* live_folders() {
    return CommandLocal<OutputFolders>::current();
}

// The same where only a command may act (taking a lock, staging a folder).
OutputFolders& command_folders(const char* what) {
    OutputFolders* f = live_folders();
    if (!f)
        throw std::logic_error(std::string("cannot ") + what + " outside a command");
    return *f;
}

fs::path key_of(const std::string& p) {
    std::error_code ec;
    fs::path a = fs::absolute(p, ec);
    fs::path k = (ec ? fs::path(p) : a).lexically_normal();
    if (k.has_relative_path() && k.filename().empty()) // "dir/": the folder "dir"
        k = k.parent_path();
    return k;
}

// The announced line of folder `key`, once, on stderr (f.mu held).
void say_announced_locked(OutputFolders& f, const fs::path& key) {
    for (auto it = f.announced.begin(); it != f.announced.end(); ++it)
        if (it->first == key) {
            std::fprintf(stderr, "%s\n", it->second.c_str());
            f.announced.erase(it);
            return;
        }
}

bool contains(const std::vector<fs::path>& v, const fs::path& p) {
    for (const fs::path& q : v)
        if (q == p)
            return true;
    return false;
}

std::string quoted(const std::string& s) {
    return "'" + s + "'";
}

// The PID a temporary's name carries (.grains-tmp-PID-...), or 0.
pid_t temp_owner(const std::string& name) {
    const std::string prefix = temp_prefix();
    if (name.rfind(prefix, 0) != 0)
        return 0;
    pid_t pid = 0;
    for (std::size_t i = prefix.size(); i < name.size() && name[i] >= '0' && name[i] <= '9'; ++i) {
        if (pid > 100000000)
            return 0;
        pid = pid * 10 + (name[i] - '0');
    }
    return pid;
}

// A temporary left by a process that has ended (never this one's, never a live one's: under
// mpirun the other ranks write their checkpoints beside rank 0's files).
bool dead_temporary(const std::string& name) {
    const pid_t pid = temp_owner(name);
    if (pid <= 0)
        return name.rfind(temp_prefix(), 0) == 0; // no PID: not one of ours at all, but ours
    if (pid == ::getpid())
        return false;
    return ::kill(pid, 0) != 0 && errno == ESRCH;
}

// Ends every lock this process holds: the lock file goes first, then the lock with its
// descriptor (lock_out_dir's inode check keeps a waiting taker from holding a removed file).
// A part checkpoint grains wrote (a JSON object naming its format), not a stale file of the name.
bool is_grains_checkpoint(const fs::path& p) {
    std::ifstream in(p);
    if (!in)
        return false;
    const nlohmann::json c = nlohmann::json::parse(in, nullptr, false);
    return c.is_object() && c.contains("format") && c["format"].is_string();
}

// Whether DIR holds a result grains wrote: a summary.json with grains' own keys (every command
// writes its timing, an interrupted one its status) or a part checkpoint naming its format.
// Without one, files there with grains' names are the user's, and nothing of them is removed.
bool holds_grains_result(const fs::path& dir) {
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        const bool summary = name == "summary.json";
        const bool checkpoint =
            name.ends_with(".json") && name.find("_checkpoint") != std::string::npos;
        if ((!summary && !checkpoint) || !it->is_regular_file(ec))
            continue;
        if (checkpoint) {
            if (is_grains_checkpoint(it->path()))
                return true;
            continue;
        }
        std::ifstream in(it->path());
        const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
        if (j.is_object() && (j.contains("timing") || j.contains("status")))
            return true;
    }
    return false;
}

// Whether `p` is the folder `dir` or lies under it.
bool within(const fs::path& dir, const fs::path& p) {
    return std::mismatch(dir.begin(), dir.end(), p.begin(), p.end()).first == dir.end();
}

// The held folder that is DIR or holds it (a figure's curveN), or nullptr.
const HeldFolder* held_folder(const std::vector<HeldFolder>& locked, const fs::path& dir) {
    const HeldFolder* best = nullptr;
    for (const HeldFolder& h : locked)
        if (within(h.dir, dir) && (!best || h.dir.string().size() > best->dir.string().size()))
            best = &h;
    return best;
}

// The grains_result of the held folder that is DIR or holds it.
bool under_grains_result(const std::vector<HeldFolder>& locked, const fs::path& dir) {
    const HeldFolder* h = held_folder(locked, dir);
    return h && h->grains_result;
}

// Folder DIR's list as this command found it and changed it (f.mu held).
FolderManifest& manifest_locked(OutputFolders& f, const fs::path& dir) {
    auto it = f.manifests.find(dir);
    if (it == f.manifests.end())
        it = f.manifests.emplace(dir, read_manifest(dir, under_grains_result(f.locked, dir))).first;
    return it->second;
}

// "results in DIR" on stderr for each folder this command wrote into.
void say_where_results_are(const OutputFolders& f) {
    if (!partition::is_root())
        return;
    for (const HeldFolder& h : f.locked) {
        const bool wrote = std::any_of(f.written.begin(), f.written.end(),
                                       [&](const fs::path& p) { return within(h.dir, p); });
        if (!wrote)
            continue;
        // A folder inside another this command holds (a figure's curve, a part) is part of
        // that result: the outer folder is named, once ("results in fdg/curve0" came last and
        // read as where the figure was).
        const bool inside = std::any_of(f.locked.begin(), f.locked.end(), [&](const HeldFolder& o) {
            return o.dir != h.dir && within(o.dir, h.dir);
        });
        if (inside)
            continue;
        // Folders above it that did not exist are named (a typo in a parent's name makes a new
        // tree, not an error); said with the result, as a failed run removes them again.
        std::string parents;
        for (std::size_t i = h.created.size(); i-- > 1;)
            parents += (parents.empty() ? "" : ", ") + shell_word(h.created[i].string());
        if (!parents.empty())
            parents = " (created with the folders above it that did not exist: " + parents + ")";
        std::fprintf(stderr, "results in %s%s\n",
                     shell_word(h.given).c_str(), // as a shell reads it
                     parents.c_str());
    }
}

void write_manifests_locked(OutputFolders& f) {
    for (const auto& [dir, m] : f.manifests)
        if (m.touched)
            write_manifest(dir, m);
}

// Every list this run touched as its files are now, written, and forgotten (the command ends).
void settle_manifests_locked(OutputFolders& f) {
    for (auto& [dir, m] : f.manifests)
        if (m.touched)
            settle(m, dir, false);
    write_manifests_locked(f);
    f.manifests.clear();
}

// Whether one of the deferred plots draws into folder `dir`.
bool drawn_into(const std::vector<std::pair<std::string, std::string>>& plots,
                const fs::path& dir) {
    return std::any_of(plots.begin(), plots.end(),
                       [&](const auto& k) { return key_of(k.second) == dir; });
}

// "DIR: removed 3 files of an earlier result that this run did not write: a, b, c", so that a
// result replaced by another command's is not lost without a word.
void say_removed(const fs::path& dir, std::vector<std::string> removed, const char* verb) {
    if (removed.empty() || !partition::is_root())
        return;
    std::sort(removed.begin(), removed.end());
    std::string list; // every one named, as the docs promise: a long line, not a lost name
    for (std::size_t k = 0; k < removed.size(); ++k)
        list += (k ? ", " : "") + removed[k];
    std::fprintf(stderr,
                 "%s: removed %zu file%s of an earlier result that this run did not %s: %s\n",
                 dir.c_str(), removed.size(), removed.size() == 1 ? "" : "s", verb, list.c_str());
}

// Where a user's file of P's name is kept: P.yours, or P.yours.2, ... if that is taken.
fs::path yours_name(const fs::path& p) {
    std::error_code ec;
    fs::path kept = p.string() + ".yours";
    for (int k = 2; fs::exists(fs::symlink_status(kept, ec)); ++k)
        kept = p.string() + ".yours." + std::to_string(k);
    return kept;
}

// A file of the user's where this run puts one of its own (not on the folder's list of
// grains' files, or changed since grains wrote it): kept beside it as NAME.yours (.yours.2,
// ... if that is taken), and said, rather than replaced.
void keep_users_file(OutputFolders& f, const fs::path& dest) {
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(dest, ec)) ||
        manifest_locked(f, dest.parent_path()).files.count(dest.filename().string()))
        return;
    const fs::path kept = yours_name(dest);
    if (std::rename(dest.c_str(), kept.c_str()) != 0)
        throw OutputError("cannot keep your " + dest.string() + " aside as " + kept.string() +
                          " (grains writes a file of that name): " + std::strerror(errno));
    if (partition::is_root())
        std::fprintf(stderr, "%s: not written by grains, kept as %s (this run writes its own %s)\n",
                     dest.c_str(), kept.filename().c_str(), dest.filename().c_str());
}

// Before a file of this run's appears at `key` outside the staging (written in place, or into
// a folder not staged): a user's file there steps aside (`users_aside`), and the name joins the
// folder's list as being written, so that a run killed now leaves it grains'. Only in the
// folders this command holds (f.mu held).
void claim_locked(OutputFolders& f, const fs::path& key, bool users_aside) {
    const fs::path dir = key.parent_path();
    if (!partition::is_root() || !held_folder(f.locked, dir))
        return;
    FolderManifest& m = manifest_locked(f, dir);
    const std::string name = key.filename().string();
    const auto it = m.files.find(name);
    if (it != m.files.end() && !it->second.known)
        return; // listed as being written already
    if (it == m.files.end() && users_aside)
        keep_users_file(f, key);
    m.files[name] = FileStamp{};
    m.touched = true;
    write_manifest(dir, m);
}

void release_locks(std::vector<HeldFolder>& locked) {
    for (HeldFolder& h : locked) {
        ::unlink((h.dir / kLockName).c_str());
        ::close(h.fd);
    }
    locked.clear();
}

} // namespace

std::string other_commands_result(const std::string& dir, const std::vector<std::string>& own) {
    std::error_code ec;
    std::vector<std::string> grains_files;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (!it->is_directory(ec) && is_owned_output(name))
            grains_files.push_back(name);
    }
    if (grains_files.empty())
        return "";
    std::sort(grains_files.begin(), grains_files.end());
    auto is_own = [&own](const std::string& name) {
        return std::find(own.begin(), own.end(), name) != own.end();
    };
    bool own_summary = false;
    if (std::find(grains_files.begin(), grains_files.end(), "summary.json") != grains_files.end()) {
        std::ifstream in(fs::path(dir) / "summary.json");
        const nlohmann::json s = nlohmann::json::parse(in, nullptr, false);
        if (s.is_object() && s.contains("figure") && s["figure"].is_string())
            return "summary.json of figure " + s["figure"].get<std::string>();
        own_summary = s.is_object() && s.contains("checkpoint") && s["checkpoint"].is_string() &&
                      is_own(s["checkpoint"].get<std::string>());
    }
    if (own_summary || std::any_of(grains_files.begin(), grains_files.end(), is_own))
        return "";
    return grains_files.front();
}

bool holds_finished_summary(const std::string& dir) {
    std::ifstream in(fs::path(dir) / "summary.json");
    if (!in)
        return false;
    const nlohmann::json s = nlohmann::json::parse(in, nullptr, false);
    if (!s.is_object())
        return false;
    const auto it = s.find("status"), flag = s.find("interrupted");
    return !(it != s.end() && *it == "interrupted") &&
           !(flag != s.end() && flag->is_boolean() && flag->get<bool>());
}

std::string unfinished_run_of_another(const std::string& dir, const std::string& own_checkpoint) {
    std::error_code ec;
    const fs::path d(dir);
    if (!fs::is_directory(d, ec) || holds_finished_summary(dir))
        return "";
    // A run still going (its lock held) is not one that waits: lock_out_dir refuses this
    // command naming the holder's PID.
    if (const int fd = ::open((d / kLockName).c_str(), O_RDWR | O_CLOEXEC); fd >= 0) {
        const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
        ::close(fd); // closing drops a lock taken here
        if (held)
            return "";
    }
    for (const char* name :
         {"crystallize_checkpoint.json", "sweep_checkpoint.json", "figure_checkpoint.json",
          "convergence_checkpoint.json", "vacf_checkpoint.json"}) {
        if (name == own_checkpoint)
            continue;
        if (is_grains_checkpoint(d / name))
            return name;
    }
    return "";
}

void announce_folder(const std::string& dir, const std::string& line) {
    if (!partition::is_root() || !live_folders())
        return;
    OutputFolders& f = *live_folders();
    std::lock_guard<std::mutex> g(f.mu);
    f.announced.emplace_back(key_of(dir), line);
}

void folder_in_use(const std::string& dir) {
    if (!partition::is_root() || !live_folders())
        return;
    OutputFolders& f = *live_folders();
    const fs::path key = key_of(dir);
    std::lock_guard<std::mutex> g(f.mu);
    say_announced_locked(f, key);
}

void lock_out_dir(const std::string& dir) {
    if (!partition::is_root())
        return;
    OutputFolders& f = command_folders("lock an output folder");
    const fs::path key = key_of(dir);
    std::lock_guard<std::mutex> g(f.mu);
    for (const HeldFolder& h : f.locked)
        if (h.dir == key)
            return;
    // The root holds the system's folders beside any result: a run's files and its removal of
    // stale ones belong in a folder of their own.
    if (key == key.root_path())
        throw OutputError("output folder " + quoted(dir) +
                          " is the filesystem's root: give --out a folder of its own");
    HeldFolder h;
    h.dir = key;
    h.given = dir;
    std::error_code ec;
    for (fs::path p = key; !p.empty() && !fs::exists(p, ec) && p != p.parent_path();
         p = p.parent_path())
        h.created.push_back(p);
    fs::create_directories(key, ec);
    if (ec)
        throw OutputError("cannot create output folder " + quoted(dir) + ": " + ec.message());
    const std::string lock = (key / kLockName).string();
    // The holder removes the lock file when it ends: a lock taken on a file already removed is
    // no lock, so it is taken again on the file the path names now.
    for (int attempt = 0;; ++attempt) {
        h.fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (h.fd < 0)
            throw OutputError("cannot lock output folder " + quoted(dir) + ": cannot open " + lock +
                              ": " + std::strerror(errno));
        if (::flock(h.fd, LOCK_EX | LOCK_NB) != 0) {
            const int err = errno;
            char buf[32] = {};
            const ssize_t n = ::pread(h.fd, buf, sizeof buf - 1, 0);
            ::close(h.fd);
            std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
            while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' '))
                pid.pop_back();
            if (err == EWOULDBLOCK)
                throw OutputError("output folder " + quoted(dir) +
                                  " is in use by another grains command (PID " +
                                  (pid.empty() ? "unknown" : pid) +
                                  "); wait for it to end or choose another folder");
            throw OutputError("cannot lock output folder " + quoted(dir) + ": " +
                              std::strerror(err));
        }
        struct stat held = {}, named = {};
        if (::fstat(h.fd, &held) == 0 && ::stat(lock.c_str(), &named) == 0 &&
            held.st_ino == named.st_ino && held.st_dev == named.st_dev)
            break;
        ::close(h.fd);
        if (attempt == 100)
            throw OutputError("cannot lock output folder " + quoted(dir) +
                              ": its lock file keeps being replaced");
    }
    for (fs::directory_iterator it(key, ec), end; !ec && it != end; it.increment(ec))
        h.had_result = h.had_result || is_owned_output(it->path().filename().string());
    h.grains_result = h.had_result && holds_grains_result(key);
    const std::string me = std::to_string(::getpid()) + "\n";
    if (::ftruncate(h.fd, 0) != 0 ||
        ::pwrite(h.fd, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
        // The lock holds without the PID; a second command then says "PID unknown".
    }
    f.locked.push_back(std::move(h));
    manifest_locked(f, key);
}

void stage_out_dir(const std::string& dir) {
    if (!partition::is_root())
        return;
    OutputFolders& f = command_folders("stage an output folder");
    const fs::path key = key_of(dir);
    std::lock_guard<std::mutex> g(f.mu);
    if (!contains(f.staged, key))
        f.staged.push_back(key);
}

bool stage_file(const std::string& tmp, const std::string& final) {
    if (!live_folders())
        return false; // a library call's file: renamed into place at once
    OutputFolders& f = *live_folders();
    const fs::path key = key_of(final);
    std::lock_guard<std::mutex> g(f.mu);
    f.written.insert(key);
    if (!contains(f.staged, key.parent_path())) {
        claim_locked(f, key, true); // the caller renames it into place now
        return false;
    }
    for (auto& [t, p] : f.tmp)
        if (p == key) { // written twice: the later bytes win, the earlier temporary goes
            ::unlink(t.c_str());
            t = tmp;
            return true;
        }
    f.tmp.emplace_back(tmp, key);
    return true;
}

void replace_in_place(const std::string& path) {
    if (!live_folders())
        return; // a library call: no command's outcome to restore it by
    OutputFolders& f = *live_folders();
    const fs::path key = key_of(path);
    std::lock_guard<std::mutex> g(f.mu);
    for (const auto& [p, old] : f.aside)
        if (p == key)
            return;
    fs::path old;
    std::error_code ec;
    if (fs::exists(fs::symlink_status(key, ec))) {
        // A name of its own, not a temporary: a killed run leaves it for the user to restore.
        old = key.parent_path() / (key.stem().string() + ".previous" + key.extension().string());
        claim_locked(f, old, false);
        if (std::rename(key.c_str(), old.c_str()) != 0)
            throw OutputError("cannot set aside " + key.string() + ": " + std::strerror(errno));
    }
    f.aside.emplace_back(key, old);
}

namespace {

// A file this run keeps (clearing the folder spares it); `list`: it joins the folder's list of
// grains' files, a user's file of its name stepping aside first where `users_aside`.
void keep_file(const std::string& path, bool list, bool users_aside) {
    if (!live_folders())
        return;
    OutputFolders& f = *live_folders();
    const fs::path key = key_of(path);
    std::lock_guard<std::mutex> g(f.mu);
    f.written.insert(key);
    if (list)
        claim_locked(f, key, users_aside);
}

} // namespace

void keep_output(const std::string& path) {
    keep_file(path, true, false);
}

void keep_input(const std::string& path) {
    keep_file(path, false, false);
}

void place_in_place(const std::string& path) {
    keep_file(path, true, true);
}

void defer_plot(const std::string& kind, const std::string& dir) {
    if (!live_folders())
        return; // a library call draws nothing
    OutputFolders& f = *live_folders();
    std::lock_guard<std::mutex> g(f.mu);
    f.plots.emplace_back(kind, dir);
}

void finish_outputs() {
    if (!live_folders())
        return;
    OutputFolders& f = *live_folders();
    std::vector<std::pair<std::string, std::string>> plots;
    std::vector<std::pair<fs::path, fs::file_time_type>> figures_before;
    std::vector<std::pair<fs::path, fs::path>> pictures_aside; // (the user's file, hidden)
    {
        std::lock_guard<std::mutex> g(f.mu);
        // The user's files where this run puts its own step aside, then the names join their
        // folders' lists, then the files go into place: a run killed at any point leaves no file
        // of the user's listed as grains'.
        for (const auto& [tmp, final] : f.tmp)
            keep_users_file(f, final);
        for (const auto& [tmp, final] : f.tmp) {
            FolderManifest& m = manifest_locked(f, final.parent_path());
            m.files[final.filename().string()] = FileStamp{};
            m.touched = true;
        }
        write_manifests_locked(f);
        for (std::size_t i = 0; i < f.tmp.size(); ++i) {
            if (std::rename(f.tmp[i].first.c_str(), f.tmp[i].second.c_str()) != 0) {
                const int err = errno;
                const std::string name = f.tmp[i].second.string();
                for (std::size_t j = i; j < f.tmp.size(); ++j)
                    ::unlink(f.tmp[j].first.c_str());
                f.tmp.clear();
                throw OutputError("cannot rename into place " + name + ": " + std::strerror(err));
            }
        }
        f.tmp.clear();
        for (const fs::path& dir : f.staged) {
            const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
            if (fd >= 0) { // the renames reach the disk with the folder's entries
                ::fsync(fd);
                ::close(fd);
            }
            std::error_code ec;
            // A figure this run is about to draw into the folder replaces the old one's files:
            // those are judged once it is drawn (redraw_stale), not removed and named now.
            const bool drawn_here = drawn_into(f.plots, dir);
            std::vector<fs::path> stale;
            FolderManifest& listed = manifest_locked(f, dir);
            listed.touched = true;
            for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
                const std::string name = it->path().filename().string();
                const bool old = listed.files.count(name) && !f.written.count(it->path());
                if (old && drawn_here && is_figure_file(name)) {
                    figures_before.emplace_back(it->path(), fs::last_write_time(it->path(), ec));
                    continue;
                }
                if (old || dead_temporary(name))
                    stale.push_back(it->path());
            }
            std::vector<std::string> removed;
            for (const fs::path& p : stale) {
                const fs::file_status st = fs::symlink_status(p, ec);
                if (fs::exists(st) && !fs::is_directory(st) && !fs::remove(p, ec))
                    throw OutputError("cannot remove the stale " + p.string() + ": " +
                                      ec.message());
                // Not said: temporaries, and a file this run set aside (its own checkpoint's
                // previous self) and so replaced.
                const bool aside = std::any_of(f.aside.begin(), f.aside.end(),
                                               [&](const auto& a) { return a.second == p; });
                if (!dead_temporary(p.filename().string()) && !aside)
                    removed.push_back(p.filename().string());
            }
            say_removed(dir, removed, "write");
        }
        f.staged.clear();
        plots.swap(f.plots);
        // The user's pictures (those not on the folder's list) step aside while the figure is
        // drawn, and come back unless the figure took their name (then: NAME.yours).
        for (const auto& [kind, dir] : plots) {
            const fs::path d = key_of(dir);
            std::error_code ec;
            const FolderManifest& listed = manifest_locked(f, d);
            for (fs::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
                const fs::path p = it->path();
                if (!is_figure_file(p.filename().string()) || !it->is_regular_file(ec) ||
                    listed.files.count(p.filename().string()) ||
                    std::any_of(pictures_aside.begin(), pictures_aside.end(),
                                [&](const auto& a) { return a.first == p; }))
                    continue;
                const fs::path hidden = d / ("." + p.filename().string() + ".yours-while-drawing");
                if (std::rename(p.c_str(), hidden.c_str()) == 0)
                    pictures_aside.emplace_back(p, hidden);
            }
        }
        for (const auto& [p, old] : f.aside) // this run's files stand: their old selves go
            if (!old.empty())
                ::unlink(old.c_str());
        f.aside.clear();
        // The lists as the files are now; pictures about to be drawn over stay trusted by name.
        for (auto& [dir, m] : f.manifests)
            if (m.touched)
                settle(m, dir, drawn_into(plots, dir));
        write_manifests_locked(f);
    }
    if (!plots.empty()) {
        // The results are in place: a signal now loses only the figures, and says how to draw
        // them (the process still ends by the signal).
        std::string how;
        for (const auto& [kind, dir] : plots)
            how += (how.empty() ? "" : "; ") + plot_command(kind, dir);
        const InterruptNotice notice("interrupted while drawing the figure: the results are whole "
                                     "in place; draw it with: " +
                                     how);
        for (const auto& [kind, dir] : plots)
            draw_plot(kind, dir);
    }
    std::set<fs::path> restored; // the user's pictures back under their own names
    for (const auto& [p, hidden] : pictures_aside) {
        std::error_code ec;
        if (!fs::exists(fs::symlink_status(p, ec))) { // not drawn over: back as it was
            if (std::rename(hidden.c_str(), p.c_str()) == 0)
                restored.insert(p);
            continue;
        }
        const fs::path kept = yours_name(p);
        if (std::rename(hidden.c_str(), kept.c_str()) == 0 && partition::is_root())
            std::fprintf(stderr, "%s: not drawn by grains, kept as %s (this run draws its own)\n",
                         p.c_str(), kept.filename().c_str());
    }
    // An old figure file the new figure did not rewrite (another kind's) goes now, and is said.
    std::map<fs::path, std::vector<std::string>> gone;
    for (const auto& [p, when] : figures_before) {
        std::error_code ec;
        const auto now = fs::last_write_time(p, ec);
        if (!ec && now == when && fs::remove(p, ec))
            gone[p.parent_path()].push_back(p.filename().string());
    }
    for (const auto& [dir, names] : gone)
        say_removed(dir, names, "draw");
    std::lock_guard<std::mutex> g(f.mu);
    // What the figures drew is this run's too: every picture now in a folder drawn into, but
    // the user's put back under their own names (one drawn over is kept as NAME.yours, and the
    // picture of that name is grains').
    for (const auto& [kind, dir] : plots) {
        const fs::path d = key_of(dir);
        FolderManifest& m = manifest_locked(f, d);
        std::error_code ec;
        for (fs::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
            const fs::path p = it->path();
            const std::string name = p.filename().string();
            if (is_figure_file(name) && !restored.count(p) && it->is_regular_file(ec))
                m.files[name] = FileStamp{};
        }
    }
    settle_manifests_locked(f);
    say_where_results_are(f);
    release_locks(f.locked);
}

void abandon_outputs() {
    if (!live_folders())
        return;
    OutputFolders& f = *live_folders();
    std::lock_guard<std::mutex> g(f.mu);
    for (const auto& [tmp, final] : f.tmp)
        ::unlink(tmp.c_str());
    f.tmp.clear();
    f.staged.clear();
    f.plots.clear();
    // Where a file was set aside it returns over what this run wrote. Where there was none,
    // this run's file goes from a folder that held another result (which stays as it was),
    // and stays in one that held none (a crystallisation's finished initial conditions, for
    // --resume).
    for (const auto& [p, old] : f.aside) {
        bool had_result = false;
        for (const HeldFolder& h : f.locked)
            had_result = had_result || (h.dir == p.parent_path() && h.had_result);
        if (!old.empty()) {
            ::unlink(p.c_str());
            std::rename(old.c_str(), p.c_str());
        } else if (had_result) {
            ::unlink(p.c_str());
        }
    }
    f.aside.clear();
    settle_manifests_locked(f); // what this run left (a checkpoint for --resume) is listed
    for (HeldFolder& h : f.locked) {
        ::unlink((h.dir / kLockName).c_str());
        if (h.created.empty())
            continue;
        // Created for a command that wrote nothing: gone again, with its list of nothing.
        std::error_code ec;
        const fs::path list = h.dir / kManifestName;
        if (fs::exists(list, ec) &&
            std::distance(fs::directory_iterator(h.dir, ec), fs::directory_iterator()) == 1)
            fs::remove(list, ec);
        if (!fs::is_empty(h.dir, ec) || ec)
            continue;
        for (const fs::path& p : h.created)
            if (!fs::remove(p, ec)) // stops at the first folder that is not empty
                break;
    }
    release_locks(f.locked);
}

void set_plots_drawn(bool drawn) {
    if (OutputFolders* f = live_folders())
        f->plots_drawn = drawn;
}

bool plots_drawn() {
    const OutputFolders* f = live_folders();
    return !f || f->plots_drawn;
}

CommandOutputs::CommandOutputs() : scope_(std::make_unique<CommandLocal<OutputFolders>::Scope>()) {}

CommandOutputs::~CommandOutputs() {
    abandon_outputs(); // a command that neither finished nor abandoned leaves no temporaries
}

} // namespace grains
