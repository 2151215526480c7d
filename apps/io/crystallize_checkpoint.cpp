#include "io/crystallize_checkpoint.hpp"
#include "io/content_hash.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "io/crystallize_checkpoint_check.hpp"
#include "io/output.hpp"
#include "io/output_folder.hpp"
#include "io/scene_schema.hpp"
#include "parallel/partition.hpp"
#include "protocols/number_text.hpp"

namespace grains {

namespace {

// A fresh run over an interrupted one of the same command: its finished parts are set aside,
// not lost, and the line says how to keep them instead.
void say_set_aside(const std::string& path, const CheckpointOptions& o) {
    std::ifstream in(path);
    if (!in)
        return;
    const nlohmann::json c = nlohmann::json::parse(in, nullptr, false);
    if (!c.is_object() || !c.contains("finished") || !c["finished"].is_object() ||
        c["finished"].empty())
        return;
    const std::filesystem::path p(path);
    // A finished result keeps its checkpoint beside it: that run is not interrupted, and the
    // rerun replaces it (naming the files it removes), so nothing is said here.
    if (holds_finished_summary(p.parent_path().string()))
        return;
    std::fprintf(stderr,
                 "%s: holds an interrupted run of this command (%zu %s%s finished); starting "
                 "afresh, its checkpoint set aside as %s%s until this run succeeds (to continue "
                 "it instead, stop this one and add --resume %s)\n",
                 o.dir.c_str(), c["finished"].size(), o.part.c_str(),
                 c["finished"].size() == 1 ? "" : "s", p.stem().string().c_str(), ".previous.json",
                 o.dir.c_str());
}

// "key = value" of every leaf of a resolved scene, by dotted key.
void flatten(const nlohmann::json& j, const std::string& at,
             std::map<std::string, std::string>& out) {
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it)
            flatten(it.value(), at.empty() ? it.key() : at + "." + it.key(), out);
        return;
    }
    // A number as its shortest text: 59000.0 (a float) and 5000 (an integer) read as values,
    // 1e5 and 100000 alike; an integer as itself (as a double, 2^53 + 1 would read as 2^53).
    out[at] = j.is_number_float() ? exact_number_text(j.get<double>()) : j.dump();
}

// The keys two resolved scenes set differently, as "key: A in the checkpoint, B now".
std::string differing_keys(const nlohmann::json& theirs, const nlohmann::json& ours) {
    std::map<std::string, std::string> a, b;
    flatten(theirs, "", a);
    flatten(ours, "", b);
    std::string out;
    int shown = 0, n = 0;
    auto add = [&](const std::string& key, const std::string& x, const std::string& y) {
        ++n;
        if (shown++ < 6)
            out += (out.empty() ? "" : "; ") + key + ": " + x + " in the checkpoint, " + y + " now";
    };
    for (const auto& [k, v] : a) {
        const auto it = b.find(k);
        if (it == b.end())
            add(k, v, "unset");
        else if (it->second != v)
            add(k, v, it->second);
    }
    for (const auto& [k, v] : b)
        if (!a.count(k))
            add(k, "unset", v);
    if (n > shown)
        out += " and " + std::to_string(n - 6) + " more";
    return out.empty() ? "the scene hashes differ" : out;
}

} // namespace

std::string checkpoint_checksum(const nlohmann::json& j) {
    const nlohmann::json content = {{"fingerprint", j.value("fingerprint", nlohmann::json())},
                                    {"finished", j.value("finished", nlohmann::json())},
                                    {"in_progress", j.value("in_progress", nlohmann::json())}};
    return hex64(fnv1a(content.dump()));
}

// Numbers as doubles where that is exact (200 and 200.0 are one value; a 64-bit seed stays whole).
void normalise_numbers(nlohmann::json& j) {
    if (j.is_structured()) {
        for (auto& v : j)
            normalise_numbers(v);
    } else if (j.is_number_integer()) {
        // Up to 2^53 every integer is a double; 2^53 + 1 would round to 2^53, another seed.
        const double d = j.get<double>();
        const bool exact = j.is_number_unsigned()
                               ? static_cast<std::uint64_t>(d) == j.get<std::uint64_t>()
                               : static_cast<std::int64_t>(d) == j.get<std::int64_t>();
        if (std::abs(d) <= 9007199254740992.0 && exact)
            j = d;
    }
}

nlohmann::json crystallize_fingerprint(const Scene& sc) {
    return fingerprint_of(sc.source, toml_to_json(sc.resolved));
}

nlohmann::json fingerprint_of(const std::string& source, nlohmann::json resolved) {
    nlohmann::json same = resolved; // what the hash compares; the scene is kept as written
    normalise_numbers(same);
    const std::string hash = hex64(fnv1a(same.dump()));
    return {{"scene", source}, {"resolved_scene", std::move(resolved)}, {"resolved_hash", hash}};
}

CrystallizeCheckpoint::CrystallizeCheckpoint(const CheckpointOptions& o, nlohmann::json fp,
                                             std::size_t n_ics,
                                             const CheckpointEntryValidator& check)
    : fingerprint_(std::move(fp)) {
    if (o.dir.empty())
        return;
    dir_ = o.dir;
    path_ = (std::filesystem::path(o.dir) / o.file).string();
    rank_prefix_ = std::filesystem::path(o.file).stem().string() + ".rank-";
    format_ = o.format;
    part_ = o.part;
    write_path_ = partition::is_root() ? path_ : rank_file(partition::rank());
    if (!o.resume) {
        // An earlier run's checkpoints are set aside, not removed: a failure puts them back.
        if (partition::is_root()) {
            folder_in_use(o.dir);
            say_set_aside(path_, o);
            std::error_code ec;
            std::filesystem::create_directories(o.dir, ec);
            for (const std::string& f : checkpoint_files())
                replace_in_place(f);
            replace_in_place(path_);
        }
        partition::barrier();
        if (!partition::is_root())
            replace_in_place(write_path_);
        // An empty checkpoint at once: a run interrupted before its first initial condition
        // finishes resumes (from the start) as the interrupt notice says.
        if (partition::is_root()) {
            std::lock_guard<std::mutex> lock(mu_);
            write_locked();
        }
        return;
    }
    // Rank 0's file holds everything but what the other ranks finished or advanced since the
    // last resume, which their own files hold (newer, and no initial condition in two of them).
    const std::vector<std::string> files = checkpoint_files();
    if (files.empty()) {
        // A folder of another command's result is named as such: "a run stopped before it
        // wrote one starts again" invited a fresh run into someone else's folder.
        // The command's own files: its checkpoint and its CSV (crystallize.csv, sweep.csv).
        std::string csv = o.file;
        if (const std::size_t at = csv.rfind("_checkpoint.json"); at != std::string::npos)
            csv = csv.substr(0, at) + ".csv";
        const std::string other = other_commands_result(o.dir, {o.file, csv});
        // A figure's summary may be this figure's own: said only of another command's files.
        if (!other.empty() && other.rfind("summary.json of figure", 0) != 0)
            throw SceneError("--resume " + o.dir +
                             ": that folder holds another command's result (" + other +
                             "), not this command's checkpoint " + o.file +
                             ": give the folder of the run to continue");
        throw SceneError("--resume " + o.dir + ": there is no checkpoint " + path_ +
                         " (a run stopped before it wrote one starts again without --resume)");
    }
    for (const std::string& f : files) {
        const nlohmann::json j = read_checkpoint(o.dir, f, n_ics, check);
        for (auto it = j["finished"].begin(); it != j["finished"].end(); ++it)
            loaded_finished_[std::stoul(it.key())] = it.value();
        for (auto it = j["in_progress"].begin(); it != j["in_progress"].end(); ++it)
            loaded_progress_[std::stoul(it.key())] = it.value();
        // Outside the checksum: a run-time record, not part of the result.
        if (j.contains("elapsed_seconds") && j["elapsed_seconds"].is_number() &&
            j["elapsed_seconds"].get<double>() >= 0.0 && j["elapsed_seconds"].get<double>() < 1e9)
            earlier_seconds_ = std::max(earlier_seconds_, j["elapsed_seconds"].get<double>());
    }
    for (const auto& [ic, r] : loaded_finished_)
        loaded_progress_.erase(ic);
    partition::barrier(); // every rank has read the files
    finished_ = loaded_finished_;
    progress_ = loaded_progress_;
    if (partition::is_root() && files.size() > 1) { // one file again, then the ranks' own
        write_locked();
        std::error_code ec;
        for (const std::string& f : files)
            if (f != path_)
                std::filesystem::remove(f, ec);
    }
    if (!partition::is_root()) { // the other ranks' files hold only what they do
        finished_.clear();
        progress_.clear();
    }
    partition::barrier();
}

std::string CrystallizeCheckpoint::rank_file(int rank) const {
    return (std::filesystem::path(dir_) / (rank_prefix_ + std::to_string(rank) + ".json")).string();
}

std::vector<std::string> CrystallizeCheckpoint::checkpoint_files() const {
    std::vector<std::string> files;
    std::error_code ec;
    if (std::filesystem::exists(path_, ec))
        files.push_back(path_);
    std::vector<std::string> ranks;
    for (std::filesystem::directory_iterator it(dir_, ec), end; !ec && it != end;
         it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.rfind(rank_prefix_, 0) == 0 && it->path().extension() == ".json")
            ranks.push_back(it->path().string());
    }
    std::sort(ranks.begin(), ranks.end());
    files.insert(files.end(), ranks.begin(), ranks.end());
    return files;
}

nlohmann::json CrystallizeCheckpoint::read_checkpoint(const std::string& dir,
                                                      const std::string& path, std::size_t n_ics,
                                                      const CheckpointEntryValidator& check) const {
    const std::string where = "--resume " + dir + ": " + path;
    auto refuse = [&](const std::string& why) { throw SceneError(where + ": " + why); };
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        refuse("not a regular file");
    const auto size = std::filesystem::file_size(path, ec);
    constexpr std::uintmax_t kMaxBytes = std::uintmax_t{1} << 30; // 1 GiB
    if (ec || size > kMaxBytes)
        refuse("larger than the 1 GiB a checkpoint may hold");
    std::ifstream in(path, std::ios::binary);
    if (!in)
        refuse("cannot be read");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // The JSON reader ends at a NUL byte: text past one would go unread, and unchecked.
    if (const auto nul = text.find('\0'); nul != std::string::npos)
        refuse("not a checkpoint: a NUL byte at byte " + std::to_string(nul));
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        const bool non_finite =
            text.find("NaN") != std::string::npos || text.find("nfinity") != std::string::npos;
        refuse("not a checkpoint: not JSON at byte " + std::to_string(e.byte) +
               (non_finite ? " (NaN and infinities are not JSON)" : ""));
    }
    if (!j.is_object() || !j.contains("format") || !j["format"].is_string())
        refuse("not a grains checkpoint (no format)");
    if (j["format"] != format_)
        refuse("a checkpoint in format " + j["format"].dump() + ", this grains reads \"" + format_ +
               "\"; start the run afresh without --resume");
    for (const char* key : {"fingerprint", "finished", "in_progress", "checksum"})
        if (!j.contains(key))
            refuse(std::string("field '") + key + "' is missing");
    for (const char* key : {"fingerprint", "finished", "in_progress"})
        if (!j[key].is_object())
            refuse(std::string("field '") + key + "' must be an object");
    if (!j["checksum"].is_string() || j["checksum"] != checkpoint_checksum(j))
        refuse("its content does not match its checksum: the file was edited or damaged; start "
               "the run afresh without --resume");
    const nlohmann::json& theirs = j["fingerprint"];
    if (!theirs.contains("resolved_hash") || !theirs.contains("resolved_scene"))
        refuse("field 'fingerprint' has no resolved scene");
    if (theirs["resolved_hash"] != fingerprint_.at("resolved_hash"))
        throw SceneError(
            "--resume " + dir +
            ": the checkpoint belongs to another run; the runs (scene and "
            "command) differ in " +
            differing_keys(theirs["resolved_scene"], fingerprint_.at("resolved_scene")));
    for (const char* part : {"finished", "in_progress"}) {
        const bool done = std::string(part) == "finished";
        for (auto it = j[part].begin(); it != j[part].end(); ++it) {
            const std::string& key = it.key();
            // Initial conditions are written as plain decimals: 0, 1, ... (no sign, no zeros).
            const bool decimal = !key.empty() && key.size() <= 18 &&
                                 std::all_of(key.begin(), key.end(),
                                             [](char ch) { return ch >= '0' && ch <= '9'; }) &&
                                 (key == "0" || key[0] != '0');
            if (!decimal || std::stoull(key) >= n_ics)
                refuse(std::string(part) + ": '" + key.substr(0, 40) + "' is not " +
                       (part_ == "initial condition" ? "an " : "a ") + part_ +
                       " of this run (0 to " + std::to_string(n_ics - 1) + ")");
            const std::size_t ic = std::stoul(key);
            try {
                check(ic, it.value(), done);
            } catch (const CheckpointFieldError& e) {
                refuse(std::string(part) + ", " + part_ + " " + key + ": field '" +
                       (e.field.empty() ? std::string(part) : e.field) + "' " + e.what());
            }
        }
    }
    return j;
}

const nlohmann::json* CrystallizeCheckpoint::finished(std::size_t ic) const {
    const auto it = loaded_finished_.find(ic);
    return it == loaded_finished_.end() ? nullptr : &it->second;
}

const nlohmann::json* CrystallizeCheckpoint::in_progress(std::size_t ic) const {
    const auto it = loaded_progress_.find(ic);
    return it == loaded_progress_.end() ? nullptr : &it->second;
}

void CrystallizeCheckpoint::save_finished(std::size_t ic, const nlohmann::json& result) {
    if (!on())
        return;
    std::lock_guard<std::mutex> lock(mu_);
    finished_[ic] = result;
    progress_.erase(ic);
    write_locked();
}

std::map<std::size_t, nlohmann::json> CrystallizeCheckpoint::finished_on_disk() {
    std::lock_guard<std::mutex> lock(mu_);
    immediate_ = true; // from now on each save is written at once: the file keeps up
    try {
        flush_locked();
    } catch (const OutputError&) {
        // What the last whole write holds is what a resume finds.
    }
    std::map<std::size_t, nlohmann::json> all;
    for (const std::size_t i : written_)
        all[i] = finished_.at(i);
    return all;
}

void CrystallizeCheckpoint::save_progress(std::size_t ic, const nlohmann::json& state) {
    if (!on())
        return;
    std::lock_guard<std::mutex> lock(mu_);
    progress_[ic] = state;
    write_locked();
}

void CrystallizeCheckpoint::flush() {
    std::lock_guard<std::mutex> lock(mu_);
    flush_locked();
}

void CrystallizeCheckpoint::flush_locked() {
    if (on() && unwritten_)
        write_locked(true);
}

CrystallizeCheckpoint::~CrystallizeCheckpoint() {
    try {
        flush(); // a command ending by an error keeps what it finished
    } catch (const std::exception&) {
    }
}

void CrystallizeCheckpoint::keep_files() {
    if (!on())
        return;
    flush();
    for (const std::string& f : checkpoint_files())
        keep_output(f);
}

void CrystallizeCheckpoint::write_locked(bool now) {
    unwritten_ = true;
    now = now || immediate_;
    const auto t0 = std::chrono::steady_clock::now();
    // Writing takes at most 5% of the run (and 50 ms besides): a save that would spend more
    // waits for the run to catch up; a small checkpoint is written at every save.
    const double elapsed = std::chrono::duration<double>(t0 - start_).count();
    if (!now && last_write_ != std::chrono::steady_clock::time_point{} &&
        write_total_seconds_ + write_seconds_ > 0.05 * elapsed + 0.05)
        return;
    nlohmann::json j;
    j["format"] = format_;
    j["fingerprint"] = fingerprint_;
    j["finished"] = nlohmann::json::object();
    j["in_progress"] = nlohmann::json::object();
    for (const auto& [ic, r] : finished_)
        j["finished"][std::to_string(ic)] = r;
    for (const auto& [ic, r] : progress_)
        j["in_progress"][std::to_string(ic)] = r;
    j["checksum"] = checkpoint_checksum(j);
    j["elapsed_seconds"] =
        earlier_seconds_ +
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    // In place at once: it is the state a killed run resumes from, not a result to stage.
    AtomicFile f(write_path_, AtomicFile::Commit::in_place);
    f.write(j.dump() + "\n");
    f.commit();
    unwritten_ = false;
    last_write_ = std::chrono::steady_clock::now();
    write_seconds_ = std::chrono::duration<double>(last_write_ - t0).count();
    write_total_seconds_ += write_seconds_;
    ++writes_;
    written_.clear();
    for (const auto& [ic, r] : finished_)
        written_.push_back(ic);
}

} // namespace grains
