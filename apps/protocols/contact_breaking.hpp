#pragma once
// Contacts that a drive breaks (paper Fig. ThreePort (b)): the device driven at port 3, its
// contacts compared with the undriven packing's every `every` steps.
#include <cstddef>
#include <functional>
#include <utility>
#include <vector>

#include "model/snapshot.hpp"
#include "protocols/scene.hpp"
#include "simulation.hpp"

namespace grains {

// A contact: grains {i, j}, i < j, or {i, wall} with wall -1 (bottom) or -2 (top).
using ContactKey = std::pair<long, long>;
inline constexpr long kBottomWall = -1, kTopWall = -2;

// The contacts of a configuration, sorted.
std::vector<ContactKey> contacts_of(const Snapshot& s);
// Of `from`, those not in `now` (both sorted).
std::vector<ContactKey> missing(const std::vector<ContactKey>& from,
                                const std::vector<ContactKey>& now);

struct ContactBreaking {
    std::vector<ContactKey> start, end; // the undriven packing's contacts and the last ones
    std::size_t samples = 0, max_broken = 0, formed_max = 0;
    double max_time = 0.0, broken_sum = 0.0; // max_time: since the drive started
    std::vector<ContactKey> broken_at_max, ever_broken;
    std::vector<double> first_reach; // [k - 1]: first time, in periods, k were broken at once
    State at_max;                    // the configuration with the most broken
    std::vector<std::vector<double>> timeline; // per drive period: largest broken, fewest contacts
};

// Drives `sim` (relaxed, the scene's damping) for n_steps, sampling every `every` steps;
// progress(done) with steps about a hundred times.
ContactBreaking run_contact_breaking(const Scene& sc, Simulation& sim, long n_steps, long every,
                                     const std::function<void(double)>& progress = {});

} // namespace grains
