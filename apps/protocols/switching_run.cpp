#include "protocols/switching_run.hpp"

#include <chrono>
#include <cmath>

#include "events.hpp"
#include "protocols/phase_timer.hpp"

namespace grains {

SwitchRun run_switching(const Scene& sc, PreparedScene& from,
                        const std::vector<double>& sizes_other, bool starts_on,
                        const std::vector<double>& switch_periods, double total_periods) {
    const auto t0 = std::chrono::steady_clock::now();
    Simulation& sim = *from.sim;
    const Ports ports = sim.state().ports;
    const double w0 = sc.drive.omega, period = 2.0 * M_PI / w0, dt = sim.dt();
    const long spp = std::lround(period / dt), every = sc.gain.sample_every;
    sim.set_damping(sc.dynamics.damping);
    sim.use_fixed_network(sc.gain.fixed_network);
    std::vector<double> sizes[2] = {sim.state().diameter, sizes_other};
    std::vector<double> u1;
    const long start = sim.step_index(), fallbacks_before = sim.forces().fixed_network_fallbacks();
    sim.set_sampler(
        every, [&](Simulation& s) { u1.push_back(s.state().ux[ports.output]); }, false);
    SwitchRun out;
    EventQueue q;
    int which = 0;
    for (double sp : switch_periods)
        q.schedule({start + std::lround(sp * spp), EventKind::resize, 0, [&](Simulation& s) {
                        which = 1 - which;
                        s.state().diameter = sizes[which];
                        s.invalidate_structure();
                        const bool on = (which == 0) == starts_on;
                        out.state_changes.push_back({s.time(), on ? 1 : 0});
                    }});
    q.schedule({start + std::lround(total_periods * spp), EventKind::stop, 0, nullptr});
    sim.start_drive(Drive{ports.input, sc.drive.amplitude, w0, sim.time(), sc.drive.hold_y});
    u1.push_back(0.0);
    run_events(sim, q);
    sim.set_sampler(0, nullptr);
    // Counted by the engine across resizes (invalidate_structure resets the fallback step).
    out.network_fell_back = sim.forces().fixed_network_fallbacks() > fallbacks_before;
    const std::size_t window =
        static_cast<std::size_t>(std::lround(sc.switching.window_periods * spp / every));
    const std::size_t hop =
        static_cast<std::size_t>(std::max(1L, std::lround(sc.switching.hop_periods * spp / every)));
    {
        PhaseTimer timer(AppPhase::analysis);
        out.f1 = sliding_window_amplitude(u1, dt * every, 0.0, w0, window, hop);
    }
    out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

} // namespace grains
