// Interrupts keep what is finished: a long command stopped by SIGINT once its first part has
// finished ends by the signal, leaves its finished parts whole on disk and a summary.json marked
// interrupted, and names on stderr the folder and the exact command that resumes; that command
// then gives the files an uninterrupted run gives, bit for bit (timing fields aside).
#include <fcntl.h>
#include <functional>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_binary.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::grains_binary;
using test_support::slurp;

namespace {

fs::path scratch(const std::string& name) {
    const fs::path d =
        fs::temp_directory_path() / ("grains_interrupts_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// grains ARGS in the background with stdout and stderr into `log`, SIGINT at its default.
pid_t start(const std::vector<std::string>& args, const fs::path& log) {
    std::vector<std::string> argv_s = {grains_binary()};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv = test_support::argv_of(argv_s);
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        std::signal(SIGINT, SIG_DFL);
        std::signal(SIGTERM, SIG_DFL);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    return pid;
}

// The number of finished parts in a checkpoint (0 while it is missing or being replaced).
std::size_t finished_parts(const fs::path& checkpoint) {
    try {
        const std::string text = slurp(checkpoint);
        if (text.empty())
            return 0;
        return json::parse(text).at("finished").size();
    } catch (const std::exception&) {
        return 0;
    }
}

// Polls `ready` every 5 ms for at most a minute (a test's run that never gets there fails on
// what it then finds, not by hanging).
void wait_until(const std::function<bool()>& ready) {
    const auto t0 = std::chrono::steady_clock::now();
    while (!ready() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

struct Interrupted {
    int status = 0; // waitpid's
    std::string log;
};

// Starts grains, waits until `checkpoint` holds `parts` finished parts, sends SIGINT, waits for
// it.
Interrupted interrupt_after(const std::vector<std::string>& args, const fs::path& checkpoint,
                            std::size_t parts, const fs::path& log) {
    const pid_t pid = start(args, log);
    const auto t0 = std::chrono::steady_clock::now();
    int status = 0;
    bool ended = false;
    while (finished_parts(checkpoint) < parts) {
        if (::waitpid(pid, &status, WNOHANG) == pid) {
            ended = true;
            break;
        }
        if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(60))
            break;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (!ended) {
        ::kill(pid, SIGINT);
        ::waitpid(pid, &status, 0);
    }
    return {status, slurp(log)};
}

Interrupted interrupt_after_first_part(const std::vector<std::string>& args,
                                       const fs::path& checkpoint, const fs::path& log) {
    return interrupt_after(args, checkpoint, 1, log);
}

// The resume command the interrupt printed: the rest of the line after "continue with: ".
std::string printed_resume(const std::string& log) {
    const std::string tag = "continue with: ";
    const std::size_t at = log.find(tag);
    if (at == std::string::npos)
        return "";
    const std::size_t end = log.find('\n', at);
    return log.substr(at + tag.size(), end - at - tag.size());
}

// The checks every interrupted command shares, then its resume, then the comparison.
void expect_interrupt_then_resume(const std::string& what, const std::vector<std::string>& args,
                                  const fs::path& base, const std::string& checkpoint,
                                  const std::vector<std::string>& same_files) {
    const fs::path full = base / "full", cut = base / "cut";
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--out", full.string()});
    ASSERT_EQ(test_support::run_binary(grains_binary(), a, base / "full.log"), 0)
        << slurp(base / "full.log");
    std::vector<std::string> b = args;
    b.insert(b.end(), {"--out", cut.string()});
    const Interrupted r = interrupt_after_first_part(b, cut / checkpoint, base / "cut.log");
    ASSERT_TRUE(WIFSIGNALED(r.status) && WTERMSIG(r.status) == SIGINT)
        << what << ": not ended by SIGINT (the run may have finished first):\n"
        << r.log;
    // The finished parts, whole, and the summary that says so.
    const json ck = json::parse(slurp(cut / checkpoint));
    EXPECT_GE(ck["finished"].size(), 1u) << what;
    ASSERT_TRUE(fs::exists(cut / "summary.json")) << what << ":\n" << r.log;
    const json s = json::parse(slurp(cut / "summary.json"));
    EXPECT_EQ(s.value("status", ""), "interrupted") << what;
    EXPECT_EQ(s.value("interrupted_by", ""), "SIGINT") << what;
    EXPECT_GE(s["finished"].size(), 1u) << what;
    // The folder that keeps them (a figure's curve keeps its own below the figure's).
    EXPECT_NE(r.log.find("kept in '" + cut.string()), std::string::npos) << what << r.log;
    const std::string resume = printed_resume(r.log);
    EXPECT_NE(resume.find("--resume " + cut.string()), std::string::npos) << what << r.log;
    EXPECT_EQ(resume, s.value("resume", "")) << what;
    // The printed command, as a user pastes it into a shell.
    const fs::path log = base / "resume.log";
    const int rc = std::system((resume + " >" + log.string() + " 2>&1").c_str());
    ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << what << ": " << resume << "\n"
                                                       << slurp(log);
    EXPECT_NE(slurp(log).find("resuming"), std::string::npos) << slurp(log);
    for (const std::string& f : same_files)
        EXPECT_EQ(slurp(full / f), slurp(cut / f)) << what << ": " << f << " differs";
    // Every CSV and JSON file as results (the README's comparison: run-time fields left out).
    const fs::path cmp = base / "compare.log";
    const std::string compare = std::string("python3 ") + GRAINS_SOURCE_DIR +
                                "/scripts/compare-outputs " + full.string() + " " + cut.string() +
                                " >" + cmp.string() + " 2>&1";
    EXPECT_EQ(std::system(compare.c_str()), 0) << what << ": " << slurp(cmp);
}

} // namespace

TEST(Interrupts, SweepKeepsItsFinishedPointsAndResumesToTheSameFiles) {
    const fs::path base = scratch("sweep");
    expect_interrupt_then_resume("sweep",
                                 {"sweep", "--measure", "gain", "--over", "drive.omega", "--values",
                                  "14:15.5:6", "--set", "gain.periods=6000", "--threads", "1"},
                                 base, "sweep_checkpoint.json", {});
    fs::remove_all(base);
}

TEST(Interrupts, FigureKeepsItsFinishedCurvesAndResumesToTheSameFiles) {
    const fs::path base = scratch("figure");
    expect_interrupt_then_resume("figure EigenFreq_2", {"figure", "EigenFreq_2", "--threads", "1"},
                                 base, "figure_checkpoint.json", {"spectra.csv"});
    fs::remove_all(base);
}

TEST(Interrupts, CrystallizeKeepsItsFinishedInitialConditionsAndResumes) {
    const fs::path base = scratch("crystallize");
    expect_interrupt_then_resume(
        "crystallize",
        {"crystallize", GRAINS_SOURCE_DIR "/scenes/crystallize.toml", "--set",
         "crystallize.initial_conditions=4", "--set", "crystallize.melt_time=300", "--set",
         "crystallize.sample_every=100", "--set", "crystallize.max_time=300", "--set",
         "crystallize.trajectory_every=1000", "--threads", "1"},
        base, "crystallize_checkpoint.json",
        // The first initial condition's trajectory finished before the interrupt: the resumed
        // folder keeps it (it had been removed as an earlier result's file).
        {"crystallize.csv", "crystallize_ensemble.csv", "trajectory_0.xyz"});
    // The resumed result's cost counts the interrupted run too (until its last save).
    const json s = json::parse(slurp(base / "cut" / "summary.json"));
    EXPECT_GT(s["all_runs_wall_seconds"].get<double>(), s["wall_seconds"].get<double>());
    const json f = json::parse(slurp(base / "full" / "summary.json"));
    EXPECT_EQ(f["all_runs_wall_seconds"].get<double>(), f["wall_seconds"].get<double>());
    fs::remove_all(base);
}

TEST(Interrupts, VacfKeepsItsFinishedPointsAndResumesToTheSameFiles) {
    const fs::path base = scratch("vacf");
    expect_interrupt_then_resume("vacf",
                                 {"vacf", "--set", "vacf.k0_per_n=[1e-10,1e-8,1e-6,1e-5]", "--set",
                                  "vacf.duration=300", "--threads", "1"},
                                 base, "vacf_checkpoint.json", {"vacf.csv"});
    fs::remove_all(base);
}

TEST(Interrupts, ARefusedResumeNamesTheKeyAndBothValues) {
    const fs::path base = scratch("refused");
    const std::vector<std::string> sweep = {
        "sweep", "--over", "pressure.target", "--values", "0.08,0.1", "--threads", "1"};
    std::vector<std::string> a = sweep;
    a.insert(a.end(), {"--set", "masses.ratio=3", "--out", (base / "d").string()});
    ASSERT_EQ(test_support::run_binary(grains_binary(), a, base / "a.log"), 0)
        << slurp(base / "a.log");
    std::vector<std::string> b = sweep;
    b.insert(b.end(), {"--set", "masses.ratio=4", "--resume", (base / "d").string()});
    EXPECT_EQ(test_support::run_binary(grains_binary(), b, base / "b.log"), 2);
    const std::string err = slurp(base / "b.log");
    EXPECT_NE(err.find("masses.ratio: 3 in the checkpoint, 4 now"), std::string::npos) << err;
    // Another list of values is another sweep, named as the command's own key.
    std::vector<std::string> c = {"sweep",          "--over",    "pressure.target",
                                  "--values",       "0.08,0.12", "--set",
                                  "masses.ratio=3", "--resume",  (base / "d").string()};
    EXPECT_EQ(test_support::run_binary(grains_binary(), c, base / "c.log"), 2);
    EXPECT_NE(slurp(base / "c.log").find("command.sweep.values"), std::string::npos)
        << slurp(base / "c.log");
    fs::remove_all(base);
}

TEST(Interrupts, CrystallizeWithoutASceneSaysItNeedsOne) {
    const fs::path base = scratch("noscene");
    EXPECT_EQ(test_support::run_binary(grains_binary(), {"crystallize"}, base / "log"), 64);
    const std::string err = slurp(base / "log");
    EXPECT_NE(err.find("needs a scene"), std::string::npos) << err;
    EXPECT_NE(err.find("scenes/crystallize.toml"), std::string::npos) << err;
    fs::remove_all(base);
}

TEST(Interrupts, NestedCrystallisationOfAFigureResumesFromTheFiguresFolder) {
    // NkkvsT's curves each keep their initial conditions in curveN/: the interrupt writes the
    // figure's summary.json, naming the curve's folder, and the figure's --resume continues it.
    const fs::path base = scratch("nkkvst");
    expect_interrupt_then_resume("figure NkkvsT",
                                 {"figure", "NkkvsT", "--threads", "1", "--set",
                                  "crystallize.initial_conditions=2", "--set",
                                  "crystallize.melt_time=50", "--set", "crystallize.max_time=100",
                                  "--set", "crystallize.round_time=20"},
                                 base, "curve0/crystallize_checkpoint.json", {"nkkvst.csv"});
    const json s = json::parse(slurp(base / "cut" / "summary.json"));
    EXPECT_EQ(s.value("status", ""), "finished") << "the resumed figure's summary is a result";
    // The line names the figure's folder, which keeps the curves before this one, and then
    // this curve's own (it named only the curve's, as if the others were lost).
    const std::string log = slurp(base / "cut.log");
    EXPECT_NE(log.find("the figure's finished curves are kept in '" + (base / "cut").string() +
                       "', this curve's finished initial conditions in '" +
                       (base / "cut" / "curve").string()),
              std::string::npos)
        << log;
    fs::remove_all(base);
}

// NkkvsT's first curve takes milliseconds: a signal sent once it has finished lands between two
// curves (no curve's own notice in charge) or in the next curve. Either way the figure's
// summary.json says it was interrupted, names the finished curve, and the process ends by the
// signal (before, half of these runs ended by the default action with no summary at all).
TEST(Interrupts, FigureInterruptedBetweenItsCurvesKeepsWhatIsFinished) {
    const fs::path base = scratch("between");
    for (int run = 0; run < 6; ++run) {
        const fs::path cut = base / ("cut" + std::to_string(run));
        const Interrupted r = interrupt_after(
            {"figure", "NkkvsT", "--threads", "1", "--set", "crystallize.initial_conditions=2",
             "--set", "crystallize.melt_time=50", "--set", "crystallize.max_time=100", "--set",
             "crystallize.round_time=20", "--out", cut.string()},
            cut / "curve0" / "crystallize_checkpoint.json", 2, base / "log");
        ASSERT_TRUE(WIFSIGNALED(r.status) && WTERMSIG(r.status) == SIGINT)
            << "run " << run << ": not ended by SIGINT:\n"
            << r.log;
        ASSERT_TRUE(fs::exists(cut / "summary.json")) << "run " << run << ":\n" << r.log;
        const json s = json::parse(slurp(cut / "summary.json"));
        EXPECT_EQ(s.value("status", ""), "interrupted") << s.dump(2);
        ASSERT_TRUE(s.contains("finished")) << s.dump(2);
        EXPECT_NE(std::find(s["finished"].begin(), s["finished"].end(), json("curve0")),
                  s["finished"].end())
            << s.dump(2);
        EXPECT_EQ(s["checkpoints"]["curve0/crystallize_checkpoint.json"], json({0, 1}))
            << s.dump(2);
        EXPECT_EQ(printed_resume(r.log), s.value("resume", "")) << r.log;
        EXPECT_NE(s.value("resume", "").find("--resume " + cut.string()), std::string::npos);
    }
    fs::remove_all(base);
}

// The protocol map keeps every grid point's curves in gK_curveI/: interrupted in its first
// curve and resumed it gives the uninterrupted run's protocols.csv; each row pairs cooling and
// umbrella sampling over initial conditions that share their melt.
TEST(Interrupts, ProtocolMapResumesItsGridPointsAndPairsEveryInitialCondition) {
    const fs::path base = scratch("protocols");
    std::string scene = slurp(fs::path(GRAINS_SOURCE_DIR) / "scenes" / "paper" / "NkkvsT.toml");
    scene = scene.substr(0, scene.find("[figure]"));
    scene += "[figure]\nkind = \"nkkvst_protocols\"\n"
             "grid = [[\"crystallize.selection=instantaneous\", "
             "\"crystallize.selection=persistent\"]]\n"
             "variants = [[\"knobs.n=3\", \"crystallize.method=cooling\"], "
             "[\"knobs.n=3\", \"crystallize.method=umbrella\"]]\n"
             "labels = [\"n = 3, cooling\", \"n = 3, umbrella\"]\n";
    const fs::path file = base / "map.toml";
    { std::ofstream(file) << scene; }
    expect_interrupt_then_resume("figure --scene map.toml",
                                 {"figure", "--scene", file.string(), "--threads", "1", "--set",
                                  "crystallize.initial_conditions=2", "--set",
                                  "crystallize.melt_time=50", "--set", "crystallize.max_time=100",
                                  "--set", "crystallize.round_time=20", "--set",
                                  "crystallize.persist_time=2"},
                                 base, "g0_curve0/crystallize_checkpoint.json", {"protocols.csv"});
    const json s = json::parse(slurp(base / "full" / "summary.json"));
    ASSERT_EQ(s["points"].size(), 2u) << s.dump(2);
    for (const json& p : s["points"]) {
        ASSERT_EQ(p["paired"].size(), 1u) << p.dump(2);
        EXPECT_EQ(p["paired"][0]["pairs"], 2);
        EXPECT_EQ(p["paired"][0]["pairs_with_the_same_melt"], 2);
    }
    EXPECT_GT(s["core_seconds"].get<double>(), 0.0);
    // The resumed map's cost counts each curve's runs before the interrupt too: every curve's
    // all_runs_wall_seconds, at least its own wall time, summed (one thread).
    const json c = json::parse(slurp(base / "cut" / "summary.json"));
    double all_runs = 0.0;
    for (const json& p : c["points"])
        for (const json& curve : p["curves"]) {
            EXPECT_GE(curve["all_runs_wall_seconds"].get<double>(),
                      curve["wall_seconds"].get<double>());
            all_runs += curve["all_runs_wall_seconds"].get<double>();
        }
    EXPECT_DOUBLE_EQ(c["core_seconds"].get<double>(), all_runs);
    // The interrupted curve's earlier run is in its total: its checkpoint kept the time.
    EXPECT_GT(c["points"][0]["curves"][0]["all_runs_wall_seconds"].get<double>(),
              c["points"][0]["curves"][0]["wall_seconds"].get<double>());
    fs::remove_all(base);
}

// A measurement made in one piece (gain) has nothing to keep: SIGINT mid-run says so, ends by
// the signal, and leaves neither the folder it made nor its lock.
TEST(Interrupts, AOnePieceMeasurementSaysNothingWasKeptAndLeavesNoFolder) {
    const fs::path base = scratch("one_piece");
    const fs::path out = base / "g", log = base / "log";
    const pid_t pid =
        start({"gain", "--threads", "1", "--set", "gain.periods=1e6", "--out", out.string()}, log);
    wait_until([&] { return slurp(log).find("gain p=") != std::string::npos; });
    ::kill(pid, SIGINT);
    int status = 0;
    ::waitpid(pid, &status, 0);
    const std::string said = slurp(log);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << said;
    EXPECT_NE(said.find("measures in one piece"), std::string::npos) << said;
    EXPECT_NE(said.find("nothing was written"), std::string::npos) << said;
    EXPECT_FALSE(fs::exists(out)) << "left behind: " << out;
    fs::remove_all(base);
}

// An interrupt during --refine keeps the refinement points that finished: the resume reads
// them back (the golden-section steps are the same) instead of measuring them again, and ends
// with the uninterrupted run's results.
TEST(Interrupts, ARefinementsFinishedPointsAreReadBackOnResume) {
    const fs::path base = scratch("refine");
    const std::vector<std::string> args = {"sweep",       "--measure",    "gain",
                                           "--over",      "drive.omega",  "--values",
                                           "14.3:14.6:7", "--set",        "gain.periods=20000",
                                           "--set",       "gain.p_off=0", "--refine",
                                           "gain",        "--threads",    "1",
                                           "--no-plot"};
    const fs::path full = base / "full", cut = base / "cut";
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--out", full.string()});
    ASSERT_EQ(test_support::run_binary(grains_binary(), a, base / "full.log"), 0)
        << slurp(base / "full.log");
    const json whole = json::parse(slurp(full / "summary.json"));
    ASSERT_GE(whole["refine"]["points"].get<int>(), 2) << whole["refine"].dump();
    std::vector<std::string> b = args;
    b.insert(b.end(), {"--out", cut.string()});
    // The 7 grid points and the first refinement point finished, then SIGINT.
    const Interrupted r = interrupt_after(b, cut / "sweep_checkpoint.json", 8, base / "cut.log");
    ASSERT_TRUE(WIFSIGNALED(r.status) && WTERMSIG(r.status) == SIGINT) << r.log;
    const std::string resume = printed_resume(r.log);
    const fs::path log = base / "resume.log";
    const int rc = std::system((resume + " >" + log.string() + " 2>&1").c_str());
    ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << resume << "\n" << slurp(log);
    const std::string said = slurp(log);
    EXPECT_NE(said.find("7 of 7 points finished, and "), std::string::npos) << said;
    EXPECT_NE(said.find("refine gain: point 1 of about"), std::string::npos) << said;
    EXPECT_NE(said.find("read back from the checkpoint"), std::string::npos) << said;
    const fs::path cmp = base / "compare.log";
    const std::string compare = std::string("python3 ") + GRAINS_SOURCE_DIR +
                                "/scripts/compare-outputs " + full.string() + " " + cut.string() +
                                " >" + cmp.string() + " 2>&1";
    EXPECT_EQ(std::system(compare.c_str()), 0) << slurp(cmp);
    fs::remove_all(base);
}

// One interrupt delivered twice, a millisecond apart (`timeout -s INT` signals the command and
// then its process group): the repeat is the same interrupt, so the finished points are kept
// and said, not ended without a word by the second delivery.
TEST(Interrupts, AnInterruptDeliveredTwiceIsKeptAndSaidOnce) {
    const fs::path base = scratch("twice");
    const fs::path out = base / "o", log = base / "log";
    const pid_t pid =
        start({"sweep", "--measure", "gain", "--over", "drive.omega", "--values", "14:15.5:6",
               "--set", "gain.periods=6000", "--threads", "1", "--out", out.string()},
              log);
    wait_until([&] { return finished_parts(out / "sweep_checkpoint.json") >= 1; });
    ::kill(pid, SIGINT);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ::kill(pid, SIGINT);
    int status = 0;
    ::waitpid(pid, &status, 0);
    const std::string said = slurp(log);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << said;
    EXPECT_NE(said.find("interrupted: the finished points"), std::string::npos) << said;
    EXPECT_EQ(said.find("a second signal"), std::string::npos) << said;
    ASSERT_TRUE(fs::exists(out / "summary.json")) << said;
    EXPECT_EQ(json::parse(slurp(out / "summary.json")).value("status", ""), "interrupted");
    fs::remove_all(base);
}
