#include "parallel_jobs.hpp"

#include <mutex>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "output.hpp"

namespace grains {

std::vector<JobResult> run_parallel_jobs(std::size_t count, int threads, const std::string& label,
                                         const std::function<nlohmann::json(std::size_t)>& job,
                                         bool progress) {
    std::vector<JobResult> out(count);
    Progress bar(label, static_cast<double>(count), progress);
    std::mutex m;
    std::size_t done = 0;
    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(std::size_t(0), count, [&](std::size_t i) {
            try {
                out[i].value = job(i);
            } catch (const std::exception& e) {
                out[i].error = std::current_exception();
                out[i].message = e.what();
            } catch (...) {
                out[i].error = std::current_exception();
                out[i].message = "unknown error";
            }
            std::lock_guard<std::mutex> lk(m);
            bar.update(static_cast<double>(++done));
        });
    });
    bar.finish();
    return out;
}

void rethrow_first_error(const std::vector<JobResult>& results) {
    for (const JobResult& r : results)
        if (r.error)
            std::rethrow_exception(r.error);
}

} // namespace grains
