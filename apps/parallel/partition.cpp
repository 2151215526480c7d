#include "parallel/partition.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <thread>

#ifdef GRAINS_MPI
// The C API only: without these, mpi.h from C++ also pulls in the deprecated C++ bindings.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace grains::partition {

namespace {
int g_rank = 0, g_size = 1;
} // namespace

int rank() {
    return g_rank;
}

int size() {
    return g_size;
}

#ifndef GRAINS_MPI

bool built_with_mpi() {
    return false;
}
void init(int*, char***) {}
void finalize() {}
std::vector<std::string> gather_to_root(const std::string& bytes) {
    return {bytes};
}
std::string broadcast(const std::string& bytes) {
    return bytes;
}
std::pair<long, long> all_reduce_min(std::pair<long, long> v) {
    return v;
}
void barrier() {}
Team team_of(int) {
    return {};
}
std::pair<long, long> team_min(const Team&, std::pair<long, long> v) {
    return v;
}
std::string team_broadcast(const Team&, const std::string& bytes, int) {
    return bytes;
}
std::optional<TeamFailure> team_end_unit(const Team&, const std::string* error) {
    if (!error)
        return std::nullopt;
    return TeamFailure{0, *error};
}

void abort_all(const std::string& message, int rc) {
    std::fflush(stdout);
    std::fprintf(stderr, "grains: error: %s\n", message.c_str());
    std::fflush(stderr);
    std::_Exit(rc);
}

int finish(int rc, const std::string& error) {
    if (rc != 0 && !error.empty())
        std::fprintf(stderr, "grains: error: %s\n", error.c_str());
    return rc;
}

struct ProgressCounter::Impl {};
ProgressCounter::ProgressCounter() : impl_(nullptr) {}
ProgressCounter::~ProgressCounter() = default;
long ProgressCounter::report(long own) {
    return own;
}
void ProgressCounter::close() {}

#else

namespace {

bool g_mpi = false;                // MPI_Init was called (the process was started by a launcher)
MPI_Comm g_finish = MPI_COMM_NULL; // the end-of-run agreement, apart from the commands' steps
MPI_Comm g_progress = MPI_COMM_NULL;
std::map<int, MPI_Comm> g_teams; // by team size, split once
constexpr int kProgressTag = 1;
// How long a failing rank waits for the others to reach the end before it ends them.
constexpr double kFinishWaitSeconds = 5.0;

// Started by mpirun, srun or another PMI launcher: a plain `grains` stays one process without
// touching MPI, exactly as a build without it.
bool launched_by_mpi() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
        if (std::getenv(v))
            return true;
    return false;
}

} // namespace

bool built_with_mpi() {
    return true;
}

namespace {

// The smallest pair over the n ranks of c.
std::pair<long, long> min_over(MPI_Comm c, int n, std::pair<long, long> v) {
    std::vector<long> all(2 * static_cast<std::size_t>(n));
    const long mine[2] = {v.first, v.second};
    MPI_Allgather(mine, 2, MPI_LONG, all.data(), 2, MPI_LONG, c);
    std::pair<long, long> best = v;
    for (int r = 0; r < n; ++r)
        best = std::min(best, std::pair<long, long>{all[2 * r], all[2 * r + 1]});
    return best;
}

// The bytes of rank `from` of c on every rank of c.
std::string broadcast_over(MPI_Comm c, bool is_from, int from, const std::string& bytes) {
    long long n = static_cast<long long>(bytes.size());
    MPI_Bcast(&n, 1, MPI_LONG_LONG, from, c);
    std::string out = is_from ? bytes : std::string(static_cast<std::size_t>(n), '\0');
    MPI_Bcast(out.data(), static_cast<int>(n), MPI_CHAR, from, c);
    return out;
}

} // namespace

void init(int* argc, char*** argv) {
    if (!launched_by_mpi())
        return;
    int provided = 0;
    MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
    g_mpi = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
    MPI_Comm_size(MPI_COMM_WORLD, &g_size);
    MPI_Comm_dup(MPI_COMM_WORLD, &g_finish);
    MPI_Comm_dup(MPI_COMM_WORLD, &g_progress);
}

void finalize() {
    if (!g_mpi)
        return;
    for (auto& [n, c] : g_teams)
        MPI_Comm_free(&c);
    g_teams.clear();
    MPI_Comm_free(&g_finish);
    MPI_Comm_free(&g_progress);
    MPI_Finalize();
    g_mpi = false;
}

std::vector<std::string> gather_to_root(const std::string& bytes) {
    if (g_size == 1)
        return {bytes};
    int n = static_cast<int>(bytes.size());
    std::vector<int> counts(g_rank == 0 ? g_size : 0), offsets(counts.size());
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::string all;
    if (g_rank == 0) {
        long total = 0;
        for (int r = 0; r < g_size; ++r) {
            offsets[r] = static_cast<int>(total);
            total += counts[r];
        }
        all.resize(static_cast<std::size_t>(total));
    }
    MPI_Gatherv(bytes.data(), n, MPI_CHAR, all.data(), counts.data(), offsets.data(), MPI_CHAR, 0,
                MPI_COMM_WORLD);
    std::vector<std::string> out;
    for (std::size_t r = 0; r < counts.size(); ++r)
        out.push_back(
            all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(counts[r])));
    return out;
}

std::string broadcast(const std::string& bytes) {
    return g_size == 1 ? bytes : broadcast_over(MPI_COMM_WORLD, g_rank == 0, 0, bytes);
}

std::pair<long, long> all_reduce_min(std::pair<long, long> v) {
    return g_size == 1 ? v : min_over(MPI_COMM_WORLD, g_size, v);
}

void barrier() {
    if (g_size > 1)
        MPI_Barrier(MPI_COMM_WORLD);
}

namespace {
MPI_Comm team_comm(int per_team) {
    auto it = g_teams.find(per_team);
    if (it == g_teams.end()) {
        MPI_Comm c;
        MPI_Comm_split(MPI_COMM_WORLD, g_rank / per_team, g_rank, &c);
        it = g_teams.emplace(per_team, c).first;
    }
    return it->second;
}
} // namespace

Team team_of(int per_team) {
    if (per_team <= 1 || g_size == 1)
        return {g_rank, g_size, 0, 1};
    team_comm(per_team);
    return {g_rank / per_team, g_size / per_team, g_rank % per_team, per_team};
}

namespace {
// The team's status step: whether each member has failed; if any has, the lowest failed member's
// error on every member.
std::optional<TeamFailure> team_status(const Team& t, const std::string* error) {
    MPI_Comm c = team_comm(t.size);
    int mine = error ? 1 : 0;
    std::vector<int> all(static_cast<std::size_t>(t.size));
    MPI_Allgather(&mine, 1, MPI_INT, all.data(), 1, MPI_INT, c);
    for (int m = 0; m < t.size; ++m)
        if (all[static_cast<std::size_t>(m)]) {
            const std::string e = broadcast_over(c, m == t.rank, m, error ? *error : "");
            return TeamFailure{t.index * t.size + m, e};
        }
    return std::nullopt;
}

void require_team_ok(const Team& t) {
    if (auto f = team_status(t, nullptr))
        throw TeamMateFailed(std::move(*f));
}
} // namespace

std::pair<long, long> team_min(const Team& t, std::pair<long, long> v) {
    if (t.size == 1)
        return v;
    require_team_ok(t);
    return min_over(team_comm(t.size), t.size, v);
}

std::string team_broadcast(const Team& t, const std::string& bytes, int from) {
    if (t.size == 1)
        return bytes;
    require_team_ok(t);
    return broadcast_over(team_comm(t.size), t.rank == from, from, bytes);
}

std::optional<TeamFailure> team_end_unit(const Team& t, const std::string* error) {
    if (t.size == 1)
        return error ? std::optional<TeamFailure>(TeamFailure{g_rank, *error}) : std::nullopt;
    return team_status(t, error);
}

void abort_all(const std::string& message, int rc) {
    std::fflush(stdout);
    if (g_size > 1)
        std::fprintf(stderr, "grains: error: rank %d of %d: %s; ending all ranks\n", g_rank, g_size,
                     message.c_str());
    else
        std::fprintf(stderr, "grains: error: %s\n", message.c_str());
    std::fflush(stderr);
    if (g_mpi)
        MPI_Abort(MPI_COMM_WORLD, rc);
    std::_Exit(rc);
}

int finish(int rc, const std::string& error) {
    if (g_size == 1) {
        if (rc != 0 && !error.empty())
            std::fprintf(stderr, "grains: error: %s\n", error.c_str());
        return rc;
    }
    std::vector<int> all(static_cast<std::size_t>(g_size));
    MPI_Request req;
    MPI_Iallgather(&rc, 1, MPI_INT, all.data(), 1, MPI_INT, g_finish, &req);
    const auto t0 = std::chrono::steady_clock::now();
    for (int done = 0;;) {
        MPI_Test(&req, &done, MPI_STATUS_IGNORE);
        if (done)
            break;
        // Only a failing rank gives up waiting: the others may still be writing or running.
        if (rc != 0 &&
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >
                kFinishWaitSeconds)
            abort_all(error, rc);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    int first = -1;
    for (int r = 0; r < g_size && first < 0; ++r)
        if (all[static_cast<std::size_t>(r)] != 0)
            first = r;
    if (first < 0)
        return 0;
    if (first == g_rank && !error.empty()) {
        if (first == 0)
            std::fprintf(stderr, "grains: error: %s\n", error.c_str());
        else
            std::fprintf(stderr, "grains: error: rank %d of %d: %s\n", g_rank, g_size,
                         error.c_str());
    }
    return all[static_cast<std::size_t>(first)];
}

struct ProgressCounter::Impl {
    std::vector<std::unique_ptr<long>> sent_values; // live until their sends complete
    std::vector<MPI_Request> requests;
    std::vector<long> latest, received; // rank 0: per rank
};

ProgressCounter::ProgressCounter() : impl_(g_size > 1 ? new Impl : nullptr) {
    if (impl_ && g_rank == 0) {
        impl_->latest.assign(static_cast<std::size_t>(g_size), 0);
        impl_->received.assign(static_cast<std::size_t>(g_size), 0);
    }
}

ProgressCounter::~ProgressCounter() {
    delete impl_;
}

long ProgressCounter::report(long own) {
    if (!impl_)
        return own;
    if (g_rank != 0) {
        impl_->sent_values.push_back(std::make_unique<long>(own));
        impl_->requests.emplace_back();
        MPI_Isend(impl_->sent_values.back().get(), 1, MPI_LONG, 0, kProgressTag, g_progress,
                  &impl_->requests.back());
        return own;
    }
    for (int flag = 1; flag;) {
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, kProgressTag, g_progress, &flag, &st);
        if (!flag)
            break;
        long v = 0;
        MPI_Recv(&v, 1, MPI_LONG, st.MPI_SOURCE, kProgressTag, g_progress, MPI_STATUS_IGNORE);
        const auto src = static_cast<std::size_t>(st.MPI_SOURCE);
        impl_->latest[src] = std::max(impl_->latest[src], v);
        ++impl_->received[src];
    }
    long total = own;
    for (int r = 1; r < g_size; ++r)
        total += impl_->latest[static_cast<std::size_t>(r)];
    return total;
}

void ProgressCounter::close() {
    if (!impl_)
        return;
    long sent = static_cast<long>(impl_->requests.size());
    if (!impl_->requests.empty())
        MPI_Waitall(static_cast<int>(impl_->requests.size()), impl_->requests.data(),
                    MPI_STATUSES_IGNORE);
    std::vector<long> counts(g_rank == 0 ? g_size : 0);
    MPI_Gather(&sent, 1, MPI_LONG, counts.data(), 1, MPI_LONG, 0, g_progress);
    if (g_rank == 0) // the reports still on their way
        for (int r = 1; r < g_size; ++r)
            for (auto& got = impl_->received[static_cast<std::size_t>(r)];
                 got < counts[static_cast<std::size_t>(r)]; ++got) {
                long v = 0;
                MPI_Recv(&v, 1, MPI_LONG, r, kProgressTag, g_progress, MPI_STATUS_IGNORE);
            }
    impl_->requests.clear();
    impl_->sent_values.clear();
}

#endif

} // namespace grains::partition
