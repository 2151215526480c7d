#include "events.hpp"

#include <algorithm>

#include "simulation.hpp"

namespace grains {

const char* event_kind_name(EventKind k) {
    switch (k) {
    case EventKind::resize:
        return "resize";
    case EventKind::start_drive:
        return "start_drive";
    case EventKind::stop_drive:
        return "stop_drive";
    case EventKind::set_damping:
        return "set_damping";
    case EventKind::sample:
        return "sample";
    case EventKind::checkpoint:
        return "checkpoint";
    case EventKind::progress:
        return "progress";
    case EventKind::stop:
        return "stop";
    case EventKind::custom:
        return "custom";
    }
    return "?";
}

void EventQueue::schedule(Event e) {
    e.seq = seq_++;
    q_.push(std::move(e));
}

Event EventQueue::pop() {
    Event e = q_.top();
    q_.pop();
    return e;
}

RunReport run_events(Simulation& sim, EventQueue& q, const Watchers& w) {
    RunReport rep;
    const long start = sim.step_index();
    const bool watch_contacts = static_cast<bool>(w.on_contacts_changed);
    auto count = [&] {
        const ForceTotals t = sim.compute_forces_and_totals();
        return t.pair_contacts + t.wall_contacts;
    };
    std::size_t contacts = watch_contacts ? count() : 0;
    std::size_t builds = sim.forces().list().builds();
    const bool watch_condition = static_cast<bool>(w.condition);
    const long every = std::max(1L, w.condition_every);
    while (!q.empty()) {
        const long target = std::max(q.next().step, sim.step_index());
        // Step in pieces only as fine as the watchers need.
        while (sim.step_index() < target) {
            long piece = target - sim.step_index();
            if (watch_contacts)
                piece = std::min(piece, std::max(1L, w.contact_every));
            else if (w.on_rebuild)
                piece = 1;
            if (watch_condition) // up to the next multiple of `every` steps since the start
                piece = std::min(piece, every - (sim.step_index() - start) % every);
            sim.advance(piece);
            if (w.on_rebuild && sim.forces().list().builds() != builds) {
                builds = sim.forces().list().builds();
                w.on_rebuild(sim, builds);
            }
            if (watch_contacts) {
                const std::size_t c = count();
                if (c != contacts)
                    w.on_contacts_changed(sim, contacts, c);
                contacts = c;
            }
            if (watch_condition && (sim.step_index() - start) % every == 0 && w.condition(sim)) {
                rep.condition_met = true;
                rep.condition_step = sim.step_index();
                rep.stopped = true;
                rep.steps = sim.step_index() - start;
                return rep;
            }
        }
        Event e = q.pop();
        if (e.action)
            e.action(sim);
        ++rep.events_fired;
        if (e.kind == EventKind::stop) {
            rep.stopped = true;
            break;
        }
        if (e.period > 0) {
            e.step += e.period;
            q.schedule(std::move(e));
        }
    }
    rep.steps = sim.step_index() - start;
    return rep;
}

} // namespace grains
