#include "parallel/parallel_jobs.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <new>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <thread>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "nonfinite.hpp"
#include "parallel/deal_units.hpp"
#include "parallel/partition.hpp"
#include "parallel/progress.hpp"
#include "parallel/run_timing.hpp"
#include "protocols/errors.hpp"
#include "protocols/scene.hpp"
#include "timings.hpp"

namespace grains {

namespace {

// Runs job(units[k]) for every k on `threads` workers into out[k]; after(k) runs under a lock
// once job k is done.
void run_units(const std::vector<std::size_t>& units, int threads,
               const std::function<nlohmann::json(std::size_t)>& job,
               const std::function<void(std::size_t unit)>& after, std::vector<JobResult>& out) {
    out.resize(units.size());
    std::mutex m;
    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(std::size_t(0), units.size(), [&](std::size_t k) {
            const auto t0 = std::chrono::steady_clock::now();
            try {
                out[k].value = job(units[k]);
            } catch (const std::exception& e) {
                out[k].error = std::current_exception();
                out[k].message = e.what();
            } catch (...) {
                out[k].error = std::current_exception();
                out[k].message = "unknown error";
            }
            out[k].seconds = seconds_since(t0);
            std::lock_guard<std::mutex> lk(m);
            after(units[k]);
        });
    });
}

// An error crosses ranks as its message and the name of its type, so that rethrow_first_error
// gives the exit status a single process gives.
std::string error_kind(const std::exception_ptr& e) {
    try {
        std::rethrow_exception(e);
    } catch (const SceneError&) {
        return "scene";
    } catch (const OutputError&) {
        return "output";
    } catch (const NonFiniteState&) {
        return "nonfinite_state";
    } catch (const NonFiniteResult&) {
        return "nonfinite_result";
    } catch (const PartialFailure&) {
        return "partial";
    } catch (const std::bad_alloc&) {
        return "bad_alloc";
    } catch (...) {
        return "runtime";
    }
}

std::exception_ptr make_error(const std::string& kind, const std::string& m) {
    if (kind == "scene")
        return std::make_exception_ptr(SceneError(m));
    if (kind == "output")
        return std::make_exception_ptr(OutputError(m));
    if (kind == "nonfinite_state")
        return std::make_exception_ptr(NonFiniteState(m));
    if (kind == "nonfinite_result")
        return std::make_exception_ptr(NonFiniteResult(m));
    if (kind == "partial")
        return std::make_exception_ptr(PartialFailure(m));
    if (kind == "bad_alloc")
        return std::make_exception_ptr(std::bad_alloc());
    return std::make_exception_ptr(std::runtime_error(m));
}

// [unit, value] or [unit, null, kind, message, rank]; CBOR keeps every double's bits (and NaN).
nlohmann::json encode(std::size_t unit, const JobResult& r) {
    if (r.ok())
        return {unit, r.value};
    return {unit, nullptr, error_kind(r.error), r.message, r.rank};
}

void decode(const nlohmann::json& e, JobResult& r) {
    if (e.size() == 2) {
        r.value = e[1];
        return;
    }
    r.message = e[3].get<std::string>();
    r.error = make_error(e[2].get<std::string>(), r.message);
    r.rank = e[4].get<int>();
}

// What a rank spent on its share, as it travels to rank 0 beside its results.
nlohmann::json encode_share(const RankShare& s) {
    nlohmann::json units = nlohmann::json::array();
    for (const auto& [u, sec] : s.unit_seconds)
        units.push_back({u, sec});
    return {{"wall", s.wall},
            {"analysis", s.analysis},
            {"forces", s.engine.forces},
            {"lists", s.engine.neighbour_lists},
            {"integration", s.engine.integration},
            {"sampling", s.engine.sampling},
            {"loop", s.engine.loop},
            {"steps", s.engine.steps},
            {"kernels", s.engine.kernels.n},
            {"unit_count", s.units},
            {"units", units}};
}

RankShare decode_share(const nlohmann::json& j) {
    RankShare s;
    s.wall = j["wall"].get<double>();
    s.analysis = j["analysis"].get<double>();
    s.engine.forces = j["forces"].get<double>();
    s.engine.neighbour_lists = j["lists"].get<double>();
    s.engine.integration = j["integration"].get<double>();
    s.engine.sampling = j["sampling"].get<double>();
    s.engine.loop = j["loop"].get<double>();
    s.engine.steps = j["steps"].get<long>();
    s.engine.kernels.n = j["kernels"].get<decltype(s.engine.kernels.n)>();
    s.units = j["unit_count"].get<long>();
    for (const auto& u : j["units"])
        s.unit_seconds.emplace_back(u[0].get<std::size_t>(), u[1].get<double>());
    return s;
}

// A unit's error as it crosses a team: its kind and message.
std::string team_error_bytes(const std::exception_ptr& e, const std::string& message) {
    return nlohmann::json{error_kind(e), message}.dump();
}

void set_team_error(const partition::TeamFailure& f, JobResult& r) {
    const nlohmann::json j = nlohmann::json::parse(f.error);
    r.value = nullptr;
    r.message = j[1].get<std::string>();
    r.error = make_error(j[0].get<std::string>(), r.message);
    r.rank = f.rank;
}

// True while a dealt run is under way: a dealt call from inside one of its jobs runs locally.
std::atomic<bool> g_dealing{false};

int rank_hook(const char* name) {
    const char* v = std::getenv(name);
    return v ? std::atoi(v) : -1;
}

// job, except that on the rank named by GRAINS_TEST_THROW_RANK the second unit it starts throws.
std::function<nlohmann::json(std::size_t)>
with_throw_hook(const std::function<nlohmann::json(std::size_t)>& job) {
    if (rank_hook("GRAINS_TEST_THROW_RANK") != partition::rank())
        return job;
    auto started = std::make_shared<std::atomic<int>>(0);
    return [job, started](std::size_t u) {
        if (++*started == 2)
            throw std::runtime_error("GRAINS_TEST_THROW_RANK: unit " + std::to_string(u) +
                                     " failed on purpose");
        return job(u);
    };
}

// The units of a team run by all its members, one after another on the main thread (the job
// talks to the team). A unit failing on any member fails on all of them, with that member's
// error, and the team goes on with its next unit.
void run_team_units(const partition::Team& team, const std::vector<std::size_t>& units, int threads,
                    const std::function<nlohmann::json(std::size_t)>& job,
                    const std::function<void(std::size_t unit)>& after,
                    std::vector<JobResult>& out) {
    tbb::task_arena arena(threads);
    out.resize(units.size());
    for (std::size_t k = 0; k < units.size(); ++k) {
        JobResult& r = out[k];
        const auto t0 = std::chrono::steady_clock::now();
        std::optional<partition::TeamFailure> failed;
        try {
            arena.execute([&] { r.value = job(units[k]); });
            failed = partition::team_end_unit(team, nullptr);
        } catch (const partition::TeamMateFailed& f) {
            failed = f.failure;
        } catch (const std::exception& e) {
            const std::string bytes = team_error_bytes(std::current_exception(), e.what());
            failed = partition::team_end_unit(team, &bytes);
        } catch (...) {
            const std::string bytes = team_error_bytes(std::current_exception(), "unknown error");
            failed = partition::team_end_unit(team, &bytes);
        }
        if (failed)
            set_team_error(*failed, r);
        r.seconds = seconds_since(t0);
        after(units[k]);
    }
}

// GRAINS_PARTITION_STATS: the bytes gathered, each rank's share and every unit's seconds.
void print_partition_stats(const std::string& label, std::size_t count,
                           const std::vector<RankShare>& shares, std::size_t bytes) {
    std::fprintf(stderr, "partition: %s: %zu jobs on %d ranks, %zu bytes gathered\n", label.c_str(),
                 count, partition::size(), bytes);
    for (std::size_t r = 0; r < shares.size(); ++r) {
        std::fprintf(stderr, "partition: rank %zu: %.3f s share, units", r, shares[r].wall);
        for (const auto& [u, sec] : shares[r].unit_seconds)
            std::fprintf(stderr, " %zu:%.3f", u, sec);
        std::fprintf(stderr, "\n");
    }
}

} // namespace

std::vector<JobResult> run_parallel_jobs(std::size_t count, int threads, const std::string& label,
                                         const std::function<nlohmann::json(std::size_t)>& job,
                                         bool progress, std::size_t restored,
                                         const std::vector<double>& costs) {
    if (!costs.empty() && costs.size() != count)
        throw std::logic_error("run_parallel_jobs: " + std::to_string(costs.size()) +
                               " costs for " + std::to_string(count) + " jobs");
    std::vector<std::size_t> units(count);
    for (std::size_t i = 0; i < count; ++i)
        units[i] = i;
    // With costs the bar counts work, not jobs: a sweep whose last points cost three times
    // its first ones had its ETA a third short. A restored job's cost is 0 (costs' contract).
    const bool weighed = !costs.empty();
    double total = static_cast<double>(count);
    if (weighed)
        total = std::accumulate(costs.begin(), costs.end(), 0.0);
    Progress bar(label, total, progress, weighed ? 0.0 : static_cast<double>(restored));
    double done = 0.0;
    std::vector<JobResult> out;
    run_units(
        units, threads, job,
        [&](std::size_t unit) {
            done += weighed ? costs[unit] : 1.0;
            bar.update(done);
        },
        out);
    bar.finish();
    return out;
}

std::vector<JobResult> run_dealt_jobs(std::size_t count, int threads, const std::string& label,
                                      const std::function<nlohmann::json(std::size_t)>& job,
                                      bool progress, int ranks_per_job,
                                      const std::vector<double>& costs, std::size_t restored) {
    if (partition::size() == 1 || g_dealing.exchange(true))
        return run_parallel_jobs(count, threads, label, job, progress, restored, costs);
    struct Release {
        ~Release() { g_dealing = false; }
    } release;
    if (!costs.empty() && costs.size() != count)
        throw std::logic_error("run_dealt_jobs: " + std::to_string(costs.size()) + " costs for " +
                               std::to_string(count) + " units");
    const partition::Team team = partition::team_of(ranks_per_job);
    const std::vector<int> owner =
        deal_by_cost(costs.empty() ? std::vector<double>(count, 1.0) : costs, team.count);
    const std::vector<std::size_t> mine = units_of(owner, team.index);
    Progress bar(label, static_cast<double>(count), progress && partition::is_root(),
                 static_cast<double>(restored));
    partition::ProgressCounter counter;
    const std::thread::id main_thread = std::this_thread::get_id();
    const bool abort_after_first = rank_hook("GRAINS_TEST_ABORT_RANK") == partition::rank();
    long done = 0;
    auto after = [&](std::size_t) {
        ++done;
        if (abort_after_first) // a rank that dies: nothing of it reaches the others
            partition::abort_all("GRAINS_TEST_ABORT_RANK: stopped after its first job",
                                 kExitRuntime);
        if (std::this_thread::get_id() == main_thread) // only the main thread calls MPI
            bar.update(static_cast<double>(counter.report(team.rank == 0 ? done : 0)));
    };
    // This rank's share: its wall time and what the engine and the analysis spent in it.
    const AppClock* clock = command_clock(); // none: a library call, its shares unmeasured
    const Timings engine0 = clock ? clock->engine().total() : Timings{};
    const double analysis0 = clock ? clock->seconds(AppPhase::analysis) : 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<JobResult> local;
    const auto hooked = with_throw_hook(job);
    if (team.size == 1)
        run_units(mine, threads, hooked, after, local);
    else
        run_team_units(team, mine, threads, hooked, after, local);
    RankShare share;
    share.wall = seconds_since(t0);
    share.engine = clock ? clock->engine().total() - engine0 : Timings{};
    share.analysis = clock ? clock->seconds(AppPhase::analysis) - analysis0 : 0.0;
    share.units = static_cast<long>(mine.size());
    for (std::size_t k = 0; k < mine.size(); ++k) {
        if (local[k].rank < 0) // not a team mate's error: this rank's
            local[k].rank = partition::rank();
        if (team.rank == 0) // a team's unit is counted once
            share.unit_seconds.emplace_back(mine[k], local[k].seconds);
    }
    counter.close();
    nlohmann::json mine_json = {{"results", nlohmann::json::array()},
                                {"share", encode_share(share)}};
    for (std::size_t k = 0; team.rank == 0 && k < mine.size(); ++k)
        mine_json["results"].push_back(encode(mine[k], local[k]));
    const std::vector<std::uint8_t> cbor = nlohmann::json::to_cbor(mine_json);
    const std::vector<std::string> parts =
        partition::gather_to_root(std::string(cbor.begin(), cbor.end()));
    std::string assembled; // rank 0: every result in unit order
    if (partition::is_root()) {
        nlohmann::json all = nlohmann::json::array();
        std::vector<nlohmann::json> by_unit(count);
        std::vector<RankShare> shares;
        for (const std::string& p : parts) {
            nlohmann::json part = nlohmann::json::from_cbor(p);
            shares.push_back(decode_share(part["share"]));
            for (nlohmann::json& e : part["results"]) {
                const auto unit = e[0].get<std::size_t>(); // before e is moved from
                by_unit[unit] = std::move(e);
            }
        }
        add_rank_shares(shares);
        for (nlohmann::json& e : by_unit)
            all.push_back(std::move(e));
        const std::vector<std::uint8_t> b = nlohmann::json::to_cbor(all);
        assembled.assign(b.begin(), b.end());
        if (std::getenv("GRAINS_PARTITION_STATS"))
            print_partition_stats(label, count, shares, assembled.size());
    }
    const nlohmann::json all = nlohmann::json::from_cbor(partition::broadcast(assembled));
    std::vector<JobResult> out(count);
    for (std::size_t u = 0; u < count; ++u)
        decode(all[u], out[u]);
    bar.finish();
    return out;
}

void rethrow_first_output_error(const std::vector<JobResult>& results) {
    for (const JobResult& r : results)
        if (r.error && error_kind(r.error) == "output" && r.message.rfind("not run:", 0) != 0)
            throw OutputError(r.message);
}

void rethrow_first_error(const std::vector<JobResult>& results) {
    for (const JobResult& r : results) {
        if (!r.error)
            continue;
        if (r.rank < 0 || partition::size() == 1)
            std::rethrow_exception(r.error);
        // The same kind of error (the same exit status), naming the rank it happened on.
        std::rethrow_exception(make_error(
            error_kind(r.error), "rank " + std::to_string(r.rank) + " of " +
                                     std::to_string(partition::size()) + ": " + r.message));
    }
}

} // namespace grains
