#pragma once
// The checkpoint of `grains crystallize`: DIR/crystallize_checkpoint.json, rewritten atomically
// after finished initial conditions and rounds of umbrella sampling (as often as 5% of the run
// allows: see save_finished), holding the
// finished results and the in-progress rounds' states. `--resume DIR` continues from it and gives
// what an uninterrupted run gives (every trajectory restarts from a stored configuration the
// uninterrupted run also restarted from); a checkpoint of another scene or seed is refused.
// Under MPI each rank writes what its initial conditions did (rank 0 to the file above, rank R
// to crystallize_checkpoint.rank-R.json); a resume on any number of ranks merges the files.
#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocols/scene.hpp"

namespace grains {

// Where the checkpoint lives: `grains crystallize` keeps one in its --out folder; sweeps and
// figures keep theirs under their own names (part_checkpoint.hpp), in the same format with
// their parts (points, curves) where a crystallisation has initial conditions.
struct CheckpointOptions {
    std::string dir; // empty: no checkpoint
    bool resume = false;
    std::string file = "crystallize_checkpoint.json"; // rank R's: STEM.rank-R.json
    std::string format = "grains crystallize checkpoint 2";
    std::string part = "initial condition"; // what the entries are, for messages
};

// What identifies a run: the resolved scene (every key after the file, the --set overrides in
// any order and the defaults), kept whole so a refused resume names the keys that differ; the
// scene's source is recorded, not compared.
nlohmann::json crystallize_fingerprint(const Scene& sc);
// The same over any resolved description of a run (a scene with a command's own choices).
nlohmann::json fingerprint_of(const std::string& source, nlohmann::json resolved);

// The checksum over a checkpoint's content (fingerprint, finished and in-progress entries), so
// an edited or damaged file is refused even where every field looks legal.
std::string checkpoint_checksum(const nlohmann::json& checkpoint);

// Checks one entry (finished: a result; else an in-progress state) against the scene; throws
// CheckpointFieldError (crystallize_checkpoint_check.hpp) naming the field.
using CheckpointEntryValidator =
    std::function<void(std::size_t ic, const nlohmann::json& entry, bool finished)>;

class CrystallizeCheckpoint {
  public:
    // Resuming reads the checkpoint, refusing (SceneError, one line naming the file, the
    // initial condition and the field) a missing, damaged or edited one, one of another run
    // (naming the keys that differ), or an entry `check` refuses; `n_ics` bounds the initial
    // conditions. A fresh run removes a stale one.
    CrystallizeCheckpoint(const CheckpointOptions& o, nlohmann::json fingerprint, std::size_t n_ics,
                          const CheckpointEntryValidator& check);
    bool on() const { return !path_.empty(); }
    const std::string& path() const { return path_; }
    // What the resumed checkpoint holds for an initial condition (nullptr: nothing).
    const nlohmann::json* finished(std::size_t ic) const;
    const nlohmann::json* in_progress(std::size_t ic) const;
    std::size_t resumed_finished() const { return loaded_finished_.size(); }
    // Wall time the earlier runs of a resumed result spent (until their last save), so that a
    // result's cost counts every run; 0 for a fresh run.
    double earlier_seconds() const { return earlier_seconds_; }
    // Thread-safe; each rewrites the whole file atomically, at once while the writes have taken
    // at most 5% of the run (and 50 ms besides): a large checkpoint of fast points (30 MB for
    // 10000) is rewritten every twenty times its write's length, not after each point (that
    // cost grew as the square of the points); a save then is written by a later one, by flush()
    // or by keep_files(). A run killed outright (SIGKILL) loses at most the parts since the last
    // write; an interrupt flushes first.
    void save_finished(std::size_t ic, const nlohmann::json& result);
    void save_progress(std::size_t ic, const nlohmann::json& state);
    void flush();
    std::size_t writes() const { return writes_; } // files written so far (tests)
    ~CrystallizeCheckpoint();
    // For an interrupt: the saves not yet written are written, every later save is written at
    // once, and what the file holds is returned (a failed write: what the last whole one holds),
    // so a summary never lists a part a resume would not find.
    std::map<std::size_t, nlohmann::json> finished_on_disk();
    // The finished parts the last whole write holds.
    std::size_t written_finished() {
        std::lock_guard<std::mutex> lock(mu_);
        return written_.size();
    }
    // After the run (rank 0): the checkpoint, flushed, and the files present are this run's
    // output, kept when the folder is cleared of other commands' files.
    void keep_files();

  private:
    void write_locked(bool now = false);
    void flush_locked(); // what is saved and not yet written, written (mu_ held)
    std::string rank_file(int rank) const;
    std::vector<std::string> checkpoint_files() const; // rank 0's first, those present
    nlohmann::json read_checkpoint(const std::string& dir, const std::string& path,
                                   std::size_t n_ics, const CheckpointEntryValidator& check) const;

    std::string dir_, path_, write_path_; // write_path_: this rank's file
    std::string rank_prefix_, format_, part_;
    nlohmann::json fingerprint_;
    std::map<std::size_t, nlohmann::json> loaded_finished_, loaded_progress_;
    std::mutex mu_;
    std::map<std::size_t, nlohmann::json> finished_, progress_;
    double earlier_seconds_ = 0.0;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
    std::chrono::steady_clock::time_point last_write_{}; // epoch: nothing written yet
    double write_seconds_ = 0.0;                         // what the last write took
    double write_total_seconds_ = 0.0;                   // what every write took
    std::size_t writes_ = 0;
    std::vector<std::size_t> written_; // the finished parts of the last whole write
    bool immediate_ = false;           // an interrupt began: every save is written at once
    bool unwritten_ = false;           // saves since the last write
};

} // namespace grains
