#pragma once
// The life of an output folder: one writer at a time, and a result replaced, never deleted
// first. A command locks its --out before any work (an advisory flock on DIR/.grains-lock that
// dies with the process); from open_out_dir on, every file it commits there waits as a
// temporary beside its final name; only when the command has succeeded are they renamed into
// place, then the files grains writes that this run did not are removed, then the plots drawn.
// A failure at any point removes the temporaries and leaves the previous result as it was.
#include <memory>
#include <string>
#include <vector>

#include "protocols/command_local.hpp"

namespace grains {

// The folders one command writes: its locks, staged files, set-aside files, deferred plots and
// announced lines. A command holds one CommandOutputs from its start to its end; the functions
// below act on it. Outside a command (a library call) nothing is staged, set aside, announced
// or drawn, files go into place at once, and taking a lock or staging a folder is refused
// (std::logic_error). Its end abandons what neither finish_outputs nor abandon_outputs took.
struct OutputFolders;
class CommandOutputs {
  public:
    CommandOutputs();
    ~CommandOutputs();
    CommandOutputs(const CommandOutputs&) = delete;
    CommandOutputs& operator=(const CommandOutputs&) = delete;

  private:
    std::unique_ptr<CommandLocal<OutputFolders>::Scope> scope_;
};

// Whether the command's plots are drawn (false: --no-plot, the data only; the plot command is
// printed instead). Outside a command: true.
void set_plots_drawn(bool drawn);
bool plots_drawn();

// What shows that DIR holds the result of another command than the one whose own files are
// `own` (its CSV and its checkpoint, e.g. sweep.csv and sweep_checkpoint.json): a figure's
// summary.json, or, when none of `own` is there, the first file grains writes that DIR holds.
// "" when DIR does not exist, holds only the user's files, or holds that command's result (an
// interrupted one's summary.json names its checkpoint).
std::string other_commands_result(const std::string& dir, const std::vector<std::string>& own);

// DIR/summary.json reads as a result that is not marked interrupted ("status": "interrupted"
// or, from `run`, "interrupted": true). Missing or unreadable: not finished.
bool holds_finished_summary(const std::string& dir);

// An unfinished run that another command keeps in DIR, its work waiting for `--resume`: a
// part checkpoint grains wrote (crystallize_, sweep_, figure_, convergence_ or
// vacf_checkpoint.json, a JSON object naming its format) other than `own_checkpoint`, with no
// summary.json or one marked interrupted. The checkpoint's name,
// or "" when there is none.
std::string unfinished_run_of_another(const std::string& dir, const std::string& own_checkpoint);

// A line said on stderr when DIR first receives a file (a checkpoint, or open_out_dir), not
// when it is locked: the default folder is named once the command's input has passed its checks
// and work starts.
void announce_folder(const std::string& dir, const std::string& line);
// DIR is about to receive this run's first file (a checkpoint): its announced line, if any.
void folder_in_use(const std::string& dir);

// Creates DIR if needed and takes its lock for the rest of the command (again for a folder
// this command holds: nothing). A folder another process holds is refused at once with an
// OutputError naming the folder and the holder's PID. Does nothing where this process writes
// no outputs (MPI ranks other than 0).
void lock_out_dir(const std::string& dir);

// From now on, files committed into DIR wait for finish_outputs (open_out_dir calls this).
void stage_out_dir(const std::string& dir);

// AtomicFile's hook: keeps `tmp` for `final` until finish_outputs when `final` lies in a staged
// folder (true), else records it as written (false: the caller renames it now).
bool stage_file(const std::string& tmp, const std::string& final);

// A file already there that is part of this run's result (a resumed crystallisation's
// finished trajectories): clearing the folder keeps it, and it is listed as grains'.
void keep_output(const std::string& path);

// A file the command reads (nkk's configuration): clearing the folder keeps it, and whether it
// is listed as grains' stays as it was.
void keep_input(const std::string& path);

// A file this run renames into place now, outside the staging (a checkpoint written in place):
// a user's file of its name is kept as NAME.yours first, and the name is listed as grains'
// before the file appears, so that a run killed at any point leaves it grains'.
void place_in_place(const std::string& path);

// A file this run rewrites in place as it goes (a fresh crystallisation's checkpoint): the one
// there now is set aside as NAME.previous.EXT, and a failure (abandon_outputs) puts it back over
// what this run wrote (where there was none, this run's file goes if the folder held another
// result, and stays for --resume if it held none); success (finish_outputs) removes it. An
// interrupted or killed run leaves it beside its own, for the user to restore.
void replace_in_place(const std::string& path);

// A plot drawn (scripts/plot.py KIND DIR) once the staged files are in place.
void defer_plot(const std::string& kind, const std::string& dir);

// The command has a result: renames the staged files into place, removes from each staged
// folder grains' files that this run did not write and temporaries of processes that have
// ended (never a live process's), then draws the deferred plots; in a folder a plot is drawn
// into, old PNG and SVG files the plot did not rewrite are removed after it. Each removal is
// named on stderr. OutputError if a rename fails.
void finish_outputs();

// The command failed: removes the staged temporaries (the previous result stays) and a folder
// this process created that holds nothing else.
void abandon_outputs();

} // namespace grains
