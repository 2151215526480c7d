// Crystallisation ensembles: bit-exact configurations and checkpoints, umbrella sampling's
// rounds and thread independence, and constant-pressure cooling holding its target.
#include <gtest/gtest.h>

#include "helpers.hpp"

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "body_state.hpp"
#include "io/crystallize_checkpoint.hpp"
#include "io/crystallize_records.hpp"
#include "io/scene_file.hpp"
#include "measurements/measurements.hpp"
#include "protocols/inherent_structure.hpp"
#include "protocols/knobbed_mixture.hpp"
#include "protocols/melt.hpp"
#include "thermal_helpers.hpp"

using grains::test::same_bits;

namespace grains {
namespace {

namespace fs = std::filesystem;

std::string read_text(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

SceneText scene_text(const std::string& name) {
    const std::string path = std::string(GRAINS_SOURCE_DIR) + "/scenes/" + name;
    return {read_text(path), path};
}

TEST(CrystallizeConfiguration, HexFloatsRoundTripBitExactly) {
    RestartPoint c;
    c.lx = 1.0 / 3.0;
    c.ly = std::numbers::pi * 1e7;
    c.time = 0.1;
    c.dt = 4.9e-324; // the smallest subnormal
    c.baro_mass = -0.0;
    c.baro_damping = -1.0;
    BodySpec b;
    b.x = std::nextafter(2.0, 3.0);
    b.y = 1e-300;
    b.theta = -7.123456789012345;
    b.vx = 1e-17;
    b.vy = -3e-9;
    b.omega = std::numeric_limits<double>::max();
    b.mass = 1.0;
    b.inertia = 0.125;
    b.geometry = KnobGeometry{3, 1.0, 0.5};
    c.bodies = {b, b};
    c.bodies[1].geometry = KnobGeometry{0, 1.0, 0.5};
    const RestartPoint d =
        restart_point_from_json(nlohmann::json::parse(restart_point_json(c).dump()));
    for (auto [x, y] : {std::pair{c.lx, d.lx},
                        {c.ly, d.ly},
                        {c.time, d.time},
                        {c.dt, d.dt},
                        {c.baro_mass, d.baro_mass},
                        {c.baro_damping, d.baro_damping}})
        EXPECT_TRUE(same_bits(x, y)) << x << " " << y;
    ASSERT_EQ(d.bodies.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
        const BodySpec &p = c.bodies[i], &q = d.bodies[i];
        for (auto [x, y] : {std::pair{p.x, q.x},
                            {p.y, q.y},
                            {p.theta, q.theta},
                            {p.vx, q.vx},
                            {p.vy, q.vy},
                            {p.omega, q.omega},
                            {p.mass, q.mass},
                            {p.inertia, q.inertia}})
            EXPECT_TRUE(same_bits(x, y)) << x << " " << y;
        EXPECT_EQ(p.geometry.n_knobs, q.geometry.n_knobs);
    }
}

// Saves of many fast parts are not each a rewrite of the whole file (a 400-point sweep spent
// 80% of its time rewriting its checkpoint, its cost the square of the points): writes take at
// most about 5% of the run, and flush() writes what is left, so a resume reads every part.
TEST(CrystallizeCheckpoint, ManyFastSavesAreWrittenInFewWritesAndFlushedWhole) {
    const std::string dir =
        (fs::temp_directory_path() / ("grains-ck-many-" + std::to_string(::getpid()))).string();
    fs::remove_all(dir);
    const SceneText t = scene_text("crystallize_umbrella.toml");
    const Scene a = parse_scene(t.text, t.source, {});
    const CheckpointEntryValidator any = [](std::size_t, const nlohmann::json&, bool) {};
    constexpr std::size_t n = 2000;
    {
        CrystallizeCheckpoint ck({dir, false}, crystallize_fingerprint(a), n, any);
        const nlohmann::json part = {{"values", std::vector<double>(300, 0.1)}};
        for (std::size_t i = 0; i < n; ++i)
            ck.save_finished(i, part);
        EXPECT_GE(ck.writes(), 1u); // the first save is written at once
        EXPECT_LT(ck.writes(), n / 10) << "a rewrite per save";
        ck.flush();
    }
    CrystallizeCheckpoint back({dir, true}, crystallize_fingerprint(a), n, any);
    EXPECT_EQ(back.resumed_finished(), n);
    fs::remove_all(dir);
    // An interrupt's summary lists what the file holds, and from then on each save is written
    // at once: the file never holds fewer parts than a summary says.
    {
        CrystallizeCheckpoint ck({dir, false}, crystallize_fingerprint(a), n, any);
        const nlohmann::json part = {{"values", std::vector<double>(300, 0.1)}};
        for (std::size_t i = 0; i < n / 2; ++i)
            ck.save_finished(i, part);
        const auto listed = ck.finished_on_disk();
        EXPECT_EQ(listed.size(), n / 2);
        const std::size_t before = ck.writes();
        for (std::size_t i = n / 2; i < n / 2 + 5; ++i)
            ck.save_finished(i, part);
        EXPECT_EQ(ck.writes(), before + 5);
        EXPECT_EQ(ck.written_finished(), n / 2 + 5);
    }
    fs::remove_all(dir);
}

TEST(CrystallizeCheckpoint, ResumeRefusesAnotherRunNamingTheKeysThatDiffer) {
    const std::string dir =
        (fs::temp_directory_path() / ("grains-ck-" + std::to_string(::getpid()))).string();
    fs::remove_all(dir);
    const SceneText t = scene_text("crystallize_umbrella.toml");
    const Scene a = parse_scene(t.text, t.source, {});
    const Scene b = parse_scene(t.text, t.source, {"crystallize.seed=7"});
    const CheckpointEntryValidator any = [](std::size_t, const nlohmann::json&, bool) {};
    {
        CrystallizeCheckpoint ck({dir, false}, crystallize_fingerprint(a), 4, any);
        ck.save_finished(0, {{"x", 1}});
        ck.save_progress(1, {{"round", 3}});
    }
    auto refusal = [&](const Scene& s) {
        try {
            CrystallizeCheckpoint ck({dir, true}, crystallize_fingerprint(s), 4, any);
        } catch (const SceneError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    const std::string seed = refusal(b);
    EXPECT_NE(seed.find("crystallize.seed: 1 in the checkpoint, 7 now"), std::string::npos) << seed;
    const std::string copies = refusal(parse_scene(t.text, t.source, {"crystallize.copies=2"}));
    EXPECT_NE(copies.find("crystallize.copies"), std::string::npos) << copies;
    // The run is the resolved scene: another path, a comment, or the same overrides in another
    // order (or a key set to its default) is the same run.
    Scene other = a;
    other.source = "elsewhere.toml";
    EXPECT_EQ(refusal(other), "");
    EXPECT_EQ(refusal(parse_scene(t.text + "\n# edited\n", t.source, {})), "");
    {
        const Scene x =
            parse_scene(t.text, t.source, {"crystallize.seed=7", "crystallize.copies=2"});
        const Scene y =
            parse_scene(t.text, t.source, {"crystallize.copies=2", "crystallize.seed=7"});
        EXPECT_EQ(crystallize_fingerprint(x), crystallize_fingerprint(y));
    }
    // The same run resumes with what was saved.
    CrystallizeCheckpoint ck({dir, true}, crystallize_fingerprint(a), 4, any);
    ASSERT_NE(ck.finished(0), nullptr);
    EXPECT_EQ((*ck.finished(0))["x"], 1);
    ASSERT_NE(ck.in_progress(1), nullptr);
    EXPECT_EQ((*ck.in_progress(1))["round"], 3);
    EXPECT_EQ(ck.finished(1), nullptr);
    fs::remove_all(dir);
    EXPECT_NE(refusal(a).find("no checkpoint"), std::string::npos);
    // Seeds beyond 2^53 are told apart in the text too (as doubles both read 9007199254740992).
    {
        CrystallizeCheckpoint big({dir, false},
                                  crystallize_fingerprint(parse_scene(
                                      t.text, t.source, {"crystallize.seed=9007199254740992"})),
                                  4, any);
        big.save_finished(0, {{"x", 1}});
    }
    const std::string near =
        refusal(parse_scene(t.text, t.source, {"crystallize.seed=9007199254740993"}));
    EXPECT_NE(
        near.find("crystallize.seed: 9007199254740992 in the checkpoint, 9007199254740993 now"),
        std::string::npos)
        << near;
    fs::remove_all(dir);
    // 100000 and 1e5 are one value, in the hash and in the refusal's text: only the seed differs.
    {
        CrystallizeCheckpoint whole({dir, false},
                                    crystallize_fingerprint(parse_scene(
                                        t.text, t.source, {"crystallize.quench_time=100000"})),
                                    4, any);
        whole.save_finished(0, {{"x", 1}});
    }
    const std::string seed_only = refusal(
        parse_scene(t.text, t.source, {"crystallize.quench_time=1e5", "crystallize.seed=7"}));
    EXPECT_NE(seed_only.find("crystallize.seed: 1 in the checkpoint, 7 now"), std::string::npos)
        << seed_only;
    EXPECT_EQ(seed_only.find("quench_time"), std::string::npos) << seed_only;
    EXPECT_EQ(refusal(parse_scene(t.text, t.source, {"crystallize.quench_time=1e5"})), "");
    fs::remove_all(dir);
}

// A short umbrella run: small enough for a unit test, long enough for several rounds.
const std::vector<std::string> kShortUmbrella = {
    "crystallize.initial_conditions=2",  "crystallize.copies=3",
    "crystallize.melt_time=40",          "crystallize.round_time=15",
    "crystallize.stop_temperature=2e-5", "crystallize.sample_every=100"};

MeasureResult run_short(const std::vector<std::string>& sets, int threads) {
    const SceneText t = scene_text("crystallize_umbrella.toml");
    const Scene sc = parse_scene(t.text, t.source, sets);
    return find_measurement("crystallize").run(MeasureInput{sc, t, sets, threads, false});
}

TEST(Umbrella, OneAndTwoThreadsGiveTheSameBits) {
    MeasureResult one = run_short(kShortUmbrella, 1);
    MeasureResult two = run_short(kShortUmbrella, 2);
    one.summary.erase("wall_seconds");
    two.summary.erase("wall_seconds");
    one.summary.erase("all_runs_wall_seconds");
    two.summary.erase("all_runs_wall_seconds");
    EXPECT_EQ(one.summary.dump(), two.summary.dump());
    ASSERT_EQ(one.tables.size(), two.tables.size());
    for (std::size_t k = 0; k < one.tables.size(); ++k) {
        ASSERT_EQ(one.tables[k].rows.size(), two.tables[k].rows.size());
        for (std::size_t i = 0; i < one.tables[k].rows.size(); ++i)
            for (std::size_t c = 0; c < one.tables[k].rows[i].size(); ++c)
                EXPECT_TRUE(same_bits(one.tables[k].rows[i][c], two.tables[k].rows[i][c]));
    }
}

// Every won round lowers N_kk by at least delta_n N from the round's start (the previous
// winner's N_kk), in simulated time within the round's budget, and the path's time runs on.
TEST(Umbrella, EveryRoundLowersNkkWithinItsBudget) {
    const MeasureResult r = run_short(kShortUmbrella, 2);
    const double dt = r.summary["dt"].get<double>();
    long won = 0;
    for (const auto& ic : r.summary["initial_conditions"]) {
        const auto& w = ic["winners"];
        for (std::size_t k = 0; k < w.size(); ++k) {
            EXPECT_LE(w[k]["steps"].get<double>() * dt, 15.0 + 1e-9);
            EXPECT_EQ(w[k]["round"].get<std::size_t>(), k);
            if (k > 0) {
                EXPECT_LE(w[k]["nkk"].get<long>(), w[k - 1]["nkk"].get<long>() - 1);
            }
            ++won;
        }
        EXPECT_EQ(ic["rounds"].get<std::size_t>(), w.size());
    }
    EXPECT_GE(won, 2) << "too few rounds won to test anything: lengthen the run";
    const auto& rows = r.tables[0].rows;
    for (std::size_t i = 1; i < rows.size(); ++i)
        if (rows[i][0] == rows[i - 1][0]) {
            EXPECT_GE(rows[i][1], rows[i - 1][1]) << "time runs backwards at row " << i;
        }
}

// Round 0 of umbrella sampling, brute force: each hot start run alone (the same melt, steps and
// checks) through the round's budget. Per copy: the first step at which N_kk has been at least
// one pair below its own liquid's at every check for `persist` steps (0: the first such check;
// -1: none), and N_kk at the round's end.
struct RoundZeroCopy {
    long first = -1, end_nkk = 0;
};
std::vector<RoundZeroCopy> round_zero_alone(const std::vector<std::string>& sets,
                                            double persist_time) {
    const SceneText t = scene_text("crystallize_umbrella.toml");
    const Scene sc = parse_scene(t.text, t.source, sets);
    const Snapshot lattice = build_snapshot(sc);
    const Mixture m0 = make_mixture(sc, lattice, 0, 0);
    const double dt = crystallize_dt(sc, make_body_state(lattice.box, sc.law.eps, m0.bodies));
    const long every = sc.crystallize.watch_every;
    const long budget = static_cast<long>(std::ceil(sc.crystallize.round_time / dt));
    const long persist = static_cast<long>(std::ceil(persist_time / dt));
    std::vector<RoundZeroCopy> out;
    std::size_t melt_rows = 0; // copy 0's melt, extended as cooling's; the others as long
    for (long k = 0; k < sc.crystallize.copies; ++k) {
        const Mixture m = make_mixture(sc, lattice, 0, static_cast<std::size_t>(k));
        Simulation sim =
            start_trajectory(sc, lattice.box, start_point(sc, lattice.box, m, dt), false);
        std::vector<PathSample> rows; // the copies' melt: thermostatted, the box's noise on
        (void)melt(sim, sc, m, 0, static_cast<std::size_t>(k), rows, k == 0);
        if (k == 0)
            melt_rows = rows.size();
        while (rows.size() < melt_rows)
            melt_more(sim, sc, m0, rows);
        EXPECT_EQ(rows.size(), melt_rows);
        start_cooling(sim, sc);
        const long start = static_cast<long>(mixture_nkk(sim.state(), m0, 1.0).n_kk);
        RoundZeroCopy r;
        long below_since = -1;
        for (long s = every; s <= budget; s += every) {
            sim.advance(every);
            const long nkk = static_cast<long>(mixture_nkk(sim.state(), m0, 1.0).n_kk);
            if (nkk > start - 1) {
                below_since = -1;
                continue;
            }
            if (below_since < 0)
                below_since = s;
            if (r.first < 0 && s - below_since >= persist) {
                r.first = s;
                break;
            }
        }
        if (r.first < 0) { // to the round's end: the steps left after the last check
            sim.advance(budget - budget / every * every);
            r.end_nkk = static_cast<long>(mixture_nkk(sim.state(), m0, 1.0).n_kk);
        }
        out.push_back(r);
    }
    return out;
}

// The earliest in simulated time, ties to the lowest copy, whatever finished first on the wall
// clock.
void expect_first_winner(const std::vector<std::string>& sets, double persist_time) {
    const MeasureResult r = run_short(sets, 2);
    const auto& winners = r.summary["initial_conditions"][0]["winners"];
    ASSERT_GE(winners.size(), 1u) << "no round was won: nothing to check";
    const std::vector<RoundZeroCopy> alone = round_zero_alone(sets, persist_time);
    long best_step = -1, best_copy = -1;
    for (std::size_t k = 0; k < alone.size(); ++k)
        if (alone[k].first >= 0 && (best_step < 0 || alone[k].first < best_step)) {
            best_step = alone[k].first;
            best_copy = static_cast<long>(k);
        }
    ASSERT_GE(best_copy, 0);
    EXPECT_FALSE(winners[0]["held"].get<bool>());
    EXPECT_EQ(winners[0]["copy"].get<long>(), best_copy);
    EXPECT_EQ(winners[0]["steps"].get<long>(), best_step);
}

const std::vector<std::string> kRoundZero = {
    "crystallize.initial_conditions=1",  "crystallize.copies=4",
    "crystallize.melt_time=40",          "crystallize.round_time=15",
    "crystallize.stop_temperature=2e-5", "crystallize.sample_every=100"};

TEST(Umbrella, TheFirstRoundsWinnerIsTheEarliestCrossingInSimulatedTime) {
    expect_first_winner(kRoundZero, 0.0);
}

// selection = "persistent": the winner is the first whose drop held at every check for
// persist_time (steps counted from the check that first saw it).
TEST(Umbrella, APersistentDropWinsOnlyOnceItHeldForItsWindow) {
    std::vector<std::string> sets = kRoundZero;
    sets.push_back("crystallize.selection=persistent");
    sets.push_back("crystallize.persist_time=3");
    sets.push_back("crystallize.round_time=40");
    expect_first_winner(sets, 3.0);
}

// select_until_cold: a round with no drop carries on with the copy lowest in N_kk at its end
// (ties: the lowest copy), and selection does not stop there.
TEST(Umbrella, ARoundWithoutADropHoldsTheLowestCopy) {
    std::vector<std::string> sets = kRoundZero;
    sets.push_back("crystallize.round_time=0.5");
    sets.push_back("crystallize.select_until_cold=true");
    sets.push_back("crystallize.max_time=2");
    const MeasureResult r = run_short(sets, 2);
    const auto& ic = r.summary["initial_conditions"][0];
    const std::vector<RoundZeroCopy> alone = round_zero_alone(sets, 0.0);
    long low = -1;
    for (std::size_t k = 0; k < alone.size(); ++k) {
        ASSERT_LT(alone[k].first, 0) << "copy " << k << " dropped: the round is not held";
        if (low < 0 || alone[k].end_nkk < alone[static_cast<std::size_t>(low)].end_nkk)
            low = static_cast<long>(k);
    }
    const auto& w = ic["winners"];
    ASSERT_GE(w.size(), 2u) << "selection stopped after a held round";
    EXPECT_TRUE(w[0]["held"].get<bool>());
    EXPECT_EQ(w[0]["copy"].get<long>(), low);
    EXPECT_EQ(w[0]["nkk"].get<long>(), alone[static_cast<std::size_t>(low)].end_nkk);
    EXPECT_NE(ic["stopped_by"].get<std::string>(), "no crossing within crystallize.round_time");
}

// The inherent structure of a configuration at rest is itself: the quench on a copy finds it at
// rest within its first sample interval and counts the same N_kk; the configuration it was
// given is left bit for bit as it was. (From the liquid at p = 5e-3 the quench creeps: the
// enthalpy landscape of the loose packing is nearly flat, and at b = 0.3 it came to rest only
// after ~800 time units, so a liquid's quench is a budget, not a minimum.)
TEST(InherentStructure, ARestingPackingIsItsOwn) {
    const SceneText t = scene_text("crystallize_umbrella.toml");
    const Scene sc = parse_scene(t.text, t.source, kRoundZero);
    const Snapshot lattice = build_snapshot(sc);
    const Mixture m = make_mixture(sc, lattice, 0, 0);
    const double dt = crystallize_dt(sc, make_body_state(lattice.box, sc.law.eps, m.bodies));
    Simulation sim = start_trajectory(sc, lattice.box, start_point(sc, lattice.box, m, dt), false);
    std::vector<PathSample> rows;
    (void)melt(sim, sc, m, 0, 0, rows, false);
    const std::vector<double> x(sim.state().xr.begin(), sim.state().xr.end());
    const InherentNkk hot = inherent_nkk(sim, sc, lattice.box, m);
    EXPECT_FALSE(hot.at_rest) << "the liquid came to rest: the test below checks less than it says";
    for (std::size_t i = 0; i < x.size(); ++i)
        ASSERT_TRUE(same_bits(x[i], sim.state().xr[i])) << "the quench moved grain " << i;
    // Brought to rest by hand (damping 0.3 for 1500 time units), then quenched: nothing moves.
    start_cooling(sim, sc);
    sim.set_damping(0.3);
    sim.set_rotational_damping(0.3);
    sim.advance(static_cast<long>(1500.0 / dt));
    ASSERT_LT(kinetic_temperature(sim.state(), true).temperature, 1e-20);
    const long here = static_cast<long>(mixture_nkk(sim.state(), m, 1.0).n_kk);
    const InherentNkk cold = inherent_nkk(sim, sc, lattice.box, m);
    EXPECT_TRUE(cold.at_rest) << "T " << cold.temperature << " p " << measured_pressure(sim);
    EXPECT_EQ(cold.nkk, here);
    EXPECT_LE(cold.time, static_cast<double>(sc.crystallize.sample_every) * dt * (1.0 + 1e-9));
}

// Paired starts: umbrella sampling's liquid is the cooling's initial condition's melt, sample
// for sample and bit for bit, also when the melt is extended until stationary (a tolerance
// tight enough that it is), and its melt record is the cooling's.
TEST(Umbrella, ItsLiquidIsTheCoolingsMeltBitForBit) {
    std::vector<std::string> sets = kShortUmbrella;
    sets.push_back("crystallize.melt_tolerance=0.001");
    const MeasureResult u = run_short(sets, 2);
    sets.push_back("crystallize.method=cooling");
    const MeasureResult c = run_short(sets, 2);
    const auto& ue = u.summary["initial_conditions"];
    const auto& ce = c.summary["initial_conditions"];
    ASSERT_EQ(ue.size(), ce.size());
    bool extended = false;
    for (std::size_t i = 0; i < ue.size(); ++i) {
        EXPECT_EQ(ue[i]["melt"].dump(), ce[i]["melt"].dump()) << "initial condition " << i;
        EXPECT_TRUE(same_bits(ue[i]["liquid_nkk_over_n"].get<double>(),
                              ce[i]["liquid_nkk_over_n"].get<double>()));
        extended = extended || ce[i]["melt"]["time"].get<double>() > 40.0 + 1.0;
    }
    EXPECT_TRUE(extended) << "no melt was extended: the test checks less than it says";
    // crystallize_ensemble.csv: ic, time, area, phi, phase, round, pressure.
    auto melt_rows = [](const MeasureResult& r) {
        std::vector<std::vector<double>> out;
        for (const auto& row : r.tables[1].rows)
            if (row[4] == 0.0)
                out.push_back(row);
        return out;
    };
    const auto a = melt_rows(u), b = melt_rows(c);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 4u);
    for (std::size_t i = 0; i < a.size(); ++i)
        for (std::size_t k = 0; k < a[i].size(); ++k)
            EXPECT_TRUE(same_bits(a[i][k], b[i][k])) << "melt row " << i << " column " << k;
}

// Local hexatic order, closed forms: 1 on a perfect periodic hexagonal lattice (six neighbours
// 60 degrees apart); 0 on a square lattice (four at 90 degrees: 1 - 1 + 1 - 1; its zero-length
// diagonal Voronoi edges are not neighbours).
TEST(CrystallizePsi6, OneOnAHexagonalLatticeZeroOnASquareOne) {
    Mixture m;
    BodySpec b;
    std::vector<BodySpec> bodies;
    const int nx = 6, ny = 6;
    for (int r = 0; r < ny; ++r)
        for (int c = 0; c < nx; ++c) {
            b.x = c + 0.5 * (r % 2) + 0.25;
            b.y = (r + 0.5) * std::sqrt(3.0) / 2.0;
            bodies.push_back(b);
        }
    for (std::size_t i = 0; i < bodies.size(); ++i)
        m.core.push_back(i);
    m.knobbed.assign(bodies.size(), false);
    const State hex =
        make_body_state(Box{6.0, 6.0 * std::sqrt(3.0) / 2.0, true, true}, 1.0, bodies);
    EXPECT_NEAR(local_psi6(hex, m, 1.0), 1.0, 1e-12);
    for (int r = 0; r < ny; ++r)
        for (int c = 0; c < nx; ++c) {
            bodies[static_cast<std::size_t>(r * nx + c)].x = c + 0.5;
            bodies[static_cast<std::size_t>(r * nx + c)].y = r + 0.5;
        }
    const State square = make_body_state(Box{6.0, 6.0, true, true}, 1.0, bodies);
    EXPECT_NEAR(local_psi6(square, m, 1.0), 0.0, 1e-12);
}

// Cooled at constant pressure, the cold solid's pressure (kinetic term included) is the
// target's: the barostat's fixed point, checked with the engine's independent pressure sum.
TEST(CrystallizeConstantPressure, TheColdSolidHoldsTheTargetPressure) {
    const SceneText t = scene_text("crystallize_pressure.toml");
    const Scene sc = parse_scene(t.text, t.source, {});
    const Snapshot lattice = build_snapshot(sc);
    const Mixture m = make_mixture(sc, lattice, 0, 0);
    const RestartPoint c = start_point(
        sc, lattice.box, m, crystallize_dt(sc, make_body_state(lattice.box, sc.law.eps, m.bodies)));
    Simulation sim = start_trajectory(sc, lattice.box, c, true);
    const double a0 = sim.state().box.area();
    // The box rings about its fixed point as the solid forms and settles within ~1000 time.
    sim.advance(static_cast<long>(1000.0 / c.dt));
    EXPECT_LT(kinetic_temperature(sim.state(), true).temperature, 1e-15);
    const ForceTotals f = sim.compute_forces_and_totals();
    EXPECT_NEAR(pressure_with_kinetic(sim.state(), f) / sc.crystallize.pressure, 1.0, 1e-3);
    EXPECT_LT(sim.state().box.area(), 0.8 * a0); // it compressed from the opened cell
}

// The melt under the Langevin thermostat (crystallize.thermostat = "langevin") on the periodic
// box of knobbed grains: its bath exchanges momentum, so the samples count 2 N translational
// degrees of freedom (2 (N - 1) would read 30 / 29 of T: 3.4% high), and the second half of each
// of four melts has the thermostat's temperature within its error; the cooling then starts
// from zero total momentum, as after a Bussi melt.
TEST(CrystallizeConstantPressure, ALangevinMeltHoldsTheTargetTemperature) {
    const SceneText t = scene_text("crystallize_pressure.toml");
    const Scene sc = parse_scene(t.text, t.source,
                                 {"crystallize.thermostat=langevin", "crystallize.melt_time=600"});
    const Snapshot lattice = build_snapshot(sc);
    std::vector<double> temperatures;
    for (std::size_t ic = 0; ic < 4; ++ic) {
        const Mixture m = make_mixture(sc, lattice, ic, 0);
        const RestartPoint c =
            start_point(sc, lattice.box, m,
                        crystallize_dt(sc, make_body_state(lattice.box, sc.law.eps, m.bodies)));
        Simulation sim = start_trajectory(sc, lattice.box, c, false);
        std::vector<PathSample> path;
        (void)melt(sim, sc, m, ic, 0, path, false);
        const KineticTemperature free = kinetic_temperature(sim.state(), false);
        EXPECT_EQ(sample_of(sim, m, sc.lattice.sigma, sim.time(), 0, 0).temperature,
                  free.temperature);
        for (std::size_t i = path.size() / 2; i < path.size(); ++i)
            temperatures.push_back(path[i].temperature);
        start_cooling(sim, sc);
        double px = 0.0, py = 0.0;
        for (std::size_t i = 0; i < sim.state().size(); ++i)
            if (std::isfinite(sim.state().inv_mass[i])) {
                px += sim.state().vx[i] / sim.state().inv_mass[i];
                py += sim.state().vy[i] / sim.state().inv_mass[i];
            }
        EXPECT_LT(std::hypot(px, py), 1e-15);
    }
    const double mean = test::independent_mean(temperatures).mean;
    const double error = test::blocking_error(temperatures);
    const double target = sc.crystallize.start_temperature;
    std::printf("Langevin melt, 4 x 30 knobbed grains: <T> = %.5g +- %.2g (target %.5g)\n", mean,
                error, target);
    EXPECT_LT(std::abs(mean - target), 3.0 * error);
    EXPECT_LT(error, 0.008 * target); // a 3.4% bias then fails by more than three of these
}

} // namespace
} // namespace grains
