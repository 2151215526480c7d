#include "parallel_jobs.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <new>
#include <thread>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "checks.hpp"
#include "nonfinite.hpp"
#include "output.hpp"
#include "partition.hpp"
#include "scene.hpp"

namespace grains {

namespace {

// Runs job(units[k]) for every k on `threads` workers into out[k]; after(k) runs under a lock
// once job k is done.
void run_units(const std::vector<std::size_t>& units, int threads,
               const std::function<nlohmann::json(std::size_t)>& job,
               const std::function<void()>& after, std::vector<JobResult>& out) {
    out.resize(units.size());
    std::mutex m;
    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(std::size_t(0), units.size(), [&](std::size_t k) {
            try {
                out[k].value = job(units[k]);
            } catch (const std::exception& e) {
                out[k].error = std::current_exception();
                out[k].message = e.what();
            } catch (...) {
                out[k].error = std::current_exception();
                out[k].message = "unknown error";
            }
            std::lock_guard<std::mutex> lk(m);
            after();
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

// [unit, value] or [unit, null, kind, message]; CBOR keeps every double's bits (and NaN).
nlohmann::json encode(std::size_t unit, const JobResult& r) {
    if (r.ok())
        return {unit, r.value};
    return {unit, nullptr, error_kind(r.error), r.message};
}

// True while a dealt run is under way: a dealt call from inside one of its jobs runs locally.
std::atomic<bool> g_dealing{false};

int abort_rank_hook() {
    const char* v = std::getenv("GRAINS_TEST_ABORT_RANK");
    return v ? std::atoi(v) : -1;
}

} // namespace

std::vector<JobResult> run_parallel_jobs(std::size_t count, int threads, const std::string& label,
                                         const std::function<nlohmann::json(std::size_t)>& job,
                                         bool progress) {
    std::vector<std::size_t> units(count);
    for (std::size_t i = 0; i < count; ++i)
        units[i] = i;
    Progress bar(label, static_cast<double>(count), progress);
    std::size_t done = 0;
    std::vector<JobResult> out;
    run_units(
        units, threads, job, [&] { bar.update(static_cast<double>(++done)); }, out);
    bar.finish();
    return out;
}

std::vector<JobResult> run_dealt_jobs(std::size_t count, int threads, const std::string& label,
                                      const std::function<nlohmann::json(std::size_t)>& job,
                                      bool progress, int ranks_per_job) {
    if (partition::size() == 1 || g_dealing.exchange(true))
        return run_parallel_jobs(count, threads, label, job, progress);
    struct Release {
        ~Release() { g_dealing = false; }
    } release;
    const partition::Team team = partition::team_of(ranks_per_job);
    std::vector<std::size_t> mine;
    for (std::size_t u = 0; u < count; ++u)
        if (static_cast<int>(u % static_cast<std::size_t>(team.count)) == team.index)
            mine.push_back(u);
    Progress bar(label, static_cast<double>(count), progress && partition::is_root());
    partition::ProgressCounter counter;
    const std::thread::id main_thread = std::this_thread::get_id();
    const bool abort_after_first = abort_rank_hook() == partition::rank();
    long done = 0;
    std::vector<JobResult> local;
    auto after = [&] {
        ++done;
        if (abort_after_first)
            partition::abort_all("GRAINS_TEST_ABORT_RANK: stopped after its first job",
                                 kExitRuntime);
        if (std::this_thread::get_id() == main_thread) // only the main thread calls MPI
            bar.update(static_cast<double>(counter.report(team.rank == 0 ? done : 0)));
    };
    if (team.size == 1) {
        run_units(mine, threads, job, after, local);
    } else { // the members meet inside every job: one at a time, in the same order everywhere
        tbb::task_arena arena(threads);
        for (std::size_t u : mine) {
            local.emplace_back();
            try {
                arena.execute([&] { local.back().value = job(u); });
            } catch (const std::exception& e) {
                // Its team mates wait for it in the job's next step: end every rank.
                partition::abort_all(e.what(), kExitRuntime);
            }
            after();
        }
    }
    counter.close();
    nlohmann::json mine_json = nlohmann::json::array();
    for (std::size_t k = 0; team.rank == 0 && k < mine.size(); ++k)
        mine_json.push_back(encode(mine[k], local[k]));
    const std::vector<std::uint8_t> cbor = nlohmann::json::to_cbor(mine_json);
    const std::vector<std::string> parts =
        partition::gather_to_root(std::string(cbor.begin(), cbor.end()));
    std::string assembled; // rank 0: every result in unit order
    if (partition::is_root()) {
        nlohmann::json all = nlohmann::json::array();
        std::vector<nlohmann::json> by_unit(count);
        for (const std::string& p : parts)
            for (nlohmann::json& e : nlohmann::json::from_cbor(p)) {
                const auto unit = e[0].get<std::size_t>(); // before e is moved from
                by_unit[unit] = std::move(e);
            }
        for (nlohmann::json& e : by_unit)
            all.push_back(std::move(e));
        const std::vector<std::uint8_t> b = nlohmann::json::to_cbor(all);
        assembled.assign(b.begin(), b.end());
        if (std::getenv("GRAINS_PARTITION_STATS"))
            std::fprintf(stderr, "partition: %s: %zu jobs on %d ranks, %zu bytes gathered\n",
                         label.c_str(), count, partition::size(), assembled.size());
    }
    const nlohmann::json all = nlohmann::json::from_cbor(partition::broadcast(assembled));
    std::vector<JobResult> out(count);
    for (std::size_t u = 0; u < count; ++u) {
        const nlohmann::json& e = all[u];
        if (e.size() == 2) {
            out[u].value = e[1];
        } else {
            out[u].message = e[3].get<std::string>();
            out[u].error = make_error(e[2].get<std::string>(), out[u].message);
        }
    }
    bar.finish();
    return out;
}

void rethrow_first_error(const std::vector<JobResult>& results) {
    for (const JobResult& r : results)
        if (r.error)
            std::rethrow_exception(r.error);
}

} // namespace grains
