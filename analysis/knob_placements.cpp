#include "knob_placements.hpp"

#include <algorithm>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "voronoi_nkk.hpp"

namespace grains {

namespace {

std::vector<std::pair<std::size_t, std::size_t>> voronoi_edges(const Snapshot& s) {
    std::vector<double> x(s.size()), y(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        x[i] = s.x[i] + (s.ux.empty() ? 0.0 : s.ux[i]);
        y[i] = s.y[i] + (s.uy.empty() ? 0.0 : s.uy[i]);
    }
    return voronoi_neighbours(x, y, s.box).edges;
}

std::size_t count_kk(const std::vector<std::pair<std::size_t, std::size_t>>& edges,
                     const std::vector<bool>& k) {
    std::size_t n = 0;
    for (const auto& [i, j] : edges)
        n += k[i] && k[j];
    return n;
}

// Change of N_kk when knobbed grain a and plain grain b swap: b gains a's knobbed neighbours
// (a itself no longer knobbed), a loses its own. O(degree), so large packings stay cheap.
long swap_delta(const std::vector<std::vector<std::size_t>>& adj, const std::vector<bool>& k,
                std::size_t a, std::size_t b) {
    long d = 0;
    for (std::size_t j : adj[a])
        d -= k[j] ? 1 : 0;
    for (std::size_t j : adj[b])
        d += (k[j] && j != a) ? 1 : 0;
    return d;
}

// Uniform index below n from raw 64-bit draws (mt19937_64's output is fixed by the standard;
// the distributions' are not).
std::size_t below(std::mt19937_64& rng, std::size_t n) {
    return static_cast<std::size_t>(rng() % n);
}

} // namespace

std::size_t placement_nkk(const Snapshot& s, const std::vector<bool>& knobbed) {
    return count_kk(voronoi_edges(s), knobbed);
}

KnobPlacements sample_knob_placements(const Snapshot& s, const KnobPlacementOptions& o) {
    const std::size_t n = s.size();
    if (o.n_knobbed > n)
        throw std::invalid_argument(std::to_string(o.n_knobbed) + " knobbed grains for " +
                                    std::to_string(n) + " sites");
    const auto edges = voronoi_edges(s);
    std::vector<std::vector<std::size_t>> adj(n);
    for (const auto& [i, j] : edges) {
        adj[i].push_back(j);
        adj[j].push_back(i);
    }
    std::mt19937_64 rng(o.seed);
    std::vector<bool> k(n, false);
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i)
        order[i] = i;
    for (std::size_t i = n; i > 1; --i) // Fisher-Yates on raw draws
        std::swap(order[i - 1], order[below(rng, i)]);
    for (std::size_t i = 0; i < o.n_knobbed; ++i)
        k[order[i]] = true;
    KnobPlacements out;
    if (o.n_knobbed == 0 || o.n_knobbed == n) { // one placement only
        if (count_kk(edges, k) != o.target_nkk)
            throw std::runtime_error("N_kk = " + std::to_string(o.target_nkk) +
                                     " is not reachable: the only placement has N_kk = " +
                                     std::to_string(count_kk(edges, k)));
        out.placements.assign(o.count, k);
        out.distinct = 1;
        return out;
    }
    auto propose = [&](std::size_t& a, std::size_t& b) {
        do
            a = below(rng, n);
        while (!k[a]);
        do
            b = below(rng, n);
        while (k[b]);
    };
    auto dist = [&](std::size_t v) {
        return v > o.target_nkk ? v - o.target_nkk : o.target_nkk - v;
    };
    std::size_t cur = count_kk(edges, k), best = cur;
    if (o.target_nkk > edges.size())
        throw std::runtime_error("N_kk = " + std::to_string(o.target_nkk) + " exceeds the " +
                                 std::to_string(edges.size()) + " Voronoi edges");
    for (std::size_t t = 0; cur != o.target_nkk; ++t) {
        if (t >= o.search_budget)
            throw std::runtime_error("no placement of " + std::to_string(o.n_knobbed) +
                                     " knobbed grains with N_kk = " + std::to_string(o.target_nkk) +
                                     " found in " + std::to_string(o.search_budget) +
                                     " swaps (closest N_kk reached: " + std::to_string(best) + ")");
        std::size_t a = 0, b = 0;
        propose(a, b);
        const std::size_t next =
            static_cast<std::size_t>(static_cast<long>(cur) + swap_delta(adj, k, a, b));
        if (dist(next) <= dist(cur)) {
            k[a] = false;
            k[b] = true;
            cur = next;
            if (dist(cur) < dist(best))
                best = cur;
        }
    }
    std::set<std::vector<bool>> seen;
    for (std::size_t c = 0; c < o.count; ++c) {
        for (std::size_t t = 0; t < o.swaps_between; ++t) {
            std::size_t a = 0, b = 0;
            propose(a, b);
            if (swap_delta(adj, k, a, b) == 0) { // N_kk stays at the target
                k[a] = false;
                k[b] = true;
            }
        }
        out.placements.push_back(k);
        seen.insert(k);
    }
    out.distinct = seen.size();
    return out;
}

} // namespace grains
