#pragma once
// The event scheduler: protocol steps on one time-ordered queue, the integrator
// advancing between them; detected events (list rebuild, contact change, non-finite state) fire
// after a step when a watched condition turns true. Times are step indices, so two events at
// the same time keep the order they were scheduled in.
#include <cstddef>
#include <functional>
#include <queue>
#include <string>
#include <vector>

namespace grains {

class Simulation;

enum class EventKind {
    resize,
    start_drive,
    stop_drive,
    set_damping,
    sample,
    checkpoint,
    progress,
    stop,
    custom
};

const char* event_kind_name(EventKind k);

struct Event {
    long step = 0;
    EventKind kind = EventKind::custom;
    long period = 0; // > 0: reschedule every `period` steps
    std::function<void(Simulation&)> action;
    long seq = 0; // set by the queue
};

class EventQueue {
  public:
    void schedule(Event e);
    bool empty() const { return q_.empty(); }
    const Event& next() const { return q_.top(); }
    Event pop();
    std::size_t size() const { return q_.size(); }

  private:
    struct Later {
        bool operator()(const Event& a, const Event& b) const {
            return a.step != b.step ? a.step > b.step : a.seq > b.seq;
        }
    };
    std::priority_queue<Event, std::vector<Event>, Later> q_;
    long seq_ = 0;
};

struct Watchers {
    std::function<void(Simulation&, std::size_t builds)> on_rebuild;
    // Contacts are counted every `contact_every` steps only when on_contacts_changed is set.
    std::function<void(Simulation&, std::size_t before, std::size_t after)> on_contacts_changed;
    long contact_every = 1;
    // A generic watched condition, checked every `condition_every` steps (counted from the
    // run's first step): the first time it is true the run records that step and stops there,
    // as a stop event would (e.g. an order parameter crossing a threshold).
    std::function<bool(Simulation&)> condition;
    long condition_every = 1;
};

struct RunReport {
    long steps = 0;
    std::size_t events_fired = 0;
    bool stopped = false;       // a stop event or the watched condition ended the run
    bool condition_met = false; // the watched condition turned true
    long condition_step = -1;   // the step index at which it did (-1: never)
};

// Runs the queue until it is empty or a stop event fires. Throws NonFiniteState from the step loop.
RunReport run_events(Simulation& sim, EventQueue& q, const Watchers& w = {});

} // namespace grains
