#include "io/output.hpp"
#include "parallel/run_timing.hpp"
#include "protocols/number_text.hpp"
#include "protocols/progress_shown.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <iomanip>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "io/configuration_file.hpp"
#include "io/data_dir.hpp"
#include "io/output_folder.hpp"
#include "parallel/partition.hpp"
#include "protocols/knobbed_mixture.hpp"

extern char** environ;

namespace grains {

namespace fs = std::filesystem;

namespace {
nlohmann::json node_to_json(const toml::node& n) {
    if (const auto* t = n.as_table())
        return toml_to_json(*t);
    if (const auto* a = n.as_array()) {
        nlohmann::json j = nlohmann::json::array();
        for (const auto& e : *a)
            j.push_back(node_to_json(e));
        return j;
    }
    if (n.is_integer())
        return *n.value<int64_t>();
    if (n.is_floating_point())
        return *n.value<double>();
    if (n.is_boolean())
        return *n.value<bool>();
    if (n.is_string())
        return *n.value<std::string>();
    return nullptr;
}

// Temporaries start with this, so finish_outputs can sweep up those a killed process left.
constexpr const char* kTempPrefix = ".grains-tmp-";

std::string quoted(const std::string& s) {
    return "'" + s + "'";
}

// Creates a new file beside `path` with a unique hidden name (mode 0666 less the umask).
int create_temp_beside(const std::string& path, std::string& tmp) {
    static std::atomic<unsigned long> counter{0};
    const fs::path p(path);
    for (int attempt = 0; attempt < 100; ++attempt) {
        const std::string name = std::string(kTempPrefix) + std::to_string(::getpid()) + "-" +
                                 std::to_string(counter++) + "-" + p.filename().string();
        tmp = (p.parent_path() / name).string();
        const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0)
            return fd;
        if (errno != EEXIST)
            break;
    }
    const int err = errno;
    tmp.clear(); // never names a file we did not create
    errno = err;
    return -1;
}
} // namespace

nlohmann::json toml_to_json(const toml::table& t) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, v] : t)
        j[std::string(k.str())] = node_to_json(v);
    return j;
}

const char* temp_prefix() {
    return kTempPrefix;
}

AtomicFile::AtomicFile(std::string path, Commit mode) : path_(std::move(path)), mode_(mode) {
    const int fd = create_temp_beside(path_, tmp_);
    if (fd < 0)
        fail("cannot create", errno);
    f_ = ::fdopen(fd, "w");
    if (!f_) {
        const int err = errno;
        ::close(fd);
        fail("cannot open", err);
    }
    std::setvbuf(f_, nullptr, _IOFBF, 1 << 16);
}

AtomicFile::~AtomicFile() {
    if (f_)
        std::fclose(f_);
    if (!tmp_.empty())
        ::unlink(tmp_.c_str());
}

void AtomicFile::fail(const char* what, int err) {
    if (f_)
        std::fclose(f_);
    f_ = nullptr;
    if (!tmp_.empty())
        ::unlink(tmp_.c_str());
    tmp_.clear();
    throw OutputError(std::string(what) + " " + path_ + ": " + std::strerror(err ? err : EIO));
}

void AtomicFile::write(std::string_view bytes) {
    if (!f_)
        throw OutputError("cannot write " + path_ + ": the file is already closed");
    if (std::fwrite(bytes.data(), 1, bytes.size(), f_) != bytes.size())
        fail("cannot write", errno);
}

void AtomicFile::commit() {
    if (!f_)
        throw OutputError("cannot write " + path_ + ": the file is already closed");
    if (std::fflush(f_) != 0 || std::ferror(f_))
        fail("cannot write", errno);
    if (::fsync(::fileno(f_)) != 0)
        fail("cannot write", errno);
    std::FILE* f = f_;
    f_ = nullptr;
    if (std::fclose(f) != 0)
        fail("cannot write", errno);
    if (mode_ == Commit::in_place) {
        place_in_place(path_);
    } else if (stage_file(tmp_, path_)) {
        tmp_.clear(); // finish_outputs renames it, abandon_outputs removes it
        return;
    }
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
        fail("cannot rename into place", errno);
    tmp_.clear();
}

namespace {

// The one CSV writer: header, rows of cells put by `put`, the file whole or not at all.
template <class Cell, class Put>
void write_rows(const std::string& path, const std::string& header,
                const std::vector<std::vector<Cell>>& rows, Put put) {
    if (!partition::is_root())
        return;
    PhaseTimer timer(AppPhase::output);
    std::string out = header + "\n";
    for (const auto& r : rows) {
        for (std::size_t c = 0; c < r.size(); ++c) {
            if (c)
                out += ',';
            put(out, r[c]);
        }
        out += '\n';
    }
    AtomicFile f(path);
    f.write(out);
    f.commit();
}

// The shortest text that reads back as the same double (0.1, not 0.10000000000000001; as the
// JSON files write it), whole numbers whole (100000, not 1e+05); "nan", "inf", "-inf" as such.
void put_number(std::string& out, double v) {
    out += exact_number_text(v);
}

} // namespace

void write_csv(const std::string& path, const std::string& header,
               const std::vector<std::vector<double>>& rows) {
    write_rows(path, header, rows, put_number);
}

void write_csv(const std::string& path, const std::string& header,
               const std::vector<std::vector<std::string>>& rows) {
    write_rows(path, header, rows, [](std::string& out, const std::string& c) { out += c; });
}

std::string csv_number(double v) {
    std::string s;
    put_number(s, v);
    return s;
}

void write_json(const std::string& path, const nlohmann::json& j) {
    if (!partition::is_root())
        return;
    PhaseTimer timer(AppPhase::output);
    AtomicFile f(path);
    f.write(j.dump(2) + "\n");
    f.commit();
}

void write_summary(const std::string& dir, nlohmann::json j) {
    // Every summary says whether its run ended: "interrupted" (its checkpoint resumes it) or
    // "finished" (failed parts, where a sweep has them, are named in it).
    if (!j.contains("status"))
        j["status"] = j.value("interrupted", false) ? "interrupted" : "finished";
    j["timing"] = timing_json();
    write_json(dir + "/summary.json", j);
}

void plot(const std::string& kind, const std::string& dir) {
    if (partition::is_root())
        defer_plot(kind, dir);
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

namespace {
// Debian's interpreter carries Debian's matplotlib (scripts/setup installs it); a python3
// earlier on PATH (pyenv, venv) may not.
std::string plot_interpreter() {
    return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}
std::string plot_script() {
    return (data_dir() / "scripts" / "plot.py").string();
}
} // namespace

std::string plot_command(const std::string& kind, const std::string& dir) {
    std::string script;
    try {
        script = shell_word(plot_script());
    } catch (const std::runtime_error&) { // no data beside the binary: the source tree's path
        script = "scripts/plot.py";
    }
    return plot_interpreter() + " " + script + " " + kind + " " + shell_word(dir);
}

void draw_plot(const std::string& kind, const std::string& dir) {
    if (!partition::is_root())
        return;
    PhaseTimer timer(AppPhase::output);
    // The results are whole in place: a figure that cannot be drawn is a warning, never a
    // failed command (a binary copied away from its data, say).
    std::string script;
    try {
        script = plot_script();
    } catch (const std::runtime_error& e) {
        std::fprintf(stderr,
                     "grains: warning: no figure drawn: %s (the data files are written; draw it "
                     "with: %s)\n",
                     e.what(), plot_command(kind, dir).c_str());
        return;
    }
    const std::string py = plot_interpreter();
    if (!plots_drawn()) {
        std::fprintf(stderr, "no figure drawn (--no-plot); to draw it: %s\n",
                     plot_command(kind, dir).c_str());
        return;
    }
    // The folder goes to the script as one argument: no shell ever sees a path.
    std::vector<std::string> args = {py, script, kind, dir};
    std::vector<char*> argv;
    for (std::string& a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    std::fflush(stdout); // keep our lines before the script's
    std::fflush(stderr);
    // Drawing needs no parallel BLAS: numpy's OpenBLAS would start a spinning thread per core
    // (a `--threads 1` figure used 1.5 cores), unless the user chose a count.
    std::vector<std::string> env_text;
    for (char** e = environ; *e != nullptr; ++e)
        env_text.emplace_back(*e);
    for (const char* var : {"OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"})
        if (std::getenv(var) == nullptr)
            env_text.push_back(std::string(var) + "=1");
    // --quiet: the script leaves out its "plot: wrote" lines too (its notes stay).
    if (!progress_shown())
        env_text.emplace_back("GRAINS_QUIET=1");
    std::vector<char*> env;
    for (std::string& e : env_text)
        env.push_back(e.data());
    env.push_back(nullptr);
    // The script's lines ("plot: wrote ...") are progress and notes: onto our stderr, not our
    // stdout, which a reader may have closed (`| head`: the script died of the broken pipe
    // after its PNG, before its SVG).
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, 2, 1);
    pid_t pid = 0;
    const int err = ::posix_spawnp(&pid, py.c_str(), &fa, nullptr, argv.data(), env.data());
    posix_spawn_file_actions_destroy(&fa);
    if (err != 0) {
        std::fprintf(stderr, "grains: warning: no figure drawn: cannot start %s: %s\n", py.c_str(),
                     std::strerror(err));
        return;
    }
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) {
            std::fprintf(stderr, "grains: warning: no figure drawn: waiting for %s: %s\n",
                         script.c_str(), std::strerror(errno));
            return;
        }
    if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
        std::fprintf(stderr,
                     "grains: warning: the figure is not whole: %s %s exited with status %d "
                     "(the data files are written; what it drew may be missing or cut)\n",
                     script.c_str(), kind.c_str(), WEXITSTATUS(status));
    else if (WIFSIGNALED(status))
        std::fprintf(stderr, "grains: warning: no figure drawn: %s %s was killed by signal %d\n",
                     script.c_str(), kind.c_str(), WTERMSIG(status));
}

void check_out_dir(const std::string& dir) {
    if (dir.empty())
        throw OutputError("--out is empty: name the folder to write to, or drop --out (the "
                          "command's --help says what it writes without it)");
    // "--out --set": the option's value swallowed the next option.
    if (dir[0] == '-')
        throw OutputError("--out " + quoted(dir) + " looks like an option; name the folder ./" +
                          dir + " if that is what you mean");
    std::error_code ec;
    const fs::path p(dir);
    // The folder itself if it exists, else its nearest existing ancestor (where it is created).
    fs::path at = p;
    while (!fs::exists(at, ec)) {
        const fs::path up = at.parent_path();
        if (up.empty() || up == at) {
            at = up.empty() ? fs::path(".") : up;
            break;
        }
        at = up;
    }
    if (!fs::is_directory(at, ec)) {
        if (at == p)
            throw OutputError("--out " + quoted(dir) + " is an existing file, not a folder");
        throw OutputError("--out " + quoted(dir) + " cannot be created: " + quoted(at.string()) +
                          " is a file, not a folder");
    }
    std::string probe;
    const int fd = create_temp_beside((at / "probe").string(), probe);
    if (fd < 0) {
        // ENOENT in a folder that exists: a virtual filesystem (/proc, /sys) that takes no
        // files, which strerror would call a missing one.
        const std::string why = errno == ENOENT ? "the filesystem there takes no new files (a "
                                                  "virtual one, such as /proc or /sys)"
                                                : std::string(std::strerror(errno));
        throw OutputError("--out " + quoted(dir) + " is not writable: cannot create a file in " +
                          quoted(at.string()) + ": " + why);
    }
    ::close(fd);
    ::unlink(probe.c_str());
}

std::vector<std::string> owned_output_names() {
    std::vector<std::string> names = {
        "summary.json",    "trajectory.xyz", "last_good.xyz",    "spectrum.csv",
        "spectra.csv",     "sweep.csv",      "fourier_on.csv",   "fourier_off.csv",
        "switch.csv",      "vacf.csv",       "convergence.csv",  "spectrum.png",
        "spectra.png",     "dpdr.png",       "fourier.png",      "sweep.png",
        "vacf.png",        "gain_sweep.png", "gain_curves.png",  "switch.png",
        "convergence.png", "gain_ratio.png", "switch_sweep.png", "gain_ratio_pon.png",
        "band_knobs.csv",  "band_knobs.png", "crystallize.csv",  "crystallize.png"};
    // Every drawing is written as PNG and SVG (scripts/plot.py's save).
    for (std::size_t i = 0, end = names.size(); i < end; ++i)
        if (names[i].ends_with(".png"))
            names.push_back(names[i].substr(0, names[i].size() - 4) + ".svg");
    // The crystallisation figures' data (NkkvsT, Knobs_config).
    for (const char* n : {"crystallize_ensemble.csv", "nkkvst.csv", "snapshots.json",
                          "crystallize_checkpoint.json"})
        names.push_back(n);
    // The finished parts of sweeps and figures (part_checkpoint.hpp).
    for (const char* n : {"sweep_checkpoint.json", "figure_checkpoint.json",
                          "convergence_checkpoint.json", "vacf_checkpoint.json"})
        names.push_back(n);
    for (int i = 0; i < 8; ++i)
        names.push_back("knobs_config_" + std::to_string(i) + ".xyz");
    // The drawing figures' data (Knobs, EigenFreq, ThreePort).
    for (const char* n : {"knob_sites.csv", "snapshot.xyz", "snapshot_contacts.csv", "broken.csv",
                          "broken_timeline.csv"})
        names.push_back(n);
    for (int i = 0; i < 8; ++i)
        for (const char* stem : {"packing_", "outline_"})
            names.push_back(stem + std::to_string(i) + ".xyz");
    for (int i = 0; i < 8; ++i)
        names.push_back("contacts_" + std::to_string(i) + ".csv");
    // Each paper figure draws NAME.png (grains figure NAME).
    std::error_code ec;
    fs::path paper;
    try {
        paper = data_dir() / "scenes" / "paper";
    } catch (const std::runtime_error&) {
        return names; // no paper scenes installed: no NAME.png to clean
    }
    for (fs::directory_iterator it(paper, ec), end; !ec && it != end; it.increment(ec))
        if (it->path().extension() == ".toml") {
            names.push_back(it->path().stem().string() + ".png");
            names.push_back(it->path().stem().string() + ".svg");
        }
    std::sort(names.begin(), names.end());
    names.erase(std::unique(names.begin(), names.end()), names.end());
    return names;
}

bool is_owned_output(const std::string& name) {
    // A checkpoint a fresh run set aside (NAME.previous.json) is the checkpoint's.
    if (const std::size_t at = name.rfind(".previous.json");
        at != std::string::npos && at + 14 == name.size() && at > 0)
        return is_owned_output(name.substr(0, at) + ".json");
    // Numbered files: STEM<digits>SUFFIX, any number of them.
    static const std::pair<const char*, const char*> numbered[] = {
        {"knobs_config_", ".xyz"},
        {"trajectory_", ".xyz"}, // crystallize.trajectory_every: one per initial condition
        {"packing_", ".xyz"},
        {"outline_", ".xyz"},
        {"contacts_", ".csv"},
        {"crystallize_checkpoint.rank-", ".json"},
        {"sweep_checkpoint.rank-", ".json"},
        {"figure_checkpoint.rank-", ".json"},
        {"convergence_checkpoint.rank-", ".json"},
        {"vacf_checkpoint.rank-", ".json"}};
    for (const auto& [stem, suffix] : numbered) {
        const std::string st = stem, su = suffix;
        if (name.size() > st.size() + su.size() && name.rfind(st, 0) == 0 &&
            name.compare(name.size() - su.size(), su.size(), su) == 0 &&
            std::all_of(name.begin() + static_cast<long>(st.size()),
                        name.end() - static_cast<long>(su.size()),
                        [](char c) { return c >= '0' && c <= '9'; }))
            return true;
    }
    static const std::vector<std::string> names = [] {
        std::vector<std::string> v = owned_output_names();
        std::sort(v.begin(), v.end());
        return v;
    }();
    return std::binary_search(names.begin(), names.end(), name);
}

void open_out_dir(const std::string& dir) {
    if (!partition::is_root())
        return;
    check_out_dir(dir);
    lock_out_dir(dir);
    folder_in_use(dir);
    stage_out_dir(dir);
}

std::string xyz_pbc(const Box& box) {
    return std::string(box.periodic_x ? "T" : "F") + (box.periodic_y ? " T" : " F") + " F";
}

XyzWriter::XyzWriter(const std::string& path) : file_(path) {}

void XyzWriter::write(const State& st, double time, double mass_split, double temperature) {
    PhaseTimer timer(AppPhase::output);
    // Each frame a whole configuration in the one dialect grains reads (grains nkk), knobbed
    // bodies as their core with theta and knobs, and the frame's time and kinetic temperature.
    Configuration c = configuration_of(st, mass_split);
    c.time = time;
    c.temperature = std::isnan(temperature)
                        ? kinetic_temperature(st, momentum_fixed(st.box)).temperature
                        : temperature;
    file_.write(format_configuration(c));
    ++frames_;
}

} // namespace grains
