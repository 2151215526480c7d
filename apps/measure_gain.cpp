// Gain at one operating point (paper Eq. Gain, Appendix A): MD with a streaming single-bin DFT,
// or linear response. Each result carries its error estimate and wall time.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "dft.hpp"
#include "events.hpp"
#include "linear_response.hpp"
#include "measure.hpp"
#include "output.hpp"

namespace grains {

nlohmann::json measure_gain(const Scene& sc, PreparedScene& p, GainData* data, bool progress) {
    const auto t0 = std::chrono::steady_clock::now();
    Simulation& sim = *p.sim;
    const Ports ports = sim.state().ports;
    const double w0 = sc.drive.omega;
    nlohmann::json j;
    j["omega0"] = w0;
    j["amplitude"] = sc.drive.amplitude;
    j["damping"] = sc.dynamics.damping;
    j["pressure"] = sc.pressure.include_walls ? p.contacts.pressure : p.contacts.pressure_no_walls;
    j["method"] = sc.gain.method;
    j["ports"] = {{"input", ports.input}, {"output", ports.output}};
    j["hold_input_y"] = sc.drive.hold_y;
    const Snapshot relaxed = sim.state().snapshot();
    // Linear response is cheap: always give its A0* (where MD stops being linear).
    LinearResponseSetup lrs{ports.input, ports.output, sc.drive.hold_y, sc.dynamics.damping};
    const LinearResponse lr = linear_response(relaxed, sc.law, lrs, {w0});
    const LinearResponsePoint& lp = lr.points.front();
    j["a0_break_linear"] = lp.a0_break;
    j["linear_valid"] = sc.drive.amplitude < lp.a0_break;
    j["gain_linear"] = lp.gain;
    if (sc.gain.method == "linear") {
        j["gain"] = lp.gain;
        j["F1_amplitude"] = lp.gain * sc.drive.amplitude; // for an infinite window
        j["F3_amplitude"] = sc.drive.amplitude;
        j["error_estimate"] = 0.0; // exact for the linearised model; see a0_break_linear
        j["error_parts"] = {{"window", 0.0}, {"time_step", 0.0}};
        j["wall_seconds"] = lr.wall_seconds;
        return j;
    }
    // The integrator's own steady state (velocity Verlet's frequency shift ~ omega^2 dt^2 / 24
    // and its damping factors), from one more solve: the time step's share of the MD error.
    LinearResponseSetup lrs_dt = lrs;
    lrs_dt.dt = sim.dt();
    const double gain_discrete = linear_response(relaxed, sc.law, lrs_dt, {w0}).points[0].gain;
    sim.set_damping(sc.dynamics.damping);
    sim.use_fixed_network(sc.gain.fixed_network);
    const double dt = sim.dt();
    const long every = sc.gain.sample_every;
    const double period = 2.0 * M_PI / w0;
    const long steps_per_period = std::lround(period / dt);
    const long n_steps = std::lround(sc.gain.periods * period / dt);
    const long m = n_steps / every; // samples n = 0 .. M-1 at t = n Delta
    const double delta = dt * every;
    StreamingDft f1(w0, delta), f3(w0, delta), f1a(w0, delta), f3a(w0, delta), f1b(w0, delta),
        f3b(w0, delta);
    // The bins beside omega0 (l +- 1, l +- 2) hold no steady-state response: what they hold is
    // transient, drift or noise, which reaches the omega0 bin as well.
    const double dw = 2.0 * M_PI / (static_cast<double>(m) * delta);
    std::vector<StreamingDft> side;
    for (double k : {-2.0, -1.0, 1.0, 2.0})
        side.emplace_back(w0 + k * dw, delta);
    if (data) {
        data->u1.clear();
        data->u3.clear();
        data->delta = delta;
    }
    std::size_t contact_changes = 0;
    EventQueue q;
    long n = 0;
    auto sample = [&](Simulation& s) {
        if (n >= m)
            return;
        const double u1 = s.state().ux[ports.output], u3 = s.state().ux[ports.input];
        f1.add(u1);
        f3.add(u3);
        for (StreamingDft& d : side)
            d.add(u1);
        if (n < m / 2) { // each half alone: the window's error estimate (T vs T/2)
            f1a.add(u1);
            f3a.add(u3);
        } else {
            f1b.add(u1);
            f3b.add(u3);
        }
        if (data && sc.gain.record) {
            data->u1.push_back(u1);
            data->u3.push_back(u3);
        }
        ++n;
    };
    // Samples n = 0 .. M-1 at t = n Delta from the drive's start, inside the step loop (the
    // sampler's phase counts from here).
    sim.set_sampler(
        every, [&](Simulation& s) { sample(s); }, false); // positions only
    Progress bar("gain p=" + std::to_string(j["pressure"].get<double>()),
                 static_cast<double>(m * every), progress);
    const long pe = std::max(1L, n_steps / 100);
    q.schedule({pe, EventKind::progress, pe, [&](Simulation& s) {
                    bar.update(static_cast<double>(s.step_index()));
                    s.checkpoint();
                }});
    q.schedule({m * every, EventKind::stop, 0, nullptr});
    // Contacts are counted once a period, and only once the fixed network gave up.
    const long start = sim.step_index();
    std::size_t last_contacts = 0;
    bool counting = false;
    q.schedule({steps_per_period, EventKind::sample, steps_per_period, [&](Simulation& s) {
                    if (s.fixed_network_fallback_step() < 0)
                        return;
                    const ForceTotals t = s.compute_forces_and_totals();
                    const std::size_t c = t.pair_contacts + t.wall_contacts;
                    if (counting && c != last_contacts)
                        ++contact_changes;
                    last_contacts = c;
                    counting = true;
                }});
    sim.start_drive(Drive{ports.input, sc.drive.amplitude, w0, sim.time(), sc.drive.hold_y});
    sample(sim); // n = 0: the relaxed packing
    run_events(sim, q);
    sim.set_sampler(0, nullptr);
    bar.finish();
    const double g = std::abs(f1.value()) / std::abs(f3.value());
    const double g1 = std::abs(f1a.value()) / std::abs(f3a.value());
    const double g2 = std::abs(f1b.value()) / std::abs(f3b.value());
    // Window: the larger change of G from T to either half, times 2 (a transient decaying within
    // the window can make one half agree with T by accident; tests/test_error_bars.cpp).
    // Time step: exact for the linearised model. Added as a bound, not in quadrature.
    double background = 0.0;
    for (const StreamingDft& d : side)
        background = std::max(background, std::abs(d.value()) / std::abs(f3.value()));
    const double err_window = 2.0 * std::max(std::abs(g - g1), std::abs(g - g2)) + background;
    const double err_dt = std::abs(gain_discrete - lp.gain);
    j["gain"] = g;
    j["gain_first_half"] = g1;
    j["gain_second_half"] = g2;
    j["error_estimate"] = err_window + err_dt;
    j["error_parts"] = {{"window", err_window},
                        {"time_step", err_dt},
                        {"gain_linear_at_dt", gain_discrete},
                        {"side_bins", background},
                        {"how",
                         "window: 2 max |G(T) - G(half)| over both halves + largest |F1| / |F3| "
                         "of the bins l +- 1, 2; time_step: "
                         "|G_lin(dt) - G_lin(0)|, the integrator's exact linear steady "
                         "state against the continuous one"}};
    // Single-bin DFT of A sin(omega0 t) over M samples is A M / 2: report amplitudes.
    j["F1_amplitude"] = 2.0 * std::abs(f1.value()) / static_cast<double>(n);
    j["F3_amplitude"] = 2.0 * std::abs(f3.value()) / static_cast<double>(n);
    j["samples"] = n;
    j["periods"] = sc.gain.periods;
    j["omega0_delta_over_2pi"] = w0 * delta / (2.0 * M_PI);
    j["steps"] = sim.step_index() - start;
    j["dt"] = dt;
    j["steps_per_period"] = steps_per_period;
    j["fixed_network_fallback_step"] = sim.fixed_network_fallback_step();
    const bool changed = sim.fixed_network_fallback_step() >= 0 && contact_changes > 0;
    j["contacts_changed"] = changed;
    // The time-step part comes from the linearised model: it bounds nothing once contacts change.
    j["error_parts"]["time_step_bounded"] = !changed && sc.drive.amplitude < lp.a0_break;
    if (changed)
        j["error_parts"]["how"] = j["error_parts"]["how"].get<std::string>() +
                                  "; contacts changed: the time-step part is the linear model's "
                                  "and does not bound the nonlinear run's";
    j["contact_changes_sampled"] = contact_changes;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    j["wall_seconds"] = wall;
    j["ns_per_step"] = 1e9 * wall / static_cast<double>(std::max(1L, sim.step_index() - start));
    return j;
}

} // namespace grains
