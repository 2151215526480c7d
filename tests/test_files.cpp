// Output files and folders (all or nothing; no shell): hostile paths never
// reach a shell, a full disk is an error with no partial file, --out is checked before any work,
// a reused folder keeps no stale outputs, an interrupted run leaves whole frames and a summary.
// The CLI cases run the built grains binary as a child (fork + execv, no shell).
#include <gtest/gtest.h>

#include "run_binary.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <poll.h>
#include <random>
#include <set>
#include <sstream>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cli/command_context.hpp"
#include "io/output.hpp"

using namespace grains;
namespace fs = std::filesystem;

namespace {

struct ChildResult {
    int status = 0; // as from waitpid
    std::string out, err;
    bool timed_out = false;
    int exit_code() const { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }
};

struct ChildOptions {
    fs::path cwd;                      // empty: the test's own
    long file_size_limit = -1;         // RLIMIT_FSIZE in bytes (SIGXFSZ ignored: EFBIG)
    int signal = 0;                    // sent once signal_when() turns true
    std::function<bool()> signal_when; // polled every 10 ms
    double timeout_seconds = 30.0;     // then SIGKILL, and timed_out is set
    bool sigint_ignored = false;       // started as a script's & job: SIGINT ignored
};

ChildResult run_program(const std::vector<std::string>& args, const ChildOptions& opt = {}) {
    int out_pipe[2], err_pipe[2];
    if (::pipe(out_pipe) != 0 || ::pipe(err_pipe) != 0)
        throw std::runtime_error("pipe failed");
    std::vector<std::string> a = args;
    std::vector<char*> argv;
    for (std::string& s : a)
        argv.push_back(s.data());
    argv.push_back(nullptr);
    const std::string cwd = opt.cwd.string();
    const pid_t pid = ::fork();
    if (pid == 0) { // only async-signal-safe calls until exec
        ::dup2(out_pipe[1], 1);
        ::dup2(err_pipe[1], 2);
        ::close(out_pipe[0]);
        ::close(err_pipe[0]);
        if (!cwd.empty() && ::chdir(cwd.c_str()) != 0)
            ::_exit(126);
        if (opt.file_size_limit >= 0) {
            const rlimit r{static_cast<rlim_t>(opt.file_size_limit),
                           static_cast<rlim_t>(opt.file_size_limit)};
            ::setrlimit(RLIMIT_FSIZE, &r);
            ::signal(SIGXFSZ, SIG_IGN); // kept across exec: writes fail with EFBIG
        }
        if (opt.sigint_ignored)
            ::signal(SIGINT, SIG_IGN); // kept across exec, as a shell's background job has it
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    ::close(out_pipe[1]);
    ::close(err_pipe[1]);
    ChildResult r;
    const auto t0 = std::chrono::steady_clock::now();
    bool sent = false;
    pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
    int open_fds = 2;
    while (open_fds > 0) {
        const double el =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (el > opt.timeout_seconds && !r.timed_out) {
            ::kill(pid, SIGKILL);
            r.timed_out = true;
        }
        if (opt.signal && !sent && opt.signal_when && opt.signal_when()) {
            ::kill(pid, opt.signal);
            sent = true;
        }
        if (::poll(fds, 2, 10) < 0 && errno != EINTR)
            break;
        for (int k = 0; k < 2; ++k) {
            if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP)))
                continue;
            char buf[4096];
            const ssize_t n = ::read(fds[k].fd, buf, sizeof buf);
            if (n > 0) {
                (k == 0 ? r.out : r.err).append(buf, static_cast<std::size_t>(n));
            } else {
                ::close(fds[k].fd);
                fds[k].fd = -1;
                --open_fds;
            }
        }
    }
    ::waitpid(pid, &r.status, 0);
    return r;
}

ChildOptions in_dir(const fs::path& cwd, double timeout_seconds = 30.0) {
    ChildOptions o;
    o.cwd = cwd;
    o.timeout_seconds = timeout_seconds;
    return o;
}

ChildOptions file_size_limit(long bytes) {
    ChildOptions o;
    o.file_size_limit = bytes;
    return o;
}

ChildOptions signal_when(int sig, std::function<bool()> when) {
    ChildOptions o;
    o.signal = sig;
    o.signal_when = std::move(when);
    return o;
}

// GRAINS_TEST_BINARY=/path/to/grains runs these cases against another build (an older one, to
// see them fail); the default is the binary built beside these tests.
ChildResult run_grains(std::vector<std::string> args, const ChildOptions& opt = {}) {
    const char* other = std::getenv("GRAINS_TEST_BINARY");
    args.insert(args.begin(), other && *other ? other : GRAINS_BINARY);
    return run_program(args, opt);
}

// A fresh, empty folder for one test (the pid keeps concurrent ctest runs apart).
fs::path fresh_dir(const std::string& name) {
    const fs::path d =
        fs::temp_directory_path() / ("grains_files_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string read_all(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Names in `dir` that are temporaries (a partial file under any name is a failure).
std::vector<std::string> temporaries_in(const fs::path& dir) {
    std::vector<std::string> t;
    if (fs::is_directory(dir))
        for (const auto& e : fs::directory_iterator(dir))
            if (e.path().filename().string().rfind(".grains-tmp-", 0) == 0)
                t.push_back(e.path().filename().string());
    return t;
}

bool has_matplotlib() {
    if (!fs::exists("/usr/bin/python3"))
        return false;
    const ChildResult r = run_program({"/usr/bin/python3", "-c", "import matplotlib"});
    return r.exit_code() == 0;
}

bool any_file_named(const fs::path& root, const std::string& name) {
    std::error_code ec;
    if (fs::exists(root / name))
        return true;
    for (fs::recursive_directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec))
        if (it->path().filename() == name)
            return true;
    return false;
}

} // namespace

// --- Security: the plot script gets the folder as one argument, never through a shell --------

TEST(Files, HostileOutputPathNeverReachesAShell) {
    const fs::path root = fresh_dir("shell");
    const fs::path cwd = root / "cwd";
    fs::create_directories(cwd);
    const fs::path out = root / "it's a \"dir\" $(touch pwned) `touch pwned`;touch pwned\nline2";
    const ChildResult r = run_grains({"spectrum", "--out", out.string()}, in_dir(cwd));
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_FALSE(any_file_named(root, "pwned")) << "a path reached a shell";
    EXPECT_FALSE(fs::exists(fs::current_path() / "pwned"));
    EXPECT_TRUE(fs::exists(out / "spectrum.csv"));
    EXPECT_TRUE(fs::exists(out / "summary.json"));
    if (has_matplotlib()) {
        EXPECT_TRUE(fs::exists(out / "spectrum.png")) << r.err;
        EXPECT_EQ(r.err.find("no figure drawn"), std::string::npos) << r.err;
    } else {
        EXPECT_NE(r.err.find("warning: no figure drawn"), std::string::npos) << r.err;
    }
    EXPECT_TRUE(temporaries_in(out).empty());
    fs::remove_all(root);
}

// --- A full disk: an error naming the file, and no partial file under any final name ---------

TEST(Files, FullDiskAtSummaryIsAnErrorAndLeavesNoPartialFile) {
    const fs::path out = fresh_dir("full_summary") / "out";
    // spectrum.csv (about 1.3 kB) fits under the limit, summary.json (about 3.4 kB) does not.
    const ChildResult r = run_grains({"spectrum", "--out", out.string()}, file_size_limit(2000));
    EXPECT_EQ(r.exit_code(), 4) << r.err;
    EXPECT_NE(r.err.find("grains: error: cannot write " + (out / "summary.json").string()),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / "summary.json"));
    EXPECT_FALSE(fs::exists(out / "spectrum.png"));
    EXPECT_TRUE(temporaries_in(out).empty());
    // A result is all or nothing: the CSV that was written whole waits with the rest, and goes.
    EXPECT_FALSE(fs::exists(out / "spectrum.csv"));
    fs::remove_all(out.parent_path());
}

TEST(Files, FullDiskAtFirstCsvLeavesNothing) {
    const fs::path out = fresh_dir("full_csv") / "out";
    const ChildResult r = run_grains({"spectrum", "--out", out.string()}, file_size_limit(100));
    EXPECT_EQ(r.exit_code(), 4) << r.err;
    EXPECT_NE(r.err.find("cannot write " + (out / "spectrum.csv").string()), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(out / "spectrum.csv"));
    EXPECT_FALSE(fs::exists(out / "summary.json"));
    EXPECT_TRUE(temporaries_in(out).empty());
    fs::remove_all(out.parent_path());
}

// A sweep whose checkpoint cannot be written part-way is an output error (exit 4) naming the
// file and the command that resumes, not points that "failed" (it was: 24 of 40 points failed,
// exit 1, each with the write error as its reason); the checkpoint written whole is kept.
TEST(Files, ASweepWhoseCheckpointCannotBeWrittenStopsWithTheOutputError) {
    const fs::path out = fresh_dir("full_sweep") / "out";
    const ChildResult r =
        run_grains({"sweep", "--over", "pressure.target", "--values", "0.01:0.2:40", "--no-plot",
                    "--threads", "1", "--out", out.string()},
                   file_size_limit(50 * 1024));
    EXPECT_EQ(r.exit_code(), 4) << r.err;
    EXPECT_NE(r.err.find("grains: error: cannot write " + (out / "sweep_checkpoint.json").string()),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("written before are kept in"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("make room and continue with: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--resume " + out.string()), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("points failed"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / "sweep.csv"));
    const nlohmann::json ck = nlohmann::json::parse(read_all(out / "sweep_checkpoint.json"));
    EXPECT_GE(ck["finished"].size(), 1u);
    EXPECT_TRUE(temporaries_in(out).empty());
    fs::remove_all(out.parent_path());
}

// A figure whose curve cannot be saved is the command's output error too, not a curve "refused"
// (exit 1).
TEST(Files, AFigureWhoseCurveCannotBeSavedStopsWithTheOutputError) {
    const fs::path out = fresh_dir("full_figure") / "out";
    const ChildResult r = run_grains(
        {"figure", "EigenFreq_2", "--no-plot", "--threads", "1", "--out", out.string()},
        file_size_limit(12000)); // the empty checkpoint (3 kB) and a curve or so (5 kB each)
    EXPECT_EQ(r.exit_code(), 4) << r.err;
    EXPECT_NE(r.err.find("cannot write " + (out / "figure_checkpoint.json").string()),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("written before are kept in"), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("refused"), std::string::npos) << r.out;
    fs::remove_all(out.parent_path());
}

TEST(Files, FullDiskDuringTrajectoryStopsTheRunWithNoPartialTrajectory) {
    const fs::path out = fresh_dir("full_xyz") / "out";
    // 512 frames of about 2.5 kB each; the limit is hit part-way through the run.
    const ChildResult r = run_grains({"run", "--set", "run.periods=20", "--set",
                                      "run.trajectory_every=10", "--out", out.string()},
                                     file_size_limit(100000));
    EXPECT_EQ(r.exit_code(), 4) << r.err;
    EXPECT_NE(r.err.find("cannot write " + (out / "trajectory.xyz").string()), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(out / "trajectory.xyz"));
    EXPECT_FALSE(fs::exists(out / "summary.json"));
    EXPECT_TRUE(temporaries_in(out).empty());
    fs::remove_all(out.parent_path());
}

TEST(Files, AtomicFileAppearsOnlyWhenCommitted) {
    const fs::path d = fresh_dir("atomic");
    {
        AtomicFile f((d / "a.txt").string());
        f.write("half");
        EXPECT_FALSE(fs::exists(d / "a.txt"));
    } // destroyed uncommitted: as if never written
    EXPECT_FALSE(fs::exists(d / "a.txt"));
    EXPECT_TRUE(temporaries_in(d).empty());
    {
        AtomicFile f((d / "a.txt").string());
        f.write("whole\n");
        f.commit();
    }
    EXPECT_EQ(read_all(d / "a.txt"), "whole\n");
    try {
        AtomicFile f((d / "missing" / "b.txt").string());
        ADD_FAILURE() << "a file in a missing folder was opened";
    } catch (const OutputError& e) {
        EXPECT_NE(std::string(e.what()).find((d / "missing" / "b.txt").string()), std::string::npos)
            << e.what();
    }
    fs::remove_all(d);
}

// A CSV cell reads back as the very double written, in its shortest text (0.1, not
// 0.10000000000000001), whole numbers whole (100000, not 1e+05): over every kind of double.
TEST(Files, CsvNumbersReadBackExactlyInTheirShortestText) {
    EXPECT_EQ(csv_number(0.1), "0.1");
    EXPECT_EQ(csv_number(100000.0), "100000");
    EXPECT_EQ(csv_number(-3.0), "-3");
    EXPECT_EQ(csv_number(1e-25), "1e-25");
    EXPECT_EQ(csv_number(1e20), "1e+20");
    EXPECT_EQ(csv_number(9007199254740991.0), "9007199254740991");
    EXPECT_EQ(csv_number(std::nan("")), "nan");
    EXPECT_EQ(csv_number(-INFINITY), "-inf");
    std::mt19937_64 g(3);
    for (int i = 0; i < 100000; ++i) {
        // Random bit patterns (every exponent), random whole numbers and random decimals.
        double v = 0.0;
        const std::uint64_t bits = g();
        if (i % 3 == 0)
            std::memcpy(&v, &bits, sizeof v);
        else if (i % 3 == 1)
            v = static_cast<double>(static_cast<std::int64_t>(bits >> (bits % 64)));
        else
            v = static_cast<double>(bits % 100000) / 1000.0;
        if (!std::isfinite(v))
            continue;
        const std::string t = csv_number(v);
        const double back = std::strtod(t.c_str(), nullptr);
        ASSERT_EQ(std::memcmp(&back, &v, sizeof v), 0) << t;
        ASSERT_LE(t.size(), 24u) << t;
    }
}

// --- --out is checked before any work, by every command --------------------------------------

namespace {

struct BadOut {
    const char* name;
    std::vector<std::string> command;
};

// A place the test's user cannot create anything in, or "" when there is none to be had.
std::string unwritable_folder(const fs::path& scratch) {
    if (::geteuid() == 0) {
        // root passes permission bits; sysfs refuses new files even to root.
        const std::string probe = "/sys/grains_probe_file";
        const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
        if (fd >= 0) {
            ::close(fd);
            ::unlink(probe.c_str());
            return "";
        }
        return "/sys/grains_unwritable/out";
    }
    const fs::path ro = scratch / "read_only";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    return (ro / "out").string();
}

void PrintTo(const BadOut& c, std::ostream* os) {
    *os << c.name;
}

class OutFolder : public ::testing::TestWithParam<BadOut> {};

} // namespace

TEST_P(OutFolder, RefusedUpFrontWithOneMessageNamingThePath) {
    const BadOut c = GetParam();
    const fs::path scratch = fresh_dir(std::string("outcheck_") + c.name);
    const fs::path file = scratch / "a_file";
    std::ofstream(file) << "keep me\n";
    const std::string unwritable = unwritable_folder(scratch);
    std::vector<std::pair<std::string, std::string>> outs = {
        {file.string(), file.string()},
        {(file / "sub").string(), file.string()},
        {"", "--out"},
        {"--set", "looks like an option"}}; // "--out --set ...": the value swallowed an option
    if (!unwritable.empty())
        outs.push_back({unwritable, unwritable});
    for (const auto& [out, named] : outs) {
        std::vector<std::string> args = c.command;
        args.insert(args.end(), {"--out", out, "--threads", "1"});
        const auto t0 = std::chrono::steady_clock::now();
        const ChildResult r = run_grains(args, in_dir(scratch, 20.0));
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        EXPECT_EQ(r.exit_code(), 4) << c.name << " --out '" << out << "': " << r.err;
        EXPECT_EQ(r.err.rfind("grains: error: ", 0), 0u) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
        EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
        EXPECT_TRUE(r.out.empty()) << "work was done before the check: " << r.out;
        EXPECT_LT(s, 2.0) << c.name << " ran before checking --out";
    }
    EXPECT_EQ(read_all(file), "keep me\n");
    EXPECT_FALSE(fs::exists(scratch / "out")) << "the default figure folder was created";
    fs::permissions(scratch, fs::perms::all, fs::perm_options::add);
    for (const auto& e : fs::recursive_directory_iterator(scratch))
        if (e.is_directory())
            fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add);
    fs::remove_all(scratch);
}

INSTANTIATE_TEST_SUITE_P(
    EveryCommand, OutFolder,
    ::testing::Values(BadOut{"info", {"info"}}, BadOut{"run", {"run"}}, BadOut{"gain", {"gain"}},
                      BadOut{"switch", {"switch"}}, BadOut{"spectrum", {"spectrum"}},
                      BadOut{"sweep", {"sweep", "--over", "masses.ratio", "--values", "5,10"}},
                      BadOut{"vacf", {"vacf", "--set", "vacf.k0_per_n=[1e-6]"}},
                      BadOut{"convergence", {"convergence"}},
                      BadOut{"figure", {"figure", "BandGap"}}),
    [](const auto& info) { return std::string(info.param.name); });

// --- A reused folder keeps no stale outputs ------------------------------------------------

TEST(Files, ReusedFolderKeepsNoStaleOutputs) {
    const fs::path out = fresh_dir("stale");
    // A temporary of a process that has ended goes; one of a live process (this one) stays.
    const pid_t ended = ::fork();
    if (ended == 0)
        ::_exit(0);
    ::waitpid(ended, nullptr, 0);
    const std::string dead_tmp = ".grains-tmp-" + std::to_string(ended) + "-0-summary.json";
    const std::string live_tmp = ".grains-tmp-" + std::to_string(::getpid()) + "-0-summary.json";
    std::ofstream(out / live_tmp) << "a live writer's\n";
    for (const std::string stale :
         {"fourier_off.csv", "trajectory.xyz", "spectrum.png", "sweep.csv", "BandGap.png",
          "crystallize_checkpoint.json", "knobs_config_12.xyz", dead_tmp.c_str()})
        std::ofstream(out / stale) << "old\n";
    std::ofstream(out / "notes.txt") << "the user's own\n";
    // The earlier result's summary: what makes those names grains' (without it they are the
    // user's and stay: Files.AFolderWithoutAGrainsResultLosesNothing).
    std::ofstream(out / "summary.json") << "{\"timing\": {}}\n";
    fs::create_directories(out / "curve0");
    std::ofstream(out / "curve0" / "summary.json") << "{}\n";

    ChildResult r = run_grains({"info", "--out", out.string()});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    for (const std::string stale :
         {"fourier_off.csv", "trajectory.xyz", "spectrum.png", "sweep.csv", "BandGap.png",
          "crystallize_checkpoint.json", "knobs_config_12.xyz", dead_tmp.c_str()})
        EXPECT_FALSE(fs::exists(out / stale)) << stale << " survived beside the new summary";
    EXPECT_EQ(read_all(out / live_tmp), "a live writer's\n") << "a live process's temporary";
    fs::remove(out / live_tmp);
    EXPECT_TRUE(fs::exists(out / "summary.json"));
    EXPECT_EQ(read_all(out / "notes.txt"), "the user's own\n") << "only grains' names go";
    EXPECT_TRUE(fs::exists(out / "curve0" / "summary.json")) << "folders are left alone";

    // A run with a trajectory, then one without: the old trajectory does not survive.
    r = run_grains({"run", "--set", "run.periods=2", "--set", "run.trajectory_every=64", "--out",
                    out.string()});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    ASSERT_TRUE(fs::exists(out / "trajectory.xyz"));
    r = run_grains({"run", "--set", "run.periods=2", "--out", out.string()});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_FALSE(fs::exists(out / "trajectory.xyz"));
    std::ifstream in(out / "summary.json");
    EXPECT_EQ(nlohmann::json::parse(in)["run"]["trajectory_frames"], 0);
    fs::remove_all(out);
}

// --- An interrupted run: whole frames and a summary marked interrupted -----------------------

namespace {

struct XyzFrames {
    long frames = 0;
    bool whole = true;
    std::string problem, pbc;
};

// Reads an extended-XYZ file frame by frame; any cut or malformed frame is a problem.
XyzFrames parse_xyz(const fs::path& p) {
    XyzFrames x;
    std::ifstream in(p);
    std::string line;
    while (std::getline(in, line)) {
        std::size_t used = 0;
        long n = 0;
        try {
            n = std::stol(line, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != line.size() || n <= 0) {
            x.whole = false;
            x.problem = "frame " + std::to_string(x.frames) + ": bad count line '" + line + "'";
            return x;
        }
        std::string header;
        if (!std::getline(in, header) || header.find("Lattice=") == std::string::npos ||
            header.find("Properties=type:S:1:pos:R:3:diameter:R:1:radius:R:1:masses:R:1:"
                        "theta:R:1:knobs:I:1") == std::string::npos) {
            x.whole = false;
            x.problem = "frame " + std::to_string(x.frames) + ": header cut";
            return x;
        }
        const std::size_t at = header.find("pbc=\"");
        x.pbc = at == std::string::npos ? "" : header.substr(at + 5, 5);
        for (long i = 0; i < n; ++i) {
            std::istringstream row;
            std::string s;
            double v[7]; // x y z diameter radius mass theta, then the knob count
            int knobs = -1;
            if (!std::getline(in, line)) {
                x.whole = false;
                x.problem =
                    "frame " + std::to_string(x.frames) + ": cut after row " + std::to_string(i);
                return x;
            }
            row.str(line);
            row >> s >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5] >> v[6] >> knobs;
            std::string rest;
            if (!row || (s != "S" && s != "L" && s != "K") || (row >> rest) || v[4] != 0.5 * v[3] ||
                (knobs != 0 && knobs != 3 && knobs != 6)) {
                x.whole = false;
                x.problem = "frame " + std::to_string(x.frames) + ": bad row '" + line + "'";
                return x;
            }
        }
        ++x.frames;
    }
    if (!in.eof()) {
        x.whole = false;
        x.problem = "read error";
    }
    return x;
}

bool trajectory_is_streaming(const fs::path& out) {
    std::error_code ec;
    for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string n = it->path().filename().string();
        if (n.find("trajectory.xyz") != std::string::npos && fs::file_size(it->path(), ec) > 0)
            return true;
    }
    return false;
}

} // namespace

TEST(Files, InterruptedRunLeavesWholeFramesAndAMarkedSummary) {
    for (const int sig : {SIGINT, SIGTERM}) {
        const fs::path out = fresh_dir("interrupt_" + std::to_string(sig));
        // About 14 s uninterrupted; the signal comes once the trajectory is being streamed.
        const ChildResult r =
            run_grains({"run", "--set", "run.periods=2e4", "--set", "run.trajectory_every=50",
                        "--out", out.string()},
                       signal_when(sig, [&] { return trajectory_is_streaming(out); }));
        ASSERT_FALSE(r.timed_out);
        ASSERT_TRUE(WIFSIGNALED(r.status) && WTERMSIG(r.status) == sig)
            << "ends by the signal it got (shell status " << 128 + sig << "); status " << r.status
            << "; " << r.err;
        EXPECT_NE(r.err.find("interrupted by " + std::string(sig == SIGINT ? "SIGINT" : "SIGTERM")),
                  std::string::npos)
            << r.err;
        ASSERT_TRUE(fs::exists(out / "summary.json")) << r.err;
        std::ifstream in(out / "summary.json");
        const nlohmann::json j = nlohmann::json::parse(in);
        EXPECT_EQ(j["interrupted"], true);
        EXPECT_EQ(j["interrupted_by"], sig == SIGINT ? "SIGINT" : "SIGTERM");
        EXPECT_LT(j["run"]["steps"].get<long>(), j["run"]["steps_planned"].get<long>());
        const XyzFrames x = parse_xyz(out / "trajectory.xyz");
        EXPECT_TRUE(x.whole) << x.problem;
        EXPECT_GT(x.frames, 0);
        EXPECT_EQ(x.frames, j["run"]["trajectory_frames"].get<long>());
        EXPECT_TRUE(temporaries_in(out).empty());
        fs::remove_all(out);
    }
}

TEST(Files, UninterruptedRunIsMarkedNotInterrupted) {
    const fs::path out = fresh_dir("not_interrupted");
    const ChildResult r = run_grains({"run", "--set", "run.periods=2", "--out", out.string()});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    std::ifstream in(out / "summary.json");
    EXPECT_EQ(nlohmann::json::parse(in)["interrupted"], false);
    fs::remove_all(out);
}

// --- Extended XYZ: pbc follows the box ------------------------------------------------------

TEST(Files, XyzPbcIsTheBoxPeriodicity) {
    const fs::path d = fresh_dir("pbc");
    Snapshot s;
    s.x = {0.5, 1.5};
    s.y = {0.5, 0.5};
    s.diameter = {1.0, 1.0};
    s.mass = {1.0, 2.0};
    s.box.Lx = 2.0;
    s.box.Ly = 2.0;
    const struct {
        bool px, py;
        const char* pbc;
    } cases[] = {{true, false, "T F F"},
                 {true, true, "T T F"},
                 {false, false, "F F F"},
                 {false, true, "F T F"}};
    for (const auto& c : cases) {
        s.box.periodic_x = c.px;
        s.box.periodic_y = c.py;
        const fs::path p = d / "t.xyz";
        XyzWriter w(p.string());
        w.write(State::from_snapshot(s), 0.0, 1.5);
        w.commit();
        const XyzFrames x = parse_xyz(p);
        EXPECT_TRUE(x.whole) << x.problem;
        EXPECT_EQ(x.pbc, c.pbc);
    }

    // And through grains run: walls in y, then a fully periodic cell.
    const std::vector<std::string> base = {"run", "--set", "run.periods=1", "--set",
                                           "run.trajectory_every=64"};
    std::vector<std::string> walls = base, periodic = base;
    walls.insert(walls.end(), {"--out", (d / "walls").string()});
    periodic.insert(periodic.end(), {"--set", "lattice.boundary=periodic", "--set", "lattice.ny=6",
                                     "--out", (d / "periodic").string()});
    ChildResult r = run_grains(walls);
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_EQ(parse_xyz(d / "walls" / "trajectory.xyz").pbc, "T F F");
    r = run_grains(periodic);
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_EQ(parse_xyz(d / "periodic" / "trajectory.xyz").pbc, "T T F");
    fs::remove_all(d);
}

// --- One writer per folder; a failed rewrite keeps the previous result; a reused folder holds
// --- only this command's files, whatever ran there before ---------------------------------

namespace {

// The names in a folder (sub-folders and the lock file left out).
std::set<std::string> names_in(const fs::path& dir) {
    std::set<std::string> n;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        if (!it->is_directory() && it->path().filename() != ".grains-lock" &&
            it->path().filename() != ".grains-files") // grains' bookkeeping, not results
            n.insert(it->path().filename().string());
    return n;
}

std::string joined(const std::set<std::string>& s) {
    std::string out;
    for (const std::string& x : s)
        out += x + " ";
    return out;
}

using test_support::start_grains;

} // namespace

TEST(Files, SecondCommandOnAHeldFolderIsRefusedAndTheLockDiesWithItsHolder) {
    const fs::path out = fresh_dir("held");
    // A long run streaming a trajectory holds the folder.
    const pid_t holder =
        start_grains({"run", "--set", "run.periods=200000", "--set", "run.trajectory_every=64",
                      "--threads", "1", "--out", out.string()});
    const std::string pid = std::to_string(holder);
    bool held = false;
    for (int i = 0; i < 1000 && !held; ++i) {
        held = read_all(out / ".grains-lock") == pid + "\n" && trajectory_is_streaming(out);
        if (!held)
            ::usleep(10000);
    }
    ASSERT_TRUE(held) << "the run never took the folder";
    for (const std::vector<std::string>& second :
         {std::vector<std::string>{"spectrum", "--out", out.string()},
          {"gain", "--set", "gain.periods=300", "--out", out.string()},
          {"crystallize", std::string(GRAINS_SOURCE_DIR) + "/scenes/crystallize.toml", "--out",
           out.string()}}) {
        const auto t0 = std::chrono::steady_clock::now();
        const ChildResult r = run_grains(second);
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        EXPECT_EQ(r.exit_code(), 4) << second[0] << ": " << r.err;
        EXPECT_NE(r.err.find("'" + out.string() + "' is in use by another grains command (PID " +
                             pid + ")"),
                  std::string::npos)
            << r.err;
        EXPECT_LT(s, 5.0) << "refused at once, not after the work";
        EXPECT_TRUE(trajectory_is_streaming(out)) << second[0] << " touched the holder's files";
    }
    ::kill(holder, SIGKILL);
    ::waitpid(holder, nullptr, 0);
    ASSERT_FALSE(temporaries_in(out).empty()) << "the killed run left its trajectory temporary";
    // The lock died with its holder: the next command runs and sweeps up the dead temporaries.
    const ChildResult r = run_grains({"info", "--out", out.string()});
    EXPECT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_TRUE(temporaries_in(out).empty());
    EXPECT_EQ(names_in(out), (std::set<std::string>{"summary.json"}));
    fs::remove_all(out);
}

// sweep, convergence, vacf and crystallize keep their finished parts: without --out they write
// to out/NAME, said on stderr after their input is checked and before any work, and replace
// their own result there; a folder holding another command's result is refused with one line,
// and stays as it was.
TEST(Files, PartKeepingCommandsHaveADefaultFolderAndRefuseAnotherCommandsResult) {
    const fs::path cwd = fresh_dir("default_out");
    const std::string src = GRAINS_SOURCE_DIR;
    const std::vector<std::pair<std::string, std::vector<std::string>>> commands = {
        {"sweep", {"sweep", "--over", "pressure.target", "--values", "0.1,0.2"}},
        {"convergence", {"convergence", "--set", "gain.periods=300"}},
        {"vacf", {"vacf", "--set", "vacf.k0_per_n=[1e-8]", "--set", "vacf.duration=20"}},
        {"crystallize",
         {"crystallize", src + "/scenes/crystallize.toml", "--set",
          "crystallize.initial_conditions=1", "--set", "crystallize.max_time=20", "--set",
          "crystallize.melt_time=5"}}};
    for (const auto& [name, args] : commands) {
        std::vector<std::string> a = args;
        a.insert(a.end(), {"--threads", "1"});
        const fs::path dir = cwd / "out" / name;
        for (int run = 0; run < 2; ++run) { // the second replaces the first's result
            const ChildResult r = run_grains(a, in_dir(cwd, 120.0));
            ASSERT_EQ(r.exit_code(), 0) << name << ": " << r.err;
            EXPECT_EQ(
                r.err.rfind(name + " -> out/" + name + " (no --out: the default folder)\n", 0), 0u)
                << name << ": not named first: " << r.err;
            EXPECT_TRUE(fs::exists(dir / "summary.json")) << name;
            EXPECT_TRUE(fs::exists(dir / (name + ".csv"))) << name;
        }
        // Another command's result there: refused before any work, the folder as it was.
        fs::remove_all(dir);
        ASSERT_EQ(run_grains({"info", "--out", dir.string()}).exit_code(), 0);
        const std::string before = read_all(dir / "summary.json");
        const ChildResult r = run_grains(a, in_dir(cwd, 120.0));
        EXPECT_EQ(r.exit_code(), 64) << name << ": " << r.err;
        EXPECT_EQ(r.err.rfind("grains: error: ", 0), 0u) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
        EXPECT_NE(r.err.find("out/" + name), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("another command's result (summary.json)"), std::string::npos)
            << r.err;
        EXPECT_TRUE(r.out.empty()) << name << ": work was done: " << r.out;
        EXPECT_EQ(names_in(dir), (std::set<std::string>{"summary.json"})) << name;
        EXPECT_EQ(read_all(dir / "summary.json"), before) << name;
    }
    // Input refused after the folder was chosen: the error alone, no folder named or made.
    fs::remove_all(cwd / "out");
    for (const std::vector<std::string>& a : std::vector<std::vector<std::string>>{
             {"sweep", "--over", "drive.omega", "--values", "5:1:0", "--measure", "gain"},
             {"sweep", "--over", "pressure.target", "--values", "0.1,0.2", "--set",
              "drive.omega=-1"},
             {"crystallize", src + "/scenes/crystallize.toml", "--set",
              "crystallize.initial_conditions=0"}}) {
        const ChildResult r = run_grains(a, in_dir(cwd, 60.0));
        EXPECT_NE(r.exit_code(), 0) << a.front();
        EXPECT_EQ(r.err.rfind("grains: error: ", 0), 0u) << a.front() << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
        EXPECT_FALSE(fs::exists(cwd / "out")) << a.front();
    }
    fs::remove_all(cwd);
}

// A command run again into its own folder names no file as removed (its figure is drawn anew,
// its checkpoint's previous self was its own); another kind of figure there goes once the new
// one is drawn, and is named.
TEST(Files, ARerunNamesOnlyFilesItReallyDropped) {
    const fs::path out = fresh_dir("rerun");
    const std::vector<std::string> spectrum = {"sweep",    "--over",   "pressure.target",
                                               "--values", "0.05,0.1", "--threads",
                                               "1",        "--out",    out.string()};
    ASSERT_EQ(run_grains(spectrum).exit_code(), 0);
    ASSERT_TRUE(fs::exists(out / "sweep.png"));
    ChildResult r = run_grains(spectrum);
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_EQ(r.err.find("removed"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(out / "sweep.png"));
    r = run_grains({"sweep", "--over", "drive.omega", "--values", "14,15", "--measure", "gain",
                    "--set", "gain.method=linear", "--threads", "1", "--out", out.string()});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_NE(r.err.find("removed 2 files of an earlier result that this run did not draw: "
                         "sweep.png, sweep.svg"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(out / "sweep.png"));
    EXPECT_TRUE(fs::exists(out / "gain_sweep.png"));
    fs::remove_all(out);
}

TEST(Files, FailedRewriteKeepsThePreviousResultWhole) {
    const fs::path out = fresh_dir("rewrite");
    ChildResult r = run_grains(
        {"gain", "--set", "gain.periods=300", "--set", "gain.record=true", "--out", out.string()});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    std::map<std::string, std::string> before;
    for (const std::string& n : names_in(out))
        before[n] = read_all(out / n);
    ASSERT_TRUE(before.count("summary.json") && before.count("fourier_on.csv"));
    // The disk fills while the next result is written; then a run refused for its scene; then
    // one on another command that fails half-way.
    for (const auto& [args, limit] : std::vector<std::pair<std::vector<std::string>, long>>{
             {{"gain", "--set", "gain.periods=600", "--set", "gain.record=true"}, 3000},
             {{"gain", "--set", "gain.periods=600"}, 1000},
             {{"spectrum"}, 2000},
             {{"spectrum", "--set", "lattice.nx=0"}, -1}}) {
        std::vector<std::string> a = args;
        a.push_back("--out");
        a.push_back(out.string());
        r = run_grains(a, file_size_limit(limit));
        EXPECT_NE(r.exit_code(), 0) << r.err;
        std::map<std::string, std::string> after;
        for (const std::string& n : names_in(out))
            after[n] = read_all(out / n);
        EXPECT_EQ(after, before) << args[0] << " " << (args.size() > 1 ? args[2] : "")
                                 << ": the previous result changed: " << r.err;
    }
    // A crystallisation writes its checkpoint in place as it goes: a failed fresh run puts the
    // previous one back.
    const std::vector<std::string> cr = {
        "crystallize", std::string(GRAINS_SOURCE_DIR) + "/scenes/crystallize.toml",
        "--set",       "crystallize.initial_conditions=2",
        "--set",       "crystallize.max_time=20",
        "--set",       "crystallize.melt_time=5",
        "--threads",   "1",
        "--out",       out.string()};
    r = run_grains(cr);
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    before.clear();
    for (const std::string& n : names_in(out))
        before[n] = read_all(out / n);
    ASSERT_TRUE(before.count("crystallize_checkpoint.json"));
    for (const long limit : {0L, 100L, 3000L}) {
        std::vector<std::string> a = cr;
        a.insert(a.end(), {"--set", "crystallize.seed=5"});
        r = run_grains(a, file_size_limit(limit));
        EXPECT_EQ(r.exit_code(), 4) << r.err;
        std::map<std::string, std::string> after;
        for (const std::string& n : names_in(out))
            after[n] = read_all(out / n);
        EXPECT_EQ(after, before) << "crystallize at a " << limit
                                 << "-byte limit changed the result";
        EXPECT_TRUE(temporaries_in(out).empty());
    }
    // Over another command's result, a failed crystallisation leaves no checkpoint behind.
    fs::remove_all(out);
    r = run_grains({"spectrum", "--out", out.string()});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    before.clear();
    for (const std::string& n : names_in(out))
        before[n] = read_all(out / n);
    r = run_grains(cr, file_size_limit(3000));
    EXPECT_EQ(r.exit_code(), 4) << r.err;
    std::map<std::string, std::string> after;
    for (const std::string& n : names_in(out))
        after[n] = read_all(out / n);
    EXPECT_EQ(after, before) << "a failed crystallisation changed spectrum's result";
    fs::remove_all(out);
}

// An unfinished run of another command (its checkpoint, its summary marked interrupted, or
// none) is refused as an --out, the folder untouched; once finished it is replaced as any.
TEST(Files, AnotherCommandsUnfinishedRunIsRefusedAsAnOut) {
    const fs::path out = fresh_dir("unfinished");
    { std::ofstream(out / "crystallize_checkpoint.json") << R"({"format": "grains checkpoint"})"; }
    {
        std::ofstream(out / "summary.json") << R"({"status": "interrupted"})"
                                            << "\n";
    }
    const std::set<std::string> before = names_in(out);
    ChildResult r = run_grains({"gain", "--set", "gain.periods=300", "--out", out.string()});
    EXPECT_EQ(r.exit_code(), 4) << r.err;
    EXPECT_NE(r.err.find("unfinished run"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("crystallize_checkpoint.json"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_TRUE(r.out.empty()) << "work was done: " << r.out;
    EXPECT_EQ(names_in(out), before);
    // Without a summary (a killed run) too; with a finished one it is replaced.
    fs::remove(out / "summary.json");
    EXPECT_EQ(run_grains({"gain", "--set", "gain.periods=300", "--out", out.string()}).exit_code(),
              4);
    {
        std::ofstream(out / "summary.json") << R"({"status": "finished"})"
                                            << "\n";
    }
    r = run_grains({"gain", "--set", "gain.periods=300", "--out", out.string()});
    EXPECT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_FALSE(fs::exists(out / "crystallize_checkpoint.json"));
    fs::remove_all(out);
}

// An --out through a folder that does not exist (`missing/../b`) is the folder it names, as the
// lock takes it: the result is written there, not lost after the work.
TEST(Files, AnOutThroughAMissingFolderIsTheFolderItNames) {
    const fs::path root = fresh_dir("dotdot");
    const ChildResult r = run_grains({"gain", "--set", "gain.periods=300", "--threads", "1",
                                      "--out", (root / "missing" / ".." / "b").string()});
    EXPECT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_TRUE(fs::exists(root / "b" / "summary.json"));
    EXPECT_FALSE(fs::exists(root / "missing"));
    fs::remove_all(root);
}

// A fresh run over an interrupted one of the same command says that it sets the finished parts
// aside and how to keep them instead.
TEST(Files, AFreshRunOverAnInterruptedOneSaysSo) {
    const fs::path out = fresh_dir("over_interrupted");
    {
        std::ofstream(out / "sweep_checkpoint.json")
            << R"({"format": "grains point checkpoint 1", "finished": {"0": {"value": 0.1}}})";
    }
    const ChildResult r = run_grains({"sweep", "--over", "pressure.target", "--values", "0.1,0.2",
                                      "--no-plot", "--out", out.string()});
    EXPECT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_NE(r.err.find("holds an interrupted run of this command (1 point finished); starting "
                         "afresh"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("--resume " + out.string()), std::string::npos) << r.err;
    fs::remove_all(out);
}

// A run still going in the folder (its lock held) is not called one that waits for --resume:
// the command is refused as in use, naming the holder.
TEST(Files, ARunStillGoingIsInUseNotWaiting) {
    const fs::path out = fresh_dir("still_going");
    {
        std::ofstream(out / "sweep_checkpoint.json")
            << R"({"format": "grains point checkpoint 1"})";
    }
    const int fd = ::open((out / ".grains-lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    { std::ofstream(out / ".grains-lock") << ::getpid(); }
    ChildResult r = run_grains({"gain", "--set", "gain.periods=300", "--out", out.string()});
    EXPECT_EQ(r.exit_code(), 4) << r.err;
    EXPECT_NE(r.err.find("in use by another grains command"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("waits for --resume"), std::string::npos) << r.err;
    ::close(fd);
    r = run_grains({"gain", "--set", "gain.periods=300", "--out", out.string()});
    EXPECT_NE(r.err.find("waits for --resume"), std::string::npos) << r.err; // now it waits
    fs::remove_all(out);
}

// A rerun into a finished result (its checkpoint kept beside it) does not call it interrupted.
TEST(Files, ARerunOverAFinishedResultDoesNotCallItInterrupted) {
    const fs::path d = fresh_dir("finished_rerun");
    const std::vector<std::string> sweep = {"sweep",    "--over", "pressure.target", "--values",
                                            "0.1,0.05", "--out",  d.string(),        "--no-plot"};
    ASSERT_EQ(run_grains(sweep).exit_code(), 0);
    ASSERT_TRUE(fs::exists(d / "sweep_checkpoint.json"));
    const ChildResult again = run_grains(sweep);
    ASSERT_EQ(again.exit_code(), 0) << again.err;
    EXPECT_EQ(again.err.find("interrupted"), std::string::npos) << again.err;
    fs::remove_all(d);
}

// A run started with SIGINT ignored (a script's & job, nohup) keeps it ignored, as every other
// command does: the SIGINT sent to it changes nothing, and it runs to its end.
TEST(Files, AnIgnoredSigintStaysIgnoredInRun) {
    const fs::path d = fresh_dir("ignored_sigint");
    // Sent well inside the stepping (a run of ~2 s), after its signal handling is set up.
    auto since = std::chrono::steady_clock::time_point{};
    ChildOptions opt = signal_when(SIGINT, [&] {
        if (!fs::exists(d / "out"))
            return false;
        if (since == std::chrono::steady_clock::time_point{})
            since = std::chrono::steady_clock::now();
        return std::chrono::steady_clock::now() - since > std::chrono::milliseconds(500);
    });
    opt.sigint_ignored = true;
    const ChildResult r =
        run_grains({"run", "--set", "run.periods=20000", "--out", (d / "out").string()}, opt);
    EXPECT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_EQ(r.err.find("interrupted"), std::string::npos) << r.err;
    fs::remove_all(d);
}

// The filesystem's root is no output folder (a run there would write and clear among the
// system's folders): refused before any work, exit 4, nothing written.
TEST(Files, TheRootIsNoOutputFolder) {
    const bool had = fs::exists("/summary.json");
    for (const std::string& out : {std::string("/"), std::string("/tmp/..")}) {
        const ChildResult r = run_grains({"info", "--out", out});
        EXPECT_EQ(r.exit_code(), 4) << out << ": " << r.err;
        EXPECT_NE(r.err.find("the filesystem's root"), std::string::npos) << r.err;
    }
    EXPECT_EQ(fs::exists("/summary.json"), had);
}

// A folder that holds no grains result keeps the user's files, even one with a grains name
// (sweep.csv); once it holds one, files with grains' names are grains' and stale ones go.
TEST(Files, AFolderWithoutAGrainsResultLosesNothing) {
    const fs::path d = fresh_dir("users_names");
    { std::ofstream(d / "sweep.csv") << "my data\n"; }
    const ChildResult r = run_grains({"spectrum", "--out", d.string(), "--no-plot"});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_EQ(read_all(d / "sweep.csv"), "my data\n");
    EXPECT_EQ(r.err.find("removed"), std::string::npos) << r.err;
    const ChildResult again = run_grains({"sweep", "--over", "pressure.target", "--values",
                                          "0.1,0.05", "--out", d.string(), "--no-plot"});
    ASSERT_EQ(again.exit_code(), 0) << again.err;
    EXPECT_FALSE(fs::exists(d / "spectrum.csv")) << "the earlier grains result's file goes";
    fs::remove_all(d);
}

// Where the run writes or draws a file of the name of one of the user's (in a folder without a
// grains result), the user's is kept beside it as NAME.yours and said; the others stay as
// they are.
TEST(Files, AUsersFileWhereGrainsWritesOneIsKeptAsYours) {
    const fs::path d = fresh_dir("users_same_names");
    { std::ofstream(d / "summary.json") << "{\"mine\": 1}\n"; }
    { std::ofstream(d / "sweep.csv") << "my data\n"; }
    { std::ofstream(d / "sweep.png") << "my picture\n"; }
    { std::ofstream(d / "photo.png") << "another\n"; }
    const ChildResult r = run_grains(
        {"sweep", "--over", "pressure.target", "--values", "0.1,0.05", "--out", d.string()});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_EQ(read_all(d / "summary.json.yours"), "{\"mine\": 1}\n");
    EXPECT_EQ(read_all(d / "sweep.csv.yours"), "my data\n");
    EXPECT_EQ(read_all(d / "photo.png"), "another\n");
    EXPECT_NE(read_all(d / "sweep.csv"), "my data\n");
    EXPECT_NE(r.err.find("sweep.csv: not written by grains, kept as sweep.csv.yours"),
              std::string::npos)
        << r.err;
    if (fs::exists(d / "sweep.svg")) { // matplotlib is there: the figure was drawn
        EXPECT_EQ(read_all(d / "sweep.png.yours"), "my picture\n");
        EXPECT_NE(r.err.find("sweep.png: not drawn by grains, kept as sweep.png.yours"),
                  std::string::npos)
            << r.err;
    }
    for (const auto& e : fs::directory_iterator(d))
        EXPECT_EQ(e.path().filename().string().find("yours-while-drawing"), std::string::npos);
    if (fs::exists(d / "sweep.svg")) {
        // The picture drawn over the user's name is grains' own: listed, and the next run
        // replaces it rather than keeping it as the user's.
        EXPECT_NE(read_all(d / ".grains-files").find("\"sweep.png\": ["), std::string::npos)
            << read_all(d / ".grains-files");
        const ChildResult again = run_grains(
            {"sweep", "--over", "pressure.target", "--values", "0.1,0.05", "--out", d.string()});
        ASSERT_EQ(again.exit_code(), 0) << again.err;
        EXPECT_FALSE(fs::exists(d / "sweep.png.yours.2")) << again.err;
        EXPECT_EQ(again.err.find("not drawn by grains"), std::string::npos) << again.err;
    }
    fs::remove_all(d);
}

// nkk reads a configuration from a grains result: an --out onto that folder would replace the
// result, the configuration with it, and is refused; a configuration of the user's in nkk's
// own folder stays.
TEST(Files, NkkNeverRemovesTheConfigurationItReads) {
    const fs::path d = fresh_dir("nkk_input");
    ChildResult r = run_grains({"figure", "EigenFreq", "--out", d.string(), "--no-plot"});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    ASSERT_TRUE(fs::exists(d / "packing_0.xyz"));
    const std::set<std::string> before = names_in(d);
    r = run_grains({"nkk", (d / "packing_0.xyz").string(), "--out", d.string()});
    EXPECT_EQ(r.exit_code(), 4) << r.err;
    EXPECT_NE(r.err.find("give nkk a folder of its own"), std::string::npos) << r.err;
    EXPECT_EQ(names_in(d), before) << "the result it read from is whole";
    const fs::path mine = fresh_dir("nkk_mine");
    fs::copy_file(d / "packing_0.xyz", mine / "mine.xyz");
    for (int k = 0; k < 2; ++k) { // and again over nkk's own result
        r = run_grains({"nkk", (mine / "mine.xyz").string(), "--out", mine.string()});
        EXPECT_EQ(r.exit_code(), 0) << r.err;
        EXPECT_TRUE(fs::exists(mine / "mine.xyz")) << r.err;
    }
    fs::remove_all(d);
    fs::remove_all(mine);
}

// A folder holding a grains result: only the files grains wrote there and nobody changed since
// (its list, DIR/.grains-files) are replaced or removed. A file the user put in, with grains'
// names or not, or one of grains' the user rewrote, is theirs.
TEST(Files, OnlyFilesGrainsWroteAndNobodyChangedAreReplacedOrRemoved) {
    const fs::path d = fresh_dir("listed");
    ChildResult r = run_grains({"sweep", "--over", "pressure.target", "--values", "0.1,0.05",
                                "--out", d.string(), "--no-plot", "--threads", "1"});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    ASSERT_TRUE(fs::exists(d / "spectra.csv"));
    ASSERT_TRUE(fs::exists(d / ".grains-files"));
    { std::ofstream(d / "sweep.csv", std::ios::app) << "my extra row\n"; } // the user's now
    { std::ofstream(d / "trajectory_7.xyz") << "mine\n"; }                 // grains' name
    { std::ofstream(d / "spectrum.png") << "my picture\n"; }
    { std::ofstream(d / "summary.json", std::ios::app) << " "; } // edited: the user's now
    r = run_grains({"spectrum", "--out", d.string(), "--no-plot", "--threads", "1"});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_FALSE(fs::exists(d / "spectra.csv")) << "grains' unchanged file of the sweep goes";
    EXPECT_FALSE(fs::exists(d / "sweep_checkpoint.json"));
    EXPECT_NE(read_all(d / "sweep.csv").find("my extra row"), std::string::npos);
    EXPECT_EQ(read_all(d / "trajectory_7.xyz"), "mine\n");
    EXPECT_EQ(read_all(d / "spectrum.png"), "my picture\n");
    EXPECT_TRUE(fs::exists(d / "summary.json.yours")) << "the edited summary is kept aside";
    EXPECT_NE(r.err.find("summary.json: not written by grains, kept as summary.json.yours"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("removed 2 files of an earlier result that this run did not write: "
                         "spectra.csv, sweep_checkpoint.json"),
              std::string::npos)
        << r.err;
    // The next run replaces what this one wrote, and still leaves the user's files.
    r = run_grains({"info", "--out", d.string()});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_FALSE(fs::exists(d / "spectrum.csv"));
    EXPECT_EQ(read_all(d / "trajectory_7.xyz"), "mine\n");
    EXPECT_TRUE(fs::exists(d / "sweep.csv") && fs::exists(d / "summary.json.yours"));
    fs::remove_all(d);
}

// A result folder copied as `cp -r` copies (new times, the same bytes) is still grains': a
// resume in the copy writes over its checkpoint and removes nothing as the user's (it kept a
// sweep_checkpoint.json.yours the user never wrote); a copied file then edited is the user's.
TEST(Files, ACopiedResultFolderIsStillGrainsAndAnEditedCopyIsTheUsers) {
    const fs::path root = fresh_dir("copied");
    const fs::path a = root / "a", b = root / "b";
    const std::vector<std::string> sweep = {
        "sweep",         "--over",    "pressure.target", "--values",
        "0.1,0.05,0.02", "--no-plot", "--threads",       "1"};
    std::vector<std::string> args = sweep;
    args.insert(args.end(), {"--out", a.string()});
    ChildResult r = run_grains(args);
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    fs::create_directories(b);
    for (const fs::directory_entry& e : fs::directory_iterator(a)) {
        // A copy of each file's bytes, with a time of its own.
        const std::string bytes = read_all(e.path());
        std::ofstream(b / e.path().filename(), std::ios::binary) << bytes;
    }
    args = sweep;
    args.insert(args.end(), {"--resume", b.string()});
    r = run_grains(args);
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_EQ(r.err.find(".yours"), std::string::npos) << r.err;
    for (const fs::directory_entry& e : fs::directory_iterator(b))
        EXPECT_EQ(e.path().string().find(".yours"), std::string::npos) << e.path();
    EXPECT_TRUE(fs::exists(b / "sweep_checkpoint.json"));
    // Edited after the copy: the user's, kept aside.
    { std::ofstream(b / "sweep.csv", std::ios::app) << "my row\n"; }
    r = run_grains({"spectrum", "--out", b.string(), "--no-plot", "--threads", "1"});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_NE(read_all(b / "sweep.csv").find("my row"), std::string::npos);
    EXPECT_FALSE(fs::exists(b / "spectra.csv")) << "the copied, unchanged file was grains'";
    fs::remove_all(root);
}

// A run killed while it wrote files into place as it went (a crystallisation's trajectories)
// leaves them on the list before they appear: the next run in the folder removes them as
// grains', not as the user's.
TEST(Files, AKilledRunsFilesAreGrainsToTheNextRun) {
    const fs::path d = fresh_dir("killed_list");
    const std::string scene = std::string(GRAINS_SOURCE_DIR) + "/scenes/crystallize.toml";
    const pid_t holder =
        start_grains({"crystallize", scene, "--set", "crystallize.initial_conditions=50", "--set",
                      "crystallize.trajectory_every=1000", "--threads", "1", "--out", d.string()});
    bool written = false;
    for (int i = 0; i < 6000 && !written; ++i) {
        written = fs::exists(d / "trajectory_0.xyz");
        if (!written)
            ::usleep(10000);
    }
    ::kill(holder, SIGKILL);
    ::waitpid(holder, nullptr, 0);
    ASSERT_TRUE(written) << "the crystallisation never finished its first initial condition";
    EXPECT_NE(read_all(d / ".grains-files").find("\"trajectory_0.xyz\": null"), std::string::npos)
        << read_all(d / ".grains-files");
    const ChildResult r =
        run_grains({"crystallize", scene, "--set", "crystallize.initial_conditions=1", "--set",
                    "crystallize.max_time=20", "--set", "crystallize.melt_time=5", "--threads", "1",
                    "--no-plot", "--out", d.string()});
    ASSERT_EQ(r.exit_code(), 0) << r.err;
    EXPECT_FALSE(fs::exists(d / "trajectory_0.xyz")) << r.err;
    for (const std::string& n : names_in(d))
        EXPECT_EQ(n.find(".yours"), std::string::npos) << n;
    fs::remove_all(d);
}

TEST(Files, ReusedFolderHoldsOnlyThisCommandsFilesAfterAnyOther) {
    const std::string src = GRAINS_SOURCE_DIR;
    const fs::path root = fresh_dir("pairs");
    const std::vector<std::pair<std::string, std::vector<std::string>>> commands = {
        {"info", {"info"}},
        {"run", {"run", "--set", "run.periods=2", "--set", "run.trajectory_every=64"}},
        {"spectrum", {"spectrum"}},
        {"gain",
         {"gain", "--set", "gain.periods=300", "--set", "gain.p_off=0.032", "--set",
          "gain.record=true"}},
        {"switch",
         {"switch", "--set", "switch.before_periods=100", "--set", "switch.after_periods=100"}},
        {"vacf", {"vacf", "--set", "vacf.duration=20"}},
        {"convergence", {"convergence", "--set", "gain.periods=300"}},
        {"sweep", {"sweep", "--over", "pressure.target", "--values", "0.1,0.2"}},
        {"crystallize",
         {"crystallize", src + "/scenes/crystallize.toml", "--set",
          "crystallize.initial_conditions=1", "--set", "crystallize.max_time=20", "--set",
          "crystallize.melt_time=5"}},
        {"figure EigenFreq", {"figure", "EigenFreq"}},
        // A configuration the figure above wrote.
        {"nkk", {"nkk", (root / "alone9" / "packing_0.xyz").string()}},
        {"figure Knobs", {"figure", "Knobs"}},
        {"figure BandGap", {"figure", "BandGap"}}};
    // Command i with its output in folder d (every command takes --threads).
    auto run_into = [&](std::size_t i, const fs::path& d) {
        std::vector<std::string> a = commands[i].second;
        a.insert(a.end(), {"--threads", "1"});
        a.insert(a.end(), {"--out", d.string()});
        ChildOptions opt;
        opt.timeout_seconds = 120;
        return run_grains(a, opt);
    };
    std::map<std::string, std::set<std::string>> alone;
    std::set<std::string> every;
    for (std::size_t i = 0; i < commands.size(); ++i) {
        const fs::path d = root / ("alone" + std::to_string(i));
        const ChildResult r = run_into(i, d);
        if (r.exit_code() != 0) {
            ADD_FAILURE() << commands[i].first << ": " << r.err;
            continue;
        }
        alone[commands[i].first] = names_in(d);
        for (const std::string& n : names_in(d))
            every.insert(n);
    }
    // Each command in a folder holding every file any command writes (so after any other):
    // afterwards it holds what the command alone writes, each file new, and the user's own.
    for (std::size_t i = 0; i < commands.size(); ++i) {
        if (!alone.count(commands[i].first))
            continue;
        const fs::path d = root / ("after" + std::to_string(i));
        fs::create_directories(d);
        for (const std::string& n : every)
            std::ofstream(d / n) << "old\n";
        std::ofstream(d / "summary.json") << "{\"timing\": {}}\n"; // another command's result
        std::ofstream(d / "notes.txt") << "mine\n";
        const ChildResult r = run_into(i, d);
        ASSERT_EQ(r.exit_code(), 0) << commands[i].first << ": " << r.err;
        std::set<std::string> want = alone[commands[i].first];
        want.insert("notes.txt");
        EXPECT_EQ(joined(names_in(d)), joined(want)) << commands[i].first << " after the others";
        for (const std::string& n : alone[commands[i].first])
            EXPECT_NE(read_all(d / n), "old\n") << commands[i].first << ": " << n << " is stale";
    }
    fs::remove_all(root);
}

// The printed resume line names the folder once: --resume DIR is the output folder too, so the
// command's own --out (either spelling) is left out; a line that already resumes is kept whole.
TEST(Files, TheResumeLineNamesTheFolderOnce) {
    using namespace grains;
    auto line = [](std::vector<std::string> a, const std::string& dir) {
        CommandContext c;
        std::vector<char*> argv;
        for (std::string& w : a)
            argv.push_back(w.data());
        record_command_line(static_cast<int>(argv.size()), argv.data());
        return resume_command(dir);
    };
    EXPECT_EQ(line({"grains", "crystallize", "s.toml", "--out", "runs/./my run", "--threads", "1"},
                   "runs/my run"),
              "grains crystallize s.toml --threads 1 --resume 'runs/my run'");
    EXPECT_EQ(line({"grains", "sweep", "--out=x", "--over", "k"}, "x"),
              "grains sweep --over k --resume x");
    EXPECT_EQ(line({"grains", "sweep", "--out", "x", "--resume", "x"}, "x"),
              "grains sweep --out x --resume x");
}

// Two commands one after another in one process (a Python session) share nothing: the second
// starts with a fresh clock, no resume line and no folders, and the first's lock ended with it.
// Two at once are refused; outside a command a file goes into place at once and a lock is
// refused.
TEST(Files, EachCommandOwnsItsClockFoldersAndResumeLine) {
    using namespace grains;
    const fs::path d = fresh_dir("command_context");
    const std::string out = (d / "out").string();
    {
        CommandContext first;
        char a0[] = "grains", a1[] = "sweep";
        char* argv[] = {a0, a1};
        record_command_line(2, argv);
        { PhaseTimer t(AppPhase::analysis); }
        EXPECT_GT(command_clock()->seconds(AppPhase::analysis), 0.0);
        EXPECT_EQ(resume_command(out), "grains sweep --resume " + out);
        lock_out_dir(out);
        const int fd = ::open((d / "out" / ".grains-lock").c_str(), O_RDWR);
        ASSERT_GE(fd, 0);
        EXPECT_NE(::flock(fd, LOCK_EX | LOCK_NB), 0) << "the command holds its folder";
        ::close(fd);
        EXPECT_THROW(CommandContext second, std::logic_error);
    }
    EXPECT_EQ(command_clock(), nullptr);
    EXPECT_FALSE(fs::exists(d / "out" / ".grains-lock")) << "the lock ended with its command";
    {
        CommandContext next;
        EXPECT_EQ(command_clock()->seconds(AppPhase::analysis), 0.0);
        EXPECT_EQ(resume_command(out), "grains --resume " + out);
        lock_out_dir(out); // free again
        finish_outputs();
    }
    EXPECT_THROW(lock_out_dir(out), std::logic_error);
    EXPECT_FALSE(stage_file((d / "t").string(), (d / "out" / "x.csv").string()));
    fs::remove_all(d);
}

// A folder named with a trailing slash is the same folder: its files wait for the command's
// end like any other's (they went into place at once, so a failure left half a result), and
// they are listed as grains'.
TEST(Files, AFolderSpelledWithATrailingSlashIsStagedLikeAnyOther) {
    using namespace grains;
    const fs::path d = fresh_dir("trailing_slash");
    {
        CommandContext cmd;
        open_out_dir((d / "out").string() + "/");
        AtomicFile f((d / "out" / "summary.json").string());
        f.write("{}\n");
        f.commit();
        EXPECT_FALSE(fs::exists(d / "out" / "summary.json")) << "in place before the end";
        finish_outputs();
    }
    EXPECT_TRUE(fs::exists(d / "out" / "summary.json"));
    EXPECT_NE(read_all(d / "out" / ".grains-files").find("\"summary.json\": ["), std::string::npos)
        << read_all(d / "out" / ".grains-files");
    fs::remove_all(d);
}

// A folder that exists but takes no files (a virtual filesystem) is named as such, not as a
// missing one (strerror's "No such file or directory" for /proc).
TEST(Files, AnOutOnAVirtualFilesystemSaysSo) {
    if (!fs::is_directory("/proc/self"))
        GTEST_SKIP() << "no /proc here";
    const ChildResult r = run_grains({"info", "--out", "/proc/grains_out"});
    EXPECT_EQ(r.exit_code(), 4) << r.err;
    EXPECT_NE(r.err.find("cannot create a file in '/proc': the filesystem there takes no new "
                         "files"),
              std::string::npos)
        << r.err;
}
