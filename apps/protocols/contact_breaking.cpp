#include "protocols/contact_breaking.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "model/contacts.hpp"

namespace grains {

std::vector<ContactKey> contacts_of(const Snapshot& s) {
    std::vector<ContactKey> c;
    for_each_pair_contact(s, [&](const PairContact& p) {
        c.emplace_back(static_cast<long>(p.i), static_cast<long>(p.j));
    });
    for_each_wall_contact(s, [&](std::size_t i, const WallContact& w) {
        c.emplace_back(static_cast<long>(i), w.normal > 0 ? kBottomWall : kTopWall);
    });
    std::sort(c.begin(), c.end());
    return c;
}

std::vector<ContactKey> missing(const std::vector<ContactKey>& from,
                                const std::vector<ContactKey>& now) {
    std::vector<ContactKey> out;
    std::set_difference(from.begin(), from.end(), now.begin(), now.end(), std::back_inserter(out));
    return out;
}

ContactBreaking run_contact_breaking(const Scene& sc, Simulation& sim, long n_steps, long every,
                                     const std::function<void(double)>& progress) {
    const Ports ports = sim.state().ports;
    const double period = 2.0 * M_PI / sc.drive.omega;
    ContactBreaking r;
    r.start = contacts_of(sim.state().snapshot());
    const std::vector<ContactKey>& start = r.start;
    r.at_max = sim.state();
    long period_index = -1;
    sim.set_damping(sc.dynamics.damping);
    sim.start_drive(
        Drive{ports.input, sc.drive.amplitude, sc.drive.omega, sim.time(), sc.drive.hold_y});
    const double t_start = sim.time();
    sim.set_sampler(
        every,
        [&](Simulation& s) {
            const std::vector<ContactKey> now = contacts_of(s.state().snapshot());
            const std::vector<ContactKey> gone = missing(start, now);
            const std::size_t formed = missing(now, start).size();
            ++r.samples;
            r.broken_sum += static_cast<double>(gone.size());
            r.formed_max = std::max(r.formed_max, formed);
            std::vector<ContactKey> u;
            std::set_union(r.ever_broken.begin(), r.ever_broken.end(), gone.begin(), gone.end(),
                           std::back_inserter(u));
            r.ever_broken.swap(u);
            while (r.first_reach.size() < gone.size()) // first time k were broken at once
                r.first_reach.push_back((s.time() - t_start) / period);
            if (gone.size() > r.max_broken) {
                r.max_broken = gone.size();
                r.max_time = s.time() - t_start;
                r.broken_at_max = gone;
                r.at_max = s.state();
            }
            const long k = static_cast<long>(std::floor((s.time() - t_start) / period));
            if (k != period_index) {
                r.timeline.push_back(
                    {static_cast<double>(k), 0.0, static_cast<double>(now.size())});
                period_index = k;
            }
            auto& row = r.timeline.back();
            row[1] = std::max(row[1], static_cast<double>(gone.size()));
            row[2] = std::min(row[2], static_cast<double>(now.size()));
        },
        false);
    const long chunk = std::max(1L, n_steps / 100);
    for (long done = 0; done < n_steps;) {
        const long n = std::min(chunk, n_steps - done);
        sim.advance(n);
        done += n;
        if (progress)
            progress(static_cast<double>(done));
    }
    sim.set_sampler(0, nullptr);
    r.end = contacts_of(sim.state().snapshot());
    return r;
}

} // namespace grains
