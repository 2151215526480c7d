// Crystallisation checkpoints are data with a schema: real checkpoints (cooling and umbrella
// sampling, finished and in progress) edited field by field to wrong types, NaN, inf,
// negatives, huge values and deletions are refused with one SceneError naming the file, the
// initial condition and the field: through the checksum as edited, and field by field when the
// checksum is forged to match. Nothing crashes, nothing else is thrown, and an accepted edit is
// only a legal value of a physical coordinate.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io/crystallize_checkpoint.hpp"
#include "io/crystallize_checkpoint_check.hpp"
#include "io/crystallize_records.hpp"
#include "io/scene_file.hpp"
#include "measurements/measurements.hpp"
#include "protocols/knobbed_mixture.hpp"
#include "protocols/umbrella_sampling.hpp"
#include "run_binary.hpp"

namespace grains {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

SceneText scene_file(const std::string& name) {
    const std::string path = std::string(GRAINS_SOURCE_DIR) + "/scenes/" + name;
    return {test_support::slurp(path), path};
}

const std::vector<std::string> kCooling = {"crystallize.initial_conditions=2",
                                           "crystallize.max_time=200", "crystallize.melt_time=50"};
const std::vector<std::string> kUmbrella = {
    "crystallize.initial_conditions=2",  "crystallize.copies=2",
    "crystallize.melt_time=40",          "crystallize.round_time=15",
    "crystallize.stop_temperature=2e-5", "crystallize.sample_every=100"};

struct Checkpointed {
    std::string name, scene;
    std::vector<std::string> sets;
    fs::path dir;
};

fs::path fresh(const std::string& name) {
    const fs::path d =
        fs::temp_directory_path() / ("grains_ckfuzz_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// A finished run's checkpoint, made by the measurement itself.
Checkpointed finished_run(const std::string& name, const std::string& scene,
                          const std::vector<std::string>& sets) {
    Checkpointed c{name, scene, sets, fresh(name)};
    const SceneText t = scene_file(scene);
    const Scene sc = parse_scene(t.text, t.source, sets);
    MeasureInput in{sc, t, sets, 1, false};
    in.checkpoint_dir = c.dir.string();
    find_measurement("crystallize").run(in);
    return c;
}

struct Stop {};

// An umbrella run's state after its first won round, as the run checkpoints it.
Checkpointed umbrella_in_progress(const std::string& name, const std::string& scene,
                                  const std::vector<std::string>& sets) {
    Checkpointed c{name, scene, sets, fresh(name)};
    const SceneText t = scene_file(c.scene);
    const Scene sc = parse_scene(t.text, t.source, c.sets);
    const Snapshot lattice = build_snapshot(sc);
    json state;
    std::size_t at = 0;
    for (const std::size_t ic : {1, 0}) { // the first initial condition that wins a round
        UmbrellaHooks hooks;
        hooks.on_round = [&](const UmbrellaProgress& s) {
            state = umbrella_progress_json(s);
            throw Stop{};
        };
        try {
            run_umbrella_ic(sc, lattice, ic, hooks);
        } catch (const Stop&) {
            at = ic;
            break;
        }
    }
    EXPECT_FALSE(state.is_null()) << "no round was won";
    CrystallizeCheckpoint ck({c.dir.string(), false}, crystallize_fingerprint(sc), 2,
                             [](std::size_t, const json&, bool) {});
    ck.save_progress(at, state);
    return c;
}

// The pointers of an entry's leaves, long arrays sampled at their ends.
void leaves(const json& j, const json::json_pointer& at, std::vector<json::json_pointer>& out) {
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it)
            leaves(it.value(), at / it.key(), out);
    } else if (j.is_array() && !j.empty()) {
        std::set<std::size_t> pick = {0, 1, j.size() - 1};
        for (std::size_t i : pick)
            if (i < j.size())
                leaves(j[i], at / std::to_string(i), out);
    } else {
        out.push_back(at);
    }
}

struct Mutation {
    std::string kind;
    std::function<bool(json& parent, const std::string& key)> apply; // false: not applicable
};

json& slot(json& parent, const std::string& key) {
    return parent.is_array() ? parent[std::stoul(key)] : parent[key];
}

const std::vector<Mutation>& mutations() {
    static const std::vector<Mutation> m = {
        {"wrong type (text)",
         [](json& p, const std::string& k) { return slot(p, k) = "zz", true; }},
        {"wrong type (object)",
         [](json& p, const std::string& k) { return slot(p, k) = json::object(), true; }},
        {"NaN",
         [](json& p, const std::string& k) {
             json& v = slot(p, k);
             v = v.is_string() ? json("nan") : json(nullptr);
             return true;
         }},
        {"inf",
         [](json& p, const std::string& k) {
             json& v = slot(p, k);
             v = v.is_string() ? json("inf") : json(1.7976931348623157e308);
             return true;
         }},
        {"negative",
         [](json& p, const std::string& k) {
             json& v = slot(p, k);
             if (v.is_string())
                 v = "-0x1.8p+0";
             else if (v.is_number_integer())
                 v = -1;
             else if (v.is_number())
                 v = -v.get<double>() - 1.0;
             else
                 return false;
             return true;
         }},
        {"huge",
         [](json& p, const std::string& k) {
             json& v = slot(p, k);
             if (v.is_string())
                 v = "0x1p+1000";
             else if (v.is_number_integer())
                 v = 9223372036854775807LL;
             else if (v.is_number())
                 v = 1e300;
             else
                 return false;
             return true;
         }},
        {"integer as float",
         [](json& p, const std::string& k) {
             json& v = slot(p, k);
             if (!v.is_number_integer())
                 return false;
             v = static_cast<double>(v.get<long>()) + 1e9;
             return true;
         }},
        {"deleted",
         [](json& p, const std::string& k) {
             if (p.is_array())
                 p.erase(std::stoul(k));
             else
                 p.erase(k);
             return true;
         }},
    };
    return m;
}

// Negatives a physical coordinate may take: a position, an angle, a velocity.
bool legal_negative(const std::string& field) {
    if (field.ends_with("/melt/area_drift")) // the melt's area may shrink or grow
        return true;
    for (const char* s : {"/config/bodies/", "/snapshots/"}) {
        const std::size_t at = field.find(s);
        if (at == std::string::npos)
            continue;
        const std::string last = field.substr(field.rfind('/') + 1);
        if (std::string(s) == "/config/bodies/")
            return last == "0" || last == "1" || last == "2" || last == "3" || last == "4" ||
                   last == "5";
        return last == "x" || last == "y" || last == "theta";
    }
    return false;
}

void write(const fs::path& p, const json& j) {
    std::ofstream(p) << j.dump() << "\n";
}

class CheckpointFuzz : public ::testing::TestWithParam<int> {};

TEST_P(CheckpointFuzz, EveryEditIsRefusedNamingTheFileTheInitialConditionAndTheField) {
    std::vector<std::string> walls = kUmbrella;
    walls.push_back("crystallize.method=umbrella");
    std::vector<std::string> piston = walls;
    piston.insert(piston.end(),
                  {"crystallize.ensemble=constant_pressure", "crystallize.pressure=5e-3"});
    Checkpointed c;
    switch (GetParam()) {
    case 0:
        c = finished_run("cooling", "crystallize.toml", kCooling);
        break;
    case 1:
        c = finished_run("umbrella", "crystallize_umbrella.toml", kUmbrella);
        break;
    case 2:
        c = umbrella_in_progress("box_in_progress", "crystallize_umbrella.toml", kUmbrella);
        break;
    case 3:
        c = umbrella_in_progress("walls_in_progress", "crystallize.toml", walls);
        break;
    default:
        c = umbrella_in_progress("piston_in_progress", "crystallize.toml", piston);
    }
    const SceneText t = scene_file(c.scene);
    const Scene sc = parse_scene(t.text, t.source, c.sets);
    const Snapshot lattice = build_snapshot(sc);
    const CheckpointEntryCheck check(sc, lattice);
    const CheckpointEntryValidator validate = [&](std::size_t ic, const json& e, bool done) {
        done ? check.finished(ic, e) : check.in_progress(ic, e);
    };
    const fs::path file = c.dir / "crystallize_checkpoint.json";
    const json original = json::parse(test_support::slurp(file));
    // What resuming says of a file: "" when it is accepted.
    auto resume = [&](const json& j) -> std::string {
        write(file, j);
        try {
            CrystallizeCheckpoint ck({c.dir.string(), true}, crystallize_fingerprint(sc), 2,
                                     validate);
        } catch (const SceneError& e) {
            return e.what();
        }
        return "";
    };
    ASSERT_EQ(resume(original), "") << "the real checkpoint resumes";

    std::vector<json::json_pointer> fields;
    for (const char* part : {"finished", "in_progress"})
        for (auto it = original[part].begin(); it != original[part].end(); ++it)
            leaves(it.value(), json::json_pointer() / std::string(part) / it.key(), fields);
    ASSERT_GT(fields.size(), 20u);
    long refused = 0, accepted = 0;
    for (const json::json_pointer& f : fields) {
        const std::string where = f.to_string();
        const std::string part = where.substr(1, where.find('/', 1) - 1);
        const std::string ic =
            where.substr(part.size() + 2, where.find('/', part.size() + 2) - part.size() - 2);
        const std::string top = where.substr(where.find('/', part.size() + 2) + 1);
        const std::string field = top.substr(0, top.find('/'));
        for (const Mutation& m : mutations()) {
            for (const bool forged : {false, true}) {
                json j = original;
                json& parent = j[f.parent_pointer()];
                if (!m.apply(parent, f.back()))
                    continue;
                if (j == original)
                    continue;
                if (forged)
                    j["checksum"] = checkpoint_checksum(j);
                std::string why;
                try {
                    why = resume(j);
                } catch (const std::exception& e) {
                    ADD_FAILURE() << where << " " << m.kind << ": not a SceneError: " << e.what();
                    continue;
                }
                if (why.empty()) {
                    EXPECT_TRUE(forged && m.kind == "negative" && legal_negative(where))
                        << where << " " << m.kind << (forged ? " (forged checksum)" : "")
                        << ": accepted";
                    ++accepted;
                    continue;
                }
                ++refused;
                EXPECT_NE(why.find(file.string()), std::string::npos) << why;
                EXPECT_EQ(why.find('\n'), std::string::npos) << "one line: " << why;
                if (!forged) {
                    EXPECT_NE(why.find("checksum"), std::string::npos) << where << ": " << why;
                } else {
                    EXPECT_NE(why.find("initial condition " + ic), std::string::npos)
                        << where << " " << m.kind << ": " << why;
                    EXPECT_NE(why.find(field), std::string::npos)
                        << where << " " << m.kind << ": the field is not named: " << why;
                }
            }
        }
    }
    EXPECT_GT(refused, 100);
    std::printf("%s: %zu fields, %ld edits refused, %ld legal coordinates accepted\n",
                c.name.c_str(), fields.size(), refused, accepted);

    // Initial conditions that are not this run's, and files that are not checkpoints.
    const std::string part = original["finished"].empty() ? "in_progress" : "finished";
    const std::string key = original[part].begin().key();
    for (const std::string bad : {"x", "00", "-1", "+1", "2", "99", "1e3", " 1", ""}) {
        json j = original;
        j[part][bad] = j[part][key];
        j[part].erase(key);
        j["checksum"] = checkpoint_checksum(j);
        const std::string why = resume(j);
        EXPECT_NE(why.find("is not an initial condition of this run"), std::string::npos)
            << "'" << bad << "': " << why;
    }
    for (const char* top : {"format", "fingerprint", "finished", "in_progress", "checksum"}) {
        json j = original;
        j.erase(top);
        const std::string why = resume(j);
        EXPECT_NE(why.find(file.string()), std::string::npos) << top << ": " << why;
    }
    for (const std::string& text : {std::string(""), std::string("{"), std::string("\0\1\2", 3),
                                    std::string("[1, 2]"), std::string("null")}) {
        std::ofstream(file, std::ios::binary) << text;
        try {
            CrystallizeCheckpoint ck({c.dir.string(), true}, crystallize_fingerprint(sc), 2,
                                     validate);
            ADD_FAILURE() << "accepted a file holding '" << text << "'";
        } catch (const SceneError& e) {
            EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
        }
    }
    fs::remove_all(c.dir);
}

const char* const kCaseNames[] = {"CoolingFinished", "UmbrellaFinished",
                                  "UmbrellaBoxBarostatInProgress", "UmbrellaWallsInProgress",
                                  "UmbrellaPistonInProgress"};

INSTANTIATE_TEST_SUITE_P(RealCheckpoints, CheckpointFuzz, ::testing::Values(0, 1, 2, 3, 4),
                         [](const auto& info) { return std::string(kCaseNames[info.param]); });

// The cases through the command line: exit 2 and one line naming file, IC and field.
TEST(CheckpointFuzz, ResumedCommandRefusesAnEditedCheckpointBeforeAnyWork) {
    const Checkpointed c = finished_run("cli", "crystallize.toml", kCooling);
    const fs::path file = c.dir / "crystallize_checkpoint.json";
    const json original = json::parse(test_support::slurp(file));
    const char* bin = std::getenv("GRAINS_TEST_BINARY");
    const std::string grains = bin && *bin ? bin : GRAINS_BINARY;
    std::vector<std::string> args = {"crystallize",
                                     std::string(GRAINS_SOURCE_DIR) + "/scenes/crystallize.toml"};
    for (const std::string& s : kCooling)
        args.insert(args.end(), {"--set", s});
    // The same overrides in another order are the same run.
    std::vector<std::string> reordered = args;
    std::swap(reordered[3], reordered[7]);
    reordered.insert(reordered.end(), {"--threads", "1", "--resume", c.dir.string()});
    const fs::path log = c.dir.parent_path() / ("ckfuzz_log_" + std::to_string(::getpid()));
    EXPECT_EQ(test_support::run_binary(grains, reordered, log), 0) << test_support::slurp(log);
    args.insert(args.end(), {"--threads", "1", "--resume", c.dir.string()});
    for (const bool forged : {false, true}) {
        json j = original;
        j["finished"]["0"]["final_nkk_over_n"] = 7.5;
        if (forged)
            j["checksum"] = checkpoint_checksum(j);
        write(file, j);
        EXPECT_EQ(test_support::run_binary(grains, args, log), 2);
        const std::string err = test_support::slurp(log);
        EXPECT_NE(err.find(file.string()), std::string::npos) << err;
        if (forged) {
            EXPECT_NE(err.find("initial condition 0: field 'final_nkk_over_n'"), std::string::npos)
                << err;
        } else {
            EXPECT_NE(err.find("checksum"), std::string::npos) << err;
        }
    }
    // A checkpoint padded with NUL bytes (the JSON reader would stop at the first) is refused.
    {
        std::ofstream f(file, std::ios::binary);
        f << original.dump() << std::string(4096, '\0');
    }
    EXPECT_EQ(test_support::run_binary(grains, args, log), 2);
    EXPECT_NE(test_support::slurp(log).find("a NUL byte"), std::string::npos)
        << test_support::slurp(log);
    // 200 and 200.0 are one value: the same run.
    write(file, original);
    std::vector<std::string> as_float = args;
    for (std::string& a : as_float)
        if (a == "crystallize.max_time=200")
            a = "crystallize.max_time=200.0";
    EXPECT_EQ(test_support::run_binary(grains, as_float, log), 0) << test_support::slurp(log);
    fs::remove_all(c.dir);
    fs::remove(log);
}

TEST(CheckpointFuzz, RunInterruptedBeforeItsFirstInitialConditionResumes) {
    // The interrupt notice says "--resume DIR": it must work before anything finished too.
    const fs::path dir = fresh("early");
    const char* bin = std::getenv("GRAINS_TEST_BINARY");
    const std::string grains = bin && *bin ? bin : GRAINS_BINARY;
    const std::vector<std::string> args = {
        "crystallize", std::string(GRAINS_SOURCE_DIR) + "/scenes/crystallize.toml",
        "--set",       "crystallize.initial_conditions=1",
        "--set",       "crystallize.melt_time=3000",
        "--set",       "crystallize.max_time=20",
        "--threads",   "1"};
    std::vector<std::string> first = args;
    first.insert(first.end(), {"--out", dir.string()});
    const pid_t pid = test_support::start_grains(first);
    for (int i = 0; i < 2000 && !fs::exists(dir / "crystallize_checkpoint.json"); ++i)
        ::usleep(5000);
    ::usleep(100000);
    ::kill(pid, SIGTERM);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before the signal";
    ASSERT_TRUE(fs::exists(dir / "crystallize_checkpoint.json"));
    std::vector<std::string> again = args;
    again.insert(again.end(), {"--resume", dir.string()});
    const fs::path log = dir.parent_path() / ("ckfuzz_early_" + std::to_string(::getpid()));
    EXPECT_EQ(test_support::run_binary(grains, again, log), 0) << test_support::slurp(log);
    EXPECT_TRUE(fs::exists(dir / "summary.json"));
    fs::remove_all(dir);
    fs::remove(log);
}

TEST(CheckpointFuzz, InterruptedFreshRunKeepsThePreviousCheckpointBesideItsOwn) {
    // Run A finishes in D; a fresh run B (another seed) in D is interrupted: D holds B's
    // checkpoint (its notice says --resume) and A's, set aside whole, which resumes A again.
    const Checkpointed a = finished_run("aside", "crystallize.toml", kCooling);
    const fs::path dir = a.dir;
    const std::string a_ck = test_support::slurp(dir / "crystallize_checkpoint.json");
    std::vector<std::string> args = {"crystallize",
                                     std::string(GRAINS_SOURCE_DIR) + "/scenes/crystallize.toml"};
    for (const std::string& s : kCooling)
        args.insert(args.end(), {"--set", s});
    args.insert(args.end(), {"--threads", "1"});
    std::vector<std::string> b = args;
    b.insert(b.end(), {"--set", "crystallize.seed=5", "--set", "crystallize.melt_time=3000",
                       "--out", dir.string()});
    const pid_t pid = test_support::start_grains(b);
    for (int i = 0; i < 2000 && !fs::exists(dir / "crystallize_checkpoint.previous.json"); ++i)
        ::usleep(5000);
    ::usleep(200000);
    ::kill(pid, SIGTERM);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "run B ended before the signal";
    EXPECT_EQ(test_support::slurp(dir / "crystallize_checkpoint.previous.json"), a_ck);
    EXPECT_NE(test_support::slurp(dir / "crystallize_checkpoint.json"), a_ck);
    fs::rename(dir / "crystallize_checkpoint.previous.json", dir / "crystallize_checkpoint.json");
    std::vector<std::string> resume = args;
    resume.insert(resume.end(), {"--resume", dir.string()});
    const fs::path log = dir.parent_path() / ("ckfuzz_aside_" + std::to_string(::getpid()));
    EXPECT_EQ(test_support::run_binary(test_support::grains_binary(), resume, log), 0)
        << test_support::slurp(log);
    EXPECT_NE(test_support::slurp(log).find("2 initial conditions finished"), std::string::npos)
        << test_support::slurp(log);
    fs::remove_all(dir);
    fs::remove(log);
}

} // namespace
} // namespace grains
