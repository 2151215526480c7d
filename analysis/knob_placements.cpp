#include "knob_placements.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "voronoi_nkk.hpp"

namespace grains {

namespace {

using Edges = std::vector<std::pair<std::size_t, std::size_t>>;

Edges voronoi_edges(const Snapshot& s) {
    std::vector<double> x(s.size()), y(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        x[i] = s.x[i] + (s.ux.empty() ? 0.0 : s.ux[i]);
        y[i] = s.y[i] + (s.uy.empty() ? 0.0 : s.uy[i]);
    }
    return voronoi_neighbours(x, y, s.box).edges;
}

std::size_t count_kk(const Edges& edges, const std::vector<bool>& k) {
    std::size_t n = 0;
    for (const auto& [i, j] : edges)
        n += k[i] && k[j];
    return n;
}

// A uniform index below n from raw 64-bit draws, without modulo bias (mt19937_64's output is
// fixed by the standard; the distributions' are not).
std::uint64_t below(std::mt19937_64& rng, std::uint64_t n) {
    const std::uint64_t limit =
        std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
    std::uint64_t r = 0;
    do
        r = rng();
    while (r >= limit);
    return r % n;
}

double binomial(std::size_t n, std::size_t k) {
    return std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0));
}

// Every n-subset of the sites as a bit mask, in increasing order (Gosper's hack), with its N_kk:
// the knobbed neighbours of each knobbed site, each pair counted from both ends.
template <class Visit>
void for_each_subset(const std::vector<std::uint64_t>& adj, std::size_t k, Visit&& visit) {
    const std::size_t n = adj.size();
    if (k == 0) {
        visit(std::uint64_t{0}, std::size_t{0});
        return;
    }
    const std::uint64_t end = std::uint64_t{1} << n;
    for (std::uint64_t s = (std::uint64_t{1} << k) - 1; s < end;) {
        std::size_t twice = 0;
        for (std::uint64_t t = s; t; t &= t - 1)
            twice += static_cast<std::size_t>(std::popcount(adj[std::countr_zero(t)] & s));
        if (!visit(s, twice / 2))
            return;
        const std::uint64_t u = s & (~s + 1), v = s + u;
        s = v + (((v ^ s) / u) >> 2);
    }
}

std::vector<std::uint64_t> adjacency_masks(const Edges& edges, std::size_t n) {
    std::vector<std::uint64_t> adj(n, 0);
    for (const auto& [i, j] : edges) {
        adj[i] |= std::uint64_t{1} << j;
        adj[j] |= std::uint64_t{1} << i;
    }
    return adj;
}

std::vector<bool> from_mask(std::uint64_t m, std::size_t n) {
    std::vector<bool> k(n, false);
    for (std::size_t i = 0; i < n; ++i)
        k[i] = (m >> i) & 1u;
    return k;
}

std::string reached(const std::vector<std::uint64_t>& counts) {
    std::string r;
    for (std::size_t v = 0; v < counts.size(); ++v)
        if (counts[v] > 0)
            r += (r.empty() ? "" : ", ") + std::to_string(v);
    return r;
}

std::mt19937_64 target_rng(std::uint64_t seed, std::size_t target) {
    return std::mt19937_64(seed * 1000003u + static_cast<std::uint64_t>(target));
}

void finish(KnobPlacements& p) {
    p.distinct = std::set<std::vector<bool>>(p.placements.begin(), p.placements.end()).size();
}

std::vector<KnobPlacements> by_enumeration(const Edges& edges, std::size_t n,
                                           const KnobPlacementOptions& o,
                                           const std::vector<std::size_t>& targets) {
    const std::vector<std::uint64_t> adj = adjacency_masks(edges, n);
    std::vector<std::uint64_t> counts(edges.size() + 1, 0);
    for_each_subset(adj, o.n_knobbed, [&](std::uint64_t, std::size_t c) {
        ++counts[c];
        return true;
    });
    // Uniform ranks within each target's level set, then one pass collects them all.
    std::vector<KnobPlacements> out(targets.size());
    // (rank, slot): slot t * count + c is placement c of target t.
    std::vector<std::vector<std::pair<std::uint64_t, std::size_t>>> want(counts.size());
    for (std::size_t t = 0; t < targets.size(); ++t) {
        KnobPlacements& p = out[t];
        p.target_nkk = targets[t];
        p.method = "enumeration";
        p.level_size = targets[t] < counts.size() ? counts[targets[t]] : 0;
        if (p.level_size == 0) {
            p.unreachable = "no placement of " + std::to_string(o.n_knobbed) +
                            " knobbed grains has N_kk = " + std::to_string(targets[t]) +
                            " (closest N_kk reached: the placements have " + reached(counts) + ")";
            continue;
        }
        std::mt19937_64 rng = target_rng(o.seed, targets[t]);
        p.placements.resize(o.count);
        for (std::size_t c = 0; c < o.count; ++c)
            want[targets[t]].emplace_back(below(rng, p.level_size), t * o.count + c);
    }
    std::size_t left = 0;
    for (auto& w : want) {
        std::sort(w.begin(), w.end());
        left += w.size();
    }
    std::vector<std::uint64_t> seen(counts.size(), 0);
    std::vector<std::size_t> next(counts.size(), 0);
    if (left > 0)
        for_each_subset(adj, o.n_knobbed, [&](std::uint64_t m, std::size_t c) {
            const std::uint64_t rank = seen[c]++;
            auto& w = want[c];
            for (; next[c] < w.size() && w[next[c]].first == rank; ++next[c], --left)
                out[w[next[c]].second / o.count].placements[w[next[c]].second % o.count] =
                    from_mask(m, n);
            return left > 0;
        });
    for (KnobPlacements& p : out)
        finish(p);
    return out;
}

KnobPlacements by_rejection(const Edges& edges, std::size_t n, const KnobPlacementOptions& o,
                            std::size_t target) {
    KnobPlacements p;
    p.target_nkk = target;
    p.method = "rejection";
    std::mt19937_64 rng = target_rng(o.seed, target);
    std::vector<std::size_t> order(n);
    std::vector<bool> k(n, false);
    std::size_t lowest = std::numeric_limits<std::size_t>::max(), highest = 0;
    while (p.placements.size() < o.count) {
        if (p.draws >= o.draw_budget) {
            p.placements.clear();
            p.unreachable = "no placement of " + std::to_string(o.n_knobbed) +
                            " knobbed grains with N_kk = " + std::to_string(target) + " in " +
                            std::to_string(p.draws) +
                            " uniform draws (closest N_kk reached: " + std::to_string(lowest) +
                            " to " + std::to_string(highest) + ")";
            return p;
        }
        ++p.draws;
        for (std::size_t i = 0; i < n; ++i)
            order[i] = i;
        for (std::size_t i = 0; i < o.n_knobbed; ++i) // a uniform n-subset: partial Fisher-Yates
            std::swap(order[i], order[i + below(rng, n - i)]);
        std::fill(k.begin(), k.end(), false);
        for (std::size_t i = 0; i < o.n_knobbed; ++i)
            k[order[i]] = true;
        const std::size_t c = count_kk(edges, k);
        lowest = std::min(lowest, c);
        highest = std::max(highest, c);
        if (c == target)
            p.placements.push_back(k);
    }
    finish(p);
    return p;
}

} // namespace

std::size_t placement_nkk(const Snapshot& s, const std::vector<bool>& knobbed) {
    return count_kk(voronoi_edges(s), knobbed);
}

std::vector<std::uint64_t> placement_counts(const Snapshot& s, std::size_t n_knobbed) {
    const std::size_t n = s.size();
    if (n > 63 || n_knobbed > n)
        throw std::invalid_argument("placement_counts: " + std::to_string(n_knobbed) + " of " +
                                    std::to_string(n) + " sites (at most 63)");
    const Edges edges = voronoi_edges(s);
    std::vector<std::uint64_t> counts(edges.size() + 1, 0);
    for_each_subset(adjacency_masks(edges, n), n_knobbed, [&](std::uint64_t, std::size_t c) {
        ++counts[c];
        return true;
    });
    return counts;
}

std::vector<KnobPlacements> sample_knob_placements(const Snapshot& s, const KnobPlacementOptions& o,
                                                   const std::vector<std::size_t>& targets) {
    const std::size_t n = s.size();
    if (o.n_knobbed > n)
        throw std::invalid_argument(std::to_string(o.n_knobbed) + " knobbed grains for " +
                                    std::to_string(n) + " sites");
    const Edges edges = voronoi_edges(s);
    const bool can_enumerate = n <= 63 && binomial(n, o.n_knobbed) <= o.enumerate_limit;
    if (o.method == KnobPlacementOptions::Method::enumerate && !can_enumerate)
        throw std::invalid_argument("knob placements: " + std::to_string(n) + " choose " +
                                    std::to_string(o.n_knobbed) + " subsets cannot be enumerated");
    if (o.method != KnobPlacementOptions::Method::reject && can_enumerate)
        return by_enumeration(edges, n, o, targets);
    std::vector<KnobPlacements> out;
    for (std::size_t t : targets)
        out.push_back(by_rejection(edges, n, o, t));
    return out;
}

KnobPlacements sample_knob_placements(const Snapshot& s, const KnobPlacementOptions& o,
                                      std::size_t target_nkk) {
    KnobPlacements p = sample_knob_placements(s, o, std::vector<std::size_t>{target_nkk})[0];
    if (!p.unreachable.empty())
        throw std::runtime_error(p.unreachable);
    return p;
}

} // namespace grains
