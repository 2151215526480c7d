#pragma once
// The processes of one run (MPI ranks under mpirun; one process otherwise) and the few collective
// steps the commands need: independent units are dealt to ranks, each rank runs its share on its
// own threads, the results are gathered to rank 0 and sent back to every rank, so all ranks go on
// with identical data and only rank 0 writes. Without MPI (or outside mpirun) there is one rank
// and every call is a no-op or the identity. Only the main thread calls these.
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace grains::partition {

// Once at the start and end of main; init reads the rank and size.
void init(int* argc, char*** argv);
void finalize();

int rank();
int size();
inline bool is_root() {
    return rank() == 0;
}
// Whether this build was made with MPI (a grains without it ignores mpirun's ranks).
bool built_with_mpi();

// Rank 0 receives every rank's bytes (index = rank); the other ranks get an empty vector.
std::vector<std::string> gather_to_root(const std::string& bytes);
// Rank 0's bytes on every rank.
std::string broadcast(const std::string& bytes);
// The smallest (first, second) over the ranks, compared as a pair.
std::pair<long, long> all_reduce_min(std::pair<long, long> v);
void barrier();

// Teams of `per_team` consecutive ranks that run one unit together (the umbrella copies of one
// initial condition): team `index` of `count`, this rank being member `rank` of `size`. Teams of
// one are the ranks themselves. per_team must divide size().
struct Team {
    int index = 0, count = 1, rank = 0, size = 1;
};
Team team_of(int per_team);

// A unit of a team that failed on one member: that member's world rank and its error (bytes the
// caller chose). Every member learns it at the same step, so the team stays in step.
struct TeamFailure {
    int rank = 0;
    std::string error;
};
// Thrown by team_min and team_broadcast on the members whose mate has failed (instead of waiting
// for it there forever). Those members then do not call team_end_unit for that unit.
struct TeamMateFailed : std::runtime_error {
    TeamFailure failure;
    explicit TeamMateFailed(TeamFailure f)
        : std::runtime_error("rank " + std::to_string(f.rank) + " of the team failed"),
          failure(std::move(f)) {}
};
// Every team step first checks that no member has failed. A member whose unit failed calls
// team_end_unit(t, &its_error) once, where its mates are either in their next team step or at
// their own team_end_unit(t, nullptr) at the end of the unit; the failure (the lowest failed
// member's) is returned there or thrown (TeamMateFailed) from the step.
std::pair<long, long> team_min(const Team& t, std::pair<long, long> v);
std::string team_broadcast(const Team& t, const std::string& bytes, int from);
std::optional<TeamFailure> team_end_unit(const Team& t, const std::string* error);

// Prints "grains: error: rank R of K: MESSAGE" and ends every rank with exit status rc. Only for
// what cannot reach the next collective step (a dying rank); errors of units travel with results.
[[noreturn]] void abort_all(const std::string& message, int rc);

// The end of a command on every rank: status rc and, when rc != 0, the error line (without the
// "grains: error: " prefix). One process prints it and returns rc. Under MPI the ranks agree on
// one status: rank 0's error is printed if it has one, else the lowest failing rank's, naming the
// rank; a rank whose error the others do not reach within a few seconds (they are still running)
// prints it and ends all ranks. Call finalize() after.
int finish(int rc, const std::string& error);

// Units finished on every rank, for rank 0's progress bar: the other ranks report their counts
// without blocking, rank 0 adds up what has arrived. close() (on every rank) completes the
// messages before the results are gathered.
class ProgressCounter {
  public:
    ProgressCounter();
    ~ProgressCounter();
    ProgressCounter(const ProgressCounter&) = delete;
    ProgressCounter& operator=(const ProgressCounter&) = delete;
    // From the main thread: this rank has finished `own` units. Returns, on rank 0, the units
    // finished over all ranks as far as known (elsewhere: `own`).
    long report(long own);
    void close();

  private:
    struct Impl;
    Impl* impl_;
};

} // namespace grains::partition
