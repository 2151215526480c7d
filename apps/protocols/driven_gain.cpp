#include "protocols/driven_gain.hpp"

#include <algorithm>
#include <cmath>

#include "dft.hpp"
#include "events.hpp"

namespace grains {

DrivenGain run_driven_gain(const Scene& sc, Simulation& sim,
                           const std::function<void(double, double)>& progress) {
    const Ports ports = sim.state().ports;
    const double w0 = sc.drive.omega;
    DrivenGain r;
    sim.set_damping(sc.dynamics.damping);
    sim.use_fixed_network(sc.gain.fixed_network);
    const double dt = sim.dt();
    const long every = sc.gain.sample_every;
    const double period = 2.0 * M_PI / w0;
    const long steps_per_period = std::lround(period / dt);
    const long n_steps = std::lround(sc.gain.periods * period / dt);
    const long m = n_steps / every; // samples n = 0 .. M-1 at t = n Delta
    const double delta = dt * every;
    // Output (value) and input (value2) at omega0: the whole run, and each half alone.
    StreamingDft f13(w0, delta), f13a(w0, delta), f13b(w0, delta);
    // The bins beside omega0 (l +- 1, l +- 2) hold no steady-state response: what they hold is
    // transient, drift or noise, which reaches the omega0 bin as well.
    const double dw = 2.0 * M_PI / (static_cast<double>(m) * delta);
    std::vector<StreamingDft> side;
    for (double k : {-2.0, -1.0, 1.0, 2.0})
        side.emplace_back(w0 + k * dw, delta);
    EventQueue q;
    long n = 0;
    auto sample = [&](Simulation& s) {
        if (n >= m)
            return;
        const double u1 = s.state().ux[ports.output], u3 = s.state().ux[ports.input];
        f13.add(u1, u3);
        for (StreamingDft& d : side)
            d.add(u1);
        if (n < m / 2) { // each half alone: the window's error estimate (T vs T/2)
            f13a.add(u1, u3);
        } else {
            f13b.add(u1, u3);
        }
        if (sc.gain.record) {
            r.u1.push_back(u1);
            r.u3.push_back(u3);
        }
        ++n;
    };
    // Samples n = 0 .. M-1 at t = n Delta from the drive's start, inside the step loop (the
    // sampler's phase counts from here).
    sim.set_sampler(
        every, [&](Simulation& s) { sample(s); }, false); // positions only
    const double total = static_cast<double>(m * every);
    const long pe = std::max(1L, n_steps / 100);
    q.schedule({pe, EventKind::progress, pe, [&](Simulation& s) {
                    if (progress)
                        progress(static_cast<double>(s.step_index()), total);
                    s.checkpoint();
                }});
    q.schedule({m * every, EventKind::stop, 0, nullptr});
    // Contacts are counted once a period, and only once the fixed network gave up.
    const long start = sim.step_index();
    std::size_t last_contacts = 0;
    bool counting = false;
    q.schedule({steps_per_period, EventKind::sample, steps_per_period, [&](Simulation& s) {
                    if (s.forces().fixed_network_fallback_step() < 0)
                        return;
                    const ForceTotals t = s.compute_forces_and_totals();
                    const std::size_t c = t.pair_contacts + t.wall_contacts;
                    if (counting && c != last_contacts)
                        ++r.contact_changes;
                    last_contacts = c;
                    counting = true;
                }});
    sim.start_drive(Drive{ports.input, sc.drive.amplitude, w0, sim.time(), sc.drive.hold_y});
    sample(sim); // n = 0: the relaxed packing
    run_events(sim, q);
    sim.set_sampler(0, nullptr);
    r.gain = std::abs(f13.value()) / std::abs(f13.value2());
    r.gain_first_half = std::abs(f13a.value()) / std::abs(f13a.value2());
    r.gain_second_half = std::abs(f13b.value()) / std::abs(f13b.value2());
    for (const StreamingDft& d : side)
        r.side_bins = std::max(r.side_bins, std::abs(d.value()) / std::abs(f13.value2()));
    const Box& box = sim.state().box;
    r.coordinate_scale =
        std::max({sim.state().diameter[ports.output], std::abs(box.Lx), std::abs(box.Ly)});
    // Single-bin DFT of A sin(omega0 t) over M samples is A M / 2: report amplitudes.
    r.f1_amplitude = 2.0 * std::abs(f13.value()) / static_cast<double>(n);
    r.f3_amplitude = 2.0 * std::abs(f13.value2()) / static_cast<double>(n);
    r.samples = n;
    r.steps = sim.step_index() - start;
    r.steps_per_period = steps_per_period;
    r.dt = dt;
    r.delta = delta;
    r.fixed_network_fallback_step = sim.forces().fixed_network_fallback_step();
    return r;
}

} // namespace grains
