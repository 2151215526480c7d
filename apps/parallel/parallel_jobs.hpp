#pragma once
// N independent jobs in parallel (TBB, on `threads` workers), with a progress bar and ETA on
// stderr. Every job runs even when another fails: its error is kept with it, in index order.
#include <cstddef>
#include <exception>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace grains {

struct JobResult {
    nlohmann::json value;     // what the job returned (null when it threw)
    std::exception_ptr error; // what it threw, rethrown with its type by rethrow_first_error
    std::string message;      // the error's what()
    int rank = -1;            // the rank that ran it in a dealt run (-1: not dealt)
    double seconds = 0.0;     // its wall time where it ran (not sent between ranks)
    bool ok() const { return !error; }
};

// Runs job(0) .. job(count - 1); results come back in index order whatever the completion order.
// restored: how many of the jobs return a checkpoint's result without running (the bar's ETA
// leaves them out of the rate). costs (empty, or one per job): the bar counts each finished
// job's cost, not one per job; a restored job's cost must then be 0 (restored is not used).
std::vector<JobResult> run_parallel_jobs(std::size_t count, int threads, const std::string& label,
                                         const std::function<nlohmann::json(std::size_t)>& job,
                                         bool progress = true, std::size_t restored = 0,
                                         const std::vector<double>& costs = {});

// The same, with the jobs dealt to the ranks of an MPI run (partition.hpp): each rank runs its
// share on `threads` workers, the results (values and errors) are gathered and sent back to
// every rank, so every rank returns the same vector, equal to what run_parallel_jobs returns.
// Rank 0's progress bar counts every rank's jobs. A call made inside a job runs locally.
// costs (empty, or one per job): an estimate of each job's cost known before running, the same on
// every rank; the jobs are dealt by it (deal_by_cost), round robin without it; on one rank the
// bar counts it (a restored job's cost 0, as run_parallel_jobs says).
// ranks_per_job > 1 deals the jobs to teams of that many ranks (partition::team_of): every member
// runs each of its team's jobs, one after another on the main thread (the job talks to its team),
// and member 0's result is kept; a job failing on one member fails on all with that member's error.
// Rank 0 records every rank's share for the timing report (add_rank_shares).
// Test hooks: GRAINS_TEST_ABORT_RANK=R ends the run from rank R once its first job finished (a
// dying rank); GRAINS_TEST_THROW_RANK=R makes the second job rank R starts throw.
std::vector<JobResult> run_dealt_jobs(std::size_t count, int threads, const std::string& label,
                                      const std::function<nlohmann::json(std::size_t)>& job,
                                      bool progress = true, int ranks_per_job = 1,
                                      const std::vector<double>& costs = {},
                                      std::size_t restored = 0);

// Throws the lowest-index job's OutputError, if any: a part measured but not saved (its
// checkpoint could not be written) is no failed measurement but the command's output error
// (exit 4); jobs skipped after it throw OutputErrors that begin "not run:", left out.
void rethrow_first_output_error(const std::vector<JobResult>& results);

// Rethrows the lowest-index job's error, if any (for callers where one failure fails all); under
// MPI its message names the rank it happened on.
void rethrow_first_error(const std::vector<JobResult>& results);

} // namespace grains
