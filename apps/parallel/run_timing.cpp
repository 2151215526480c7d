#include "parallel/run_timing.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "timings.hpp"

namespace grains {

namespace {

// The command's record, or an empty one outside a command.
const RankRecord& rank_record() {
    static const RankRecord none;
    const RankRecord* r = CommandLocal<RankRecord>::current();
    return r ? *r : none;
}

// The live command's clock: the breakdown is its report.
const AppClock& clock_of_command() {
    const AppClock* c = command_clock();
    if (!c)
        throw std::logic_error("a timing breakdown outside a command");
    return *c;
}

} // namespace

void add_rank_shares(const std::vector<RankShare>& by_rank) {
    RankRecord* live = CommandLocal<RankRecord>::current();
    if (!live) // a dealt set outside a command (a library call): no record to add to
        return;
    RankRecord& rec = *live;
    rec.by_rank.resize(std::max(rec.by_rank.size(), by_rank.size()));
    rec.units.resize(rec.by_rank.size());
    std::vector<std::pair<std::size_t, double>> units;
    for (std::size_t r = 0; r < by_rank.size(); ++r) {
        RankShare& sum = rec.by_rank[r];
        sum.wall += by_rank[r].wall;
        sum.analysis += by_rank[r].analysis;
        sum.engine += by_rank[r].engine;
        rec.units[r] += by_rank[r].units;
        units.insert(units.end(), by_rank[r].unit_seconds.begin(), by_rank[r].unit_seconds.end());
    }
    std::sort(units.begin(), units.end());
    for (const auto& u : units)
        rec.unit_seconds.push_back(u.second);
}

namespace {

struct Breakdown {
    std::vector<std::pair<std::string, double>> sections;
    KernelCounts kernels;
    double wall = 0.0, total = 0.0;
    bool parallel = false;
};

Breakdown breakdown() {
    const AppClock& c = clock_of_command();
    Timings e = c.engine().total();
    Breakdown b;
    b.wall = c.wall_seconds();
    double analysis = c.seconds(AppPhase::analysis);
    const double output = c.seconds(AppPhase::output);
    // The other ranks' shares (rank 0's own are in its ledger and clock already).
    const std::vector<RankShare>& shares = rank_record().by_rank;
    for (std::size_t r = 1; r < shares.size(); ++r) {
        e += shares[r].engine;
        analysis += shares[r].analysis;
    }
    b.kernels = e.kernels;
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

struct RankSpread {
    double sum = 0.0, max = 0.0, min = 0.0, idle = 0.0;
};

RankSpread spread(const std::vector<RankShare>& shares) {
    RankSpread s;
    if (shares.empty())
        return s;
    s.min = shares[0].wall;
    for (const RankShare& r : shares) {
        s.sum += r.wall;
        s.max = std::max(s.max, r.wall);
        s.min = std::min(s.min, r.wall);
    }
    const double k = static_cast<double>(shares.size());
    s.idle = s.max > 0.0 ? 1.0 - s.sum / (k * s.max) : 0.0;
    return s;
}

nlohmann::json ranks_json() {
    const RankRecord& rec = rank_record();
    const RankSpread s = spread(rec.by_rank);
    nlohmann::json per = nlohmann::json::array();
    std::vector<double> walls;
    for (std::size_t r = 0; r < rec.by_rank.size(); ++r) {
        const RankShare& sh = rec.by_rank[r];
        walls.push_back(sh.wall);
        per.push_back({{"rank", r},
                       {"units", rec.units[r]},
                       {"share_seconds", sh.wall},
                       {"loop_seconds", sh.engine.loop},
                       {"steps", sh.engine.steps},
                       {"sections",
                        {{"forces", sh.engine.forces},
                         {"neighbour lists", sh.engine.neighbour_lists},
                         {"integration", sh.engine.integration},
                         {"sampling and analysis", sh.engine.sampling + sh.analysis}}}});
    }
    return {{"count", rec.by_rank.size()},
            {"share_seconds", walls},
            {"sum_seconds", s.sum},
            {"max_seconds", s.max},
            {"idle_fraction", s.idle},
            {"per_rank", per},
            {"unit_seconds", rec.unit_seconds}};
}

// Force evaluations by law and pass, the passes that ran only: {"linear_spring": {"pair_avx512":
// n, ...}}.
nlohmann::json kernels_json(const KernelCounts& k) {
    nlohmann::json j = nlohmann::json::object();
    for (std::size_t l = 0; l < kPairLawCount; ++l)
        for (std::size_t p = 0; p < kForcePassCount; ++p)
            if (k.n[l][p] > 0) {
                PairLaw law;
                law.kind = l;
                j[law.name()][kForcePassNames[p]] = k.n[l][p];
            }
    return j;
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
    j["kernels"] = kernels_json(b.kernels);
    if (rank_record().by_rank.size() > 1)
        j["ranks"] = ranks_json();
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
    const std::vector<RankShare>& shares = rank_record().by_rank;
    if (shares.size() > 1) {
        const RankSpread s = spread(shares);
        std::fprintf(f,
                     "  ranks: %zu, shares %.3f to %.3f s, sum %.3f s, critical path %.3f s, "
                     "idle %.1f%%\n",
                     shares.size(), s.min, s.max, s.sum, s.max, 100.0 * s.idle);
    }
}

} // namespace grains
