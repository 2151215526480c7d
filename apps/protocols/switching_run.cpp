#include "protocols/switching_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "events.hpp"
#include "protocols/number_text.hpp"
#include "protocols/phase_timer.hpp"

namespace grains {

SwitchRun run_switching(const Scene& sc, PreparedScene& from,
                        const std::vector<double>& sizes_other, bool starts_on,
                        const std::vector<double>& switch_periods, double total_periods,
                        const std::function<void(double, double)>& progress) {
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
    const long n_steps = std::lround(total_periods * spp);
    q.schedule({start + n_steps, EventKind::stop, 0, nullptr});
    const std::size_t window =
        static_cast<std::size_t>(std::lround(sc.switching.window_periods * spp / every));
    const std::size_t hop =
        static_cast<std::size_t>(std::max(1L, std::lround(sc.switching.hop_periods * spp / every)));
    // The bar counts the windows' DFT terms too, in MD steps: a term costs about 1/64 of a step
    // of the 30-grain device (measured: 3.6 ns against 0.23 us), and a hop of one sample makes
    // them the longer part (24 s of a 25 s run, whose bar said 0.3 s before it counted them).
    const double samples = static_cast<double>(n_steps / every);
    const double windows =
        samples >= static_cast<double>(window)
            ? std::floor((samples - static_cast<double>(window)) / static_cast<double>(hop)) + 1.0
            : 0.0;
    const double analysis = windows * static_cast<double>(window) / 64.0;
    const double all = static_cast<double>(n_steps) + analysis;
    if (progress) {
        const long pe = std::max(1L, n_steps / 100);
        q.schedule({start + pe, EventKind::progress, pe, [&](Simulation& s) {
                        progress(static_cast<double>(s.step_index() - start), all);
                    }});
    }
    sim.start_drive(Drive{ports.input, sc.drive.amplitude, w0, sim.time(), sc.drive.hold_y});
    u1.push_back(0.0);
    run_events(sim, q);
    sim.set_sampler(0, nullptr);
    // Counted by the engine across resizes (invalidate_structure resets the fallback step).
    out.network_fell_back = sim.forces().fixed_network_fallbacks() > fallbacks_before;
    {
        PhaseTimer timer(AppPhase::analysis);
        const auto windows_done = [&](std::size_t done, std::size_t of) {
            if (progress && of > 0)
                progress(static_cast<double>(n_steps) +
                             analysis * static_cast<double>(done) / static_cast<double>(of),
                         all);
        };
        out.f1 = sliding_window_amplitude(u1, dt * every, 0.0, w0, window, hop, windows_done);
    }
    out.window_time = static_cast<double>(window) * dt * static_cast<double>(every);
    out.hop_time = static_cast<double>(hop) * dt * static_cast<double>(every);
    out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

double steady_periods_needed(double m_max, double damping, double omega0) {
    if (!(damping > 0.0))
        return 0.0;
    const double period = 2.0 * M_PI / omega0;
    return std::ceil(kSteadyDampingTimes * m_max / damping / period);
}

std::string steady_extension_refusal(const Scene& sc, double m_max) {
    const auto& sw = sc.switching;
    const double b = sc.dynamics.damping, w0 = sc.drive.omega, period = 2.0 * M_PI / w0;
    const double needed = steady_periods_needed(m_max, b, w0);
    const bool too_short =
        needed > sw.before_periods || (sw.mode == "step" && needed > sw.after_periods);
    if (!too_short || needed <= kMaxSteadyExtensionPeriods)
        return "";
    return "= " + number_text(b) + " gives the heaviest grains (m_max = " + number_text(m_max) +
           ") a damping time m_max / b of " + number_text(m_max / b / period) +
           " periods of drive.omega = " + number_text(w0) +
           ": a steady state before the switch needs switch.before_periods (and a step's "
           "switch.after_periods) of at least " +
           number_text(kSteadyDampingTimes) + " m_max / b = " + whole_text(needed) +
           " periods, more than the " + number_text(kMaxSteadyExtensionPeriods) +
           " the switch extends to by itself; set them that long, or raise dynamics.damping to "
           "at least " +
           number_text(kSteadyDampingTimes * m_max / (kMaxSteadyExtensionPeriods * period));
}

SwitchPeriods switch_periods(const Scene::SwitchSpec& sw, double needed) {
    const bool step = sw.mode == "step";
    SwitchPeriods p;
    p.before = std::max(sw.before_periods, needed);
    p.after = step ? std::max(sw.after_periods, needed) : sw.after_periods;
    p.total = p.before + (step ? p.after : 2.0 * sw.cycles * sw.half_periods);
    return p;
}

double windowed_mean(const WindowedAmplitude& a, double t_lo, double t_hi) {
    double s = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < a.f.size(); ++k)
        if (a.t_end[k] > t_lo && a.t_end[k] <= t_hi) {
            s += std::log(a.f[k]);
            ++n;
        }
    return n ? std::exp(s / n) : 0.0;
}

SteadyLevel steady_level(const WindowedAmplitude& a, double t_star) {
    SteadyLevel l;
    l.f = windowed_mean(a, 0.75 * t_star, t_star);
    l.previous = windowed_mean(a, 0.5 * t_star, 0.75 * t_star);
    if (l.f > 0.0 && l.previous > 0.0) {
        l.drift = std::abs(std::log(l.f / l.previous));
        l.rel_error = l.drift;
    }
    double s2 = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < a.f.size(); ++k)
        if (a.t_end[k] > 0.75 * t_star && a.t_end[k] <= t_star && l.f > 0.0 && a.f[k] > 0.0) {
            const double d = std::log(a.f[k] / l.f);
            s2 += d * d;
            ++n;
        }
    l.scatter = n > 1 ? std::sqrt(s2 / (n - 1)) : 0.0;
    return l;
}

double last_crossing(const WindowedAmplitude& a, double t_star, double f_on, double f_off) {
    const double mean = std::sqrt(f_on * f_off);
    for (std::size_t k = a.f.size(); k-- > 1;) {
        if (a.t_end[k] <= t_star)
            break;
        const double f0 = a.f[k - 1], f1 = a.f[k];
        if ((f0 - mean) * (f1 - mean) <= 0.0 && f0 != f1) {
            const double l0 = std::log(f0), l1 = std::log(f1), lm = std::log(mean);
            const double s = (lm - l0) / (l1 - l0);
            return a.t_end[k - 1] + s * (a.t_end[k] - a.t_end[k - 1]) - t_star;
        }
    }
    return -1.0;
}

SwitchingTime switching_time_with_error(const WindowedAmplitude& a, double t_star,
                                        const SteadyLevel& on, const SteadyLevel& off,
                                        double window_time, double hop_time) {
    SwitchingTime s;
    s.t = switching_time(a, t_star, on.f, off.f);
    if (s.t < 0.0)
        return s;
    s.last = last_crossing(a, t_star, on.f, off.f);
    s.window_part = window_time;
    s.hop_part = hop_time;
    s.band_part = std::max(s.last - s.t, 0.0);
    // sqrt((f_on e^{2 d}) f_off) = sqrt(f_on f_off) e^{d}: the threshold moved by its error d.
    const double d = 0.5 * (on.rel_error + off.rel_error);
    const double t_end = a.t_end.empty() ? t_star : a.t_end.back();
    for (const double sign : {-1.0, 1.0}) {
        const double t = switching_time(a, t_star, on.f * std::exp(2.0 * sign * d), off.f);
        // Not crossed at all: the crossing lies beyond the windows.
        const double moved = t < 0.0 ? std::max(t_end - t_star - s.t, 0.0) : std::abs(t - s.t);
        s.threshold_part = std::max(s.threshold_part, moved);
    }
    s.error = s.window_part + s.hop_part + s.threshold_part + s.band_part;
    return s;
}

} // namespace grains
