#include "protocols/scene.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "model/contacts.hpp"
#include "protocols/number_text.hpp"

namespace grains {

double estimated_bytes(std::int64_t n_grains) {
    return kBytesPerGrain * static_cast<double>(n_grains);
}

double machine_bytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 1e12;
}

Snapshot build_snapshot(const Scene& sc) {
    Snapshot s = hexagonal_lattice(sc.lattice);
    s.eps = sc.law.eps;
    assign_masses(s, sc.lattice, sc.masses);
    const double sigma = sc.lattice.sigma;
    if (sc.lx > 0.0) {
        // Grains of one row sit sigma apart: a shorter cell would overlap them.
        if (sc.lx < sc.lattice.nx * sigma * (1.0 - 1e-12))
            throw SceneError(sc.label() + ": key 'lattice.lx' = " + number_text12(sc.lx) +
                             " is below the lattice width nx * sigma = " +
                             number_text12(sc.lattice.nx * sigma) + ": the lattice does not fit");
        s.box.Lx = sc.lx;
    }
    if (sc.ly > 0.0) {
        const double need = s.box.Ly;
        if (sc.lattice.walls) {
            const double overlap = (need - sc.ly) / sigma; // each wall overlaps by half of this
            if (overlap > 2.0 * sc.max_wall_overlap)
                throw SceneError(sc.label() + ": key 'lattice.ly' = " + number_text12(sc.ly) +
                                 " makes the walls overlap the first and last rows by " +
                                 number_text12(0.5 * overlap) +
                                 " sigma, above lattice.max_wall_overlap = " +
                                 number_text12(sc.max_wall_overlap));
            // Centre the rows between the walls.
            for (double& y : s.y)
                y += 0.5 * (sc.ly - need);
        } else if (sc.ly < need * (1.0 - 1e-12)) {
            throw SceneError(sc.label() + ": key 'lattice.ly' = " + number_text12(sc.ly) +
                             " is below the lattice height " + number_text12(need) +
                             ": the lattice does not fit");
        }
        s.box.Ly = sc.ly;
    }
    // The cell grid's minimum image needs every periodic side above twice the neighbour range
    // (the largest inflated diameter plus the skin).
    const double range = sigma * (1.0 + expected_delta(sc)) + scene_skin(sc);
    auto side_check = [&](double side, const char* key, const std::string& what) {
        // A skin above its default that alone makes the range too long is the key to name.
        const double skin0 = Scene::Dynamics{}.skin * sigma;
        const double core = sigma * (1.0 + expected_delta(sc));
        if (side < 2.0 * range && sc.dynamics.skin * sigma > skin0 && side >= 2.0 * (core + skin0))
            throw SceneError(
                sc.label() + ": key 'dynamics.skin' = " + number_text12(sc.dynamics.skin) +
                " makes the neighbour range sigma (1 + Delta) + skin = " + number_text12(range) +
                " more than half the periodic " + what + " " + number_text12(side) +
                ": use dynamics.skin <= " +
                number_text12(std::floor((0.5 * side - core) / sigma * 1e6) * 1e-6));
        if (side < 2.0 * range)
            throw SceneError(sc.label() + ": key '" + key + "' gives a periodic " + what + " of " +
                             number_text12(side) +
                             ", below twice the neighbour range 2 (sigma (1 + Delta) "
                             "+ skin) = " +
                             number_text12(2.0 * range) +
                             " (Delta = " + number_text12(expected_delta(sc)) +
                             " from pressure.target, skin = " + number_text12(scene_skin(sc)) +
                             "): enlarge the lattice");
    };
    if (s.box.periodic_x)
        side_check(s.box.Lx, sc.lx > 0.0 ? "lattice.lx" : "lattice.nx", "width");
    if (s.box.periodic_y)
        side_check(s.box.Ly, sc.ly > 0.0 ? "lattice.ly" : "lattice.ny", "height");
    const LatticeSpec& l = sc.lattice;
    s.ports.input = lattice_index(l, 0, sc.ports.input_column);
    s.ports.output = lattice_index(l, l.ny - 1, sc.ports.output_column);
    const int crow = sc.ports.control_row >= 0 ? sc.ports.control_row : l.ny / 2;
    const int ccol = sc.ports.control_column >= 0 ? sc.ports.control_column : l.nx / 2;
    s.ports.control = lattice_index(l, crow, ccol);
    return s;
}

std::string Scene::label() const {
    std::string l = source;
    // Each change as typed, a long one cut: the message's subject, not an echo of any length.
    for (std::size_t i = 0; i < overrides.size() && i < overrides_named; ++i)
        l += (i ? ", " : " with --set ") +
             (overrides[i].size() > 60 ? overrides[i].substr(0, 57) + "..." : overrides[i]);
    return label_note.empty() ? l : l + " (" + label_note + ")";
}

std::string dt_limit_error(const Scene& sc, const TimeStepChoice& c) {
    return sc.label() + ": key 'dynamics.dt' = " + number_text12(c.dt) +
           (sc.dynamics.dt > 0.0 ? "" : " (automatic, dynamics.dt_safety)") +
           " is above the stability limit 2/omega_max = " + number_text12(c.dt_limit) +
           " (omega_max estimate " + number_text12(c.omega_max_estimate) +
           ", the smaller of the lattice's and the relaxed packing's)";
}

double expected_delta(const Scene& sc) {
    const double unit = sc.law.eps / (sc.lattice.sigma * sc.lattice.sigma);
    const double n =
        sc.pressure.control == "single" ? static_cast<double>(sc.lattice.nx) * sc.lattice.ny : 1.0;
    // p ~ sqrt(3) f / sigma for contact forces f = eps/sigma x: the law's overlap at that force.
    const double x = n * sc.pressure.target / (std::sqrt(3.0) * unit);
    return std::min(1.0, sc.law.visit([x](const auto& l) { return l.overlap_at_force(x); }));
}

TimeStepChoice choose_time_step(const Scene& sc, const Snapshot& s) {
    double m_min = s.mass.empty() ? 1.0 : s.mass[0];
    for (double m : s.mass)
        m_min = std::min(m_min, m);
    return choose_time_step(sc, estimate_stability(s, sc.law), m_min,
                            {sc.dynamics.damping, "dynamics.damping"}, sc.drive.enabled);
}

TimeStepChoice choose_time_step(const Scene& sc, const StabilityEstimate& e, double m_min,
                                const RunDamping& damping, bool drive) {
    TimeStepParams p;
    p.dt = sc.dynamics.dt;
    p.dt_safety = sc.dynamics.dt_safety;
    p.damping = damping.value;
    p.drive = drive;
    p.omega = sc.drive.omega;
    p.steps_per_period = sc.dynamics.steps_per_period;
    const TimeStepResult r = choose_time_step(p, e, m_min);
    const TimeStepRefusal& f = r.refusal;
    using Reason = TimeStepRefusal::Reason;
    switch (f.reason) {
    case Reason::none:
        break;
    case Reason::overdamped:
        throw SceneError(sc.label() + ": key 'dynamics.dt' = " + number_text12(f.dt) + " with " +
                         damping.key + " = " + number_text12(p.damping) +
                         " gives (b/m_min) dt = " + number_text12(f.ratio) +
                         ", above 2: the overdamped motion would be wrong; use dynamics.dt <= " +
                         number_text12(std::min(f.bound, r.choice.dt_limit *
                                                             (1.0 - 1e-9)))); // below the limit too
    case Reason::above_limit:
        throw SceneError(dt_limit_error(sc, r.choice));
    case Reason::damping_too_strong:
        throw SceneError(
            sc.label() + ": key '" + damping.key + "' = " + number_text12(p.damping) +
            " (mass / time) is too strong to integrate: exact damping needs a time "
            "step dt <= m_min / (2 b) = " +
            number_text(f.bound) + " (time units), less than 1e-9 of the run's own time scale (" +
            number_text(f.scale) +
            ": the contacts' stability limit or the drive period); use a smaller " + damping.key);
    case Reason::unusable:
        throw SceneError(sc.label() + ": key 'drive.omega' = " + number_text12(sc.drive.omega) +
                         " gives the time step " + number_text12(f.dt) + ", not a usable number");
    }
    return r.choice;
}

} // namespace grains
