#include "crystallize_checkpoint.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "output.hpp"
#include "partition.hpp"

namespace grains {

namespace {

constexpr const char* kFile = "crystallize_checkpoint.json";
constexpr const char* kFormat = "grains crystallize checkpoint 1";
// Under MPI, ranks other than 0 write DIR/crystallize_checkpoint.rank-R.json.
constexpr const char* kRankFilePrefix = "crystallize_checkpoint.rank-";

CheckpointOptions& options() {
    static CheckpointOptions o;
    return o;
}

// FNV-1a: a hash that is the same in every build (std::hash need not be).
std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 1469598103934665603ull) {
    for (unsigned char ch : s) {
        h ^= ch;
        h *= 1099511628211ull;
    }
    return h;
}

std::map<std::size_t, nlohmann::json> by_ic(const nlohmann::json& j) {
    std::map<std::size_t, nlohmann::json> m;
    for (auto it = j.begin(); it != j.end(); ++it)
        m[std::stoul(it.key())] = it.value();
    return m;
}

} // namespace

void set_crystallize_checkpoint(const CheckpointOptions& o) {
    options() = o;
}

CheckpointOptions crystallize_checkpoint_options() {
    return options();
}

nlohmann::json crystallize_fingerprint(const Scene& sc, const std::string& text,
                                       const std::vector<std::string>& sets) {
    std::uint64_t h = fnv1a(text);
    for (const std::string& s : sets)
        h = fnv1a(s + "\n", h);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return {{"scene", sc.source}, {"scene_and_sets_hash", buf}, {"seed", sc.crystallize.seed}};
}

CrystallizeCheckpoint::CrystallizeCheckpoint(const CheckpointOptions& o, nlohmann::json fp)
    : fingerprint_(std::move(fp)) {
    if (o.dir.empty())
        return;
    dir_ = o.dir;
    path_ = (std::filesystem::path(o.dir) / kFile).string();
    write_path_ = partition::is_root() ? path_ : rank_file(partition::rank());
    if (!o.resume) {
        if (partition::is_root()) { // stale checkpoints of an earlier run, before any is written
            std::error_code ec;
            std::filesystem::create_directories(o.dir, ec);
            for (const std::string& f : checkpoint_files())
                std::filesystem::remove(f, ec);
        }
        partition::barrier();
        return;
    }
    // Rank 0's file holds everything but what the other ranks finished or advanced since the
    // last resume, which their own files hold (newer, and no initial condition in two of them).
    const std::vector<std::string> files = checkpoint_files();
    if (files.empty())
        throw SceneError("--resume " + o.dir + ": there is no checkpoint " + path_);
    for (const std::string& f : files) {
        const nlohmann::json j = read_checkpoint(o.dir, f);
        for (auto& [ic, r] : by_ic(j.at("finished")))
            loaded_finished_[ic] = r;
        for (auto& [ic, r] : by_ic(j.at("in_progress")))
            loaded_progress_[ic] = r;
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
    return (std::filesystem::path(dir_) / (kRankFilePrefix + std::to_string(rank) + ".json"))
        .string();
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
        if (name.rfind(kRankFilePrefix, 0) == 0 && it->path().extension() == ".json")
            ranks.push_back(it->path().string());
    }
    std::sort(ranks.begin(), ranks.end());
    files.insert(files.end(), ranks.begin(), ranks.end());
    return files;
}

nlohmann::json CrystallizeCheckpoint::read_checkpoint(const std::string& dir,
                                                      const std::string& path) const {
    std::ifstream in(path);
    if (!in)
        throw SceneError("--resume " + dir + ": there is no checkpoint " + path);
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        throw SceneError("--resume " + dir + ": " + path + " is not a checkpoint: " + e.what());
    }
    if (j.value("format", "") != kFormat)
        throw SceneError("--resume " + dir + ": " + path + " is not a checkpoint of this grains");
    const nlohmann::json& theirs = j.at("fingerprint");
    auto refuse = [&](const std::string& what, const nlohmann::json& a, const nlohmann::json& b) {
        throw SceneError("--resume " + dir + ": the checkpoint belongs to another run: " + what +
                         " is " + a.dump() + " there, " + b.dump() + " here");
    };
    if (theirs.at("seed") != fingerprint_.at("seed"))
        refuse("crystallize.seed", theirs.at("seed"), fingerprint_.at("seed"));
    // The scene's path is recorded, not compared: the same text reached by another path (relative
    // or absolute, or a copy) is the same run; the hash below compares what matters.
    if (theirs.at("scene_and_sets_hash") != fingerprint_.at("scene_and_sets_hash"))
        refuse("the hash of the scene text and --set overrides", theirs.at("scene_and_sets_hash"),
               fingerprint_.at("scene_and_sets_hash"));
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

void CrystallizeCheckpoint::save_progress(std::size_t ic, const nlohmann::json& state) {
    if (!on())
        return;
    std::lock_guard<std::mutex> lock(mu_);
    progress_[ic] = state;
    write_locked();
}

void CrystallizeCheckpoint::write_locked() {
    nlohmann::json j;
    j["format"] = kFormat;
    j["fingerprint"] = fingerprint_;
    j["finished"] = nlohmann::json::object();
    j["in_progress"] = nlohmann::json::object();
    for (const auto& [ic, r] : finished_)
        j["finished"][std::to_string(ic)] = r;
    for (const auto& [ic, r] : progress_)
        j["in_progress"][std::to_string(ic)] = r;
    AtomicFile f(write_path_);
    f.write(j.dump() + "\n");
    f.commit();
}

} // namespace grains
