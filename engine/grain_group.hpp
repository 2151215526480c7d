#pragma once
// A set of grains as sorted, disjoint index ranges. Each grain belongs to exactly one
// integration method; a group of all grains is one range, so the common loop has no gaps.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace grains {

struct GrainGroup {
    std::vector<std::pair<std::size_t, std::size_t>> ranges; // [begin, end), sorted, disjoint

    static GrainGroup all(std::size_t n) { return GrainGroup{{{0, n}}}; }
    // Every grain but g (the driven one).
    static GrainGroup all_but(std::size_t n, std::size_t g) {
        if (g >= n)
            throw std::invalid_argument("grain " + std::to_string(g) + " out of range");
        GrainGroup gr;
        if (g > 0)
            gr.ranges.emplace_back(0, g);
        if (g + 1 < n)
            gr.ranges.emplace_back(g + 1, n);
        return gr;
    }
    // Every grain of [0, n) outside the sorted, disjoint ranges `out`.
    static GrainGroup all_outside(std::size_t n,
                                  const std::vector<std::pair<std::size_t, std::size_t>>& out) {
        GrainGroup gr;
        std::size_t at = 0;
        for (const auto& [b, e] : out) {
            if (b > at)
                gr.ranges.emplace_back(at, b);
            at = e > at ? e : at;
        }
        if (at < n)
            gr.ranges.emplace_back(at, n);
        return gr;
    }
    bool contains(std::size_t i) const {
        for (const auto& [b, e] : ranges)
            if (i >= b && i < e)
                return true;
        return false;
    }
    // f(b, e) over the parts of the group inside [lo, hi).
    template <class F> void for_ranges_in(std::size_t lo, std::size_t hi, F&& f) const {
        for (const auto& [b, e] : ranges) {
            const std::size_t rb = b > lo ? b : lo, re = e < hi ? e : hi;
            if (rb < re)
                f(rb, re);
        }
    }
};

} // namespace grains
