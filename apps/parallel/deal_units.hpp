#pragma once
// Which rank (or team of ranks) runs each unit of a dealt set, from an estimate of each unit's
// cost known before anything runs: longest first, each onto the least loaded. A pure function of
// the costs and the count, so every rank computes the same dealing without talking.
#include <cstddef>
#include <vector>

namespace grains {

// owner[u] in [0, teams) for every unit u of costs.size(). Units are taken in order of falling
// cost (ties: the lower unit first) and each goes to the team with the least estimated load so
// far (ties: the lower team). Equal costs give round robin: unit u to team u % teams.
// Throws std::invalid_argument when teams < 1 or a cost is negative or not finite.
std::vector<int> deal_by_cost(const std::vector<double>& costs, int teams);

// The units of team `team`, in increasing order.
std::vector<std::size_t> units_of(const std::vector<int>& owner, int team);

} // namespace grains
