#pragma once
// Output writers: summary.json, CSVs, extended-XYZ trajectories, progress on
// stderr. Every file is written all or nothing (AtomicFile); an output folder is checked before
// any work (check_out_dir) and cleared of grains' own stale files before writing (open_out_dir).
#include <chrono>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "protocols/errors.hpp"
#include "state.hpp"

namespace grains {

nlohmann::json toml_to_json(const toml::table& t);

// Under mpirun only rank 0 writes (partition::is_root()): on the other ranks the writers below
// (CSV, JSON and configuration files, open_out_dir, plot) do nothing. AtomicFile always writes.

// A file written all or nothing: the bytes go to a temporary name in the same folder, and
// commit() renames it into place only after every write, the flush, fsync and close succeeded.
// Any failure throws OutputError naming the final path; an uncommitted file's temporary is
// removed, so no partial file ever appears under the final name.
// In a folder opened with open_out_dir the committed temporary waits for finish_outputs
// (output_folder.hpp) unless the file is written in place (a checkpoint).
class AtomicFile {
  public:
    enum class Commit { staged, in_place };
    explicit AtomicFile(std::string path, Commit mode = Commit::staged);
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;
    ~AtomicFile();
    void write(std::string_view bytes);
    void commit();
    const std::string& path() const { return path_; }
    const std::string& temp_path() const { return tmp_; }

  private:
    [[noreturn]] void fail(const char* what, int err);
    std::string path_, tmp_;
    std::FILE* f_ = nullptr;
    Commit mode_;
};

// Plain CSV: a header line, then rows of numbers at full precision.
void write_csv(const std::string& path, const std::string& header,
               const std::vector<std::vector<double>>& rows);
// A CSV of cells already written as text (numbers as csv_number writes them); cells must hold no
// comma, quote or newline.
void write_csv(const std::string& path, const std::string& header,
               const std::vector<std::vector<std::string>>& rows);
// A number as write_csv writes it: the shortest text that reads back as the same double
// ("0.1"), a whole number below 2^53 whole ("100000"), "nan" for a NaN.
std::string csv_number(double v);
void write_json(const std::string& path, const nlohmann::json& j);
// DIR/summary.json with the run's timing breakdown so far under "timing" (run_timing.hpp) and
// "status": "finished", unless j says "interrupted".
void write_summary(const std::string& dir, nlohmann::json j);

// Draws DIR's data as PNG with scripts/plot.py KIND DIR once the command's files are in place
// (finish_outputs); draw_plot runs it now (an argument vector, no shell). A missing interpreter
// or a failing script is a warning on stderr with the reason.
void plot(const std::string& kind, const std::string& dir);
void draw_plot(const std::string& kind, const std::string& dir);
// --no-plot (set_plots_drawn, output_folder.hpp): draw_plot draws nothing and prints the
// command that draws it later instead (a sub-second sweep spends its time in matplotlib).
// The command line that draws it (for messages).
std::string plot_command(const std::string& kind, const std::string& dir);

// An argument as a POSIX shell reads it back: bare when it holds only safe bytes, else quoted
// (for the commands grains prints, never runs).
std::string shell_word(const std::string& s);

// Refuses, before any work, an --out that is empty, an existing non-folder, or a place where
// nothing can be created (probed by creating and removing a file). Creates nothing.
void check_out_dir(const std::string& dir);
// The names grains writes into an output folder (data, summaries, PNGs, trajectories,
// checkpoints), and the same as a test on one name (numbered files of any number included).
std::vector<std::string> owned_output_names();
bool is_owned_output(const std::string& name);
// The start of every temporary's name (.grains-tmp-PID-...).
const char* temp_prefix();
// Checks and locks DIR (creating it) and stages what is written there: when the command ends
// well, its files replace the previous run's and grains' other files are removed, so a reused
// folder holds only this command's outputs beside the user's files (output_folder.hpp).
void open_out_dir(const std::string& dir);

// Extended XYZ frames that OVITO reads: species (S light / L heavy), position, radius, mass.
// Streamed to a temporary; commit() puts the whole file in place.
class XyzWriter {
  public:
    explicit XyzWriter(const std::string& path);
    // `temperature`: the frame's, where the caller measured it (a sample's own); NaN: the
    // kinetic temperature of st, momentum fixed in a fully periodic box.
    void write(const State& st, double time, double mass_split,
               double temperature = std::numeric_limits<double>::quiet_NaN());
    void commit() { file_.commit(); }
    long frames() const { return frames_; }
    const std::string& temp_path() const { return file_.temp_path(); }

  private:
    AtomicFile file_;
    long frames_ = 0;
};

// The pbc="X Y Z" field of an extended-XYZ header for a box (z is never periodic).
std::string xyz_pbc(const Box& box);

} // namespace grains
