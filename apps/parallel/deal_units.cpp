#include "parallel/deal_units.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace grains {

std::vector<int> deal_by_cost(const std::vector<double>& costs, int teams) {
    if (teams < 1)
        throw std::invalid_argument("deal_by_cost: teams must be at least 1");
    for (double c : costs)
        if (!std::isfinite(c) || c < 0.0)
            throw std::invalid_argument("deal_by_cost: a cost is negative or not finite");
    std::vector<std::size_t> order(costs.size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return costs[a] > costs[b]; });
    std::vector<double> load(static_cast<std::size_t>(teams), 0.0);
    std::vector<int> owner(costs.size(), 0);
    for (std::size_t u : order) {
        // min_element keeps the first of equal loads: the lower team.
        const auto least = std::min_element(load.begin(), load.end());
        owner[u] = static_cast<int>(least - load.begin());
        *least += costs[u];
    }
    return owner;
}

std::vector<std::size_t> units_of(const std::vector<int>& owner, int team) {
    std::vector<std::size_t> out;
    for (std::size_t u = 0; u < owner.size(); ++u)
        if (owner[u] == team)
            out.push_back(u);
    return out;
}

} // namespace grains
