#include "run_timing.hpp"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "timings.hpp"

namespace grains {

AppClock& AppClock::instance() {
    static AppClock c;
    return c;
}

namespace {

struct Breakdown {
    std::vector<std::pair<std::string, double>> sections;
    double wall = 0.0, total = 0.0;
    bool parallel = false;
};

Breakdown breakdown() {
    const Timings e = timing_ledger().total();
    const AppClock& c = AppClock::instance();
    Breakdown b;
    b.wall = c.wall_seconds();
    const double analysis = c.seconds(AppPhase::analysis), output = c.seconds(AppPhase::output);
    b.sections = {{"forces", e.forces},
                  {"neighbour lists", e.neighbour_lists},
                  {"integration", e.integration},
                  {"sampling and analysis", e.sampling + analysis},
                  {"output", output}};
    double parts = 0.0;
    for (const auto& s : b.sections)
        parts += s.second;
    // Parts beyond the wall time mean parallel jobs (small excesses are timing noise).
    b.parallel = parts > 1.05 * b.wall;
    b.sections.emplace_back("other", std::max(0.0, b.wall - parts));
    b.total = std::max(b.wall, parts);
    return b;
}

} // namespace

nlohmann::json timing_json() {
    const Breakdown b = breakdown();
    nlohmann::json j;
    j["wall_seconds"] = b.wall;
    j["work_seconds"] = b.total;
    j["parallel_jobs"] = b.parallel;
    nlohmann::json s = nlohmann::json::object();
    for (const auto& [name, sec] : b.sections)
        s[name] = {{"seconds", sec}, {"percent", b.total > 0.0 ? 100.0 * sec / b.total : 0.0}};
    j["sections"] = s;
    return j;
}

void print_timing(std::FILE* f) {
    const Breakdown b = breakdown();
    std::fprintf(f, "timing: %.3f s wall%s\n", b.wall,
                 b.parallel ? " (parallel jobs: percent of the work summed over them)" : "");
    std::fprintf(f, "  %-22s %10s %7s\n", "section", "seconds", "%");
    for (const auto& [name, sec] : b.sections)
        std::fprintf(f, "  %-22s %10.3f %7.1f\n", name.c_str(), sec,
                     b.total > 0.0 ? 100.0 * sec / b.total : 0.0);
}

} // namespace grains
