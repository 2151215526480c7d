// grains crystallize: a knobbed mixture melted, then cooled by damping at constant volume or
// pressure, conventionally or by umbrella sampling, with N_kk / N (Voronoi neighbours of the body
// centres), the kinetic temperature and the area recorded. One task per initial condition, each
// on its own random streams, so the files depend on neither the thread count nor the number of
// MPI ranks the initial conditions are dealt to (whole, or their umbrella copies shared by a team
// of ranks); a checkpoint per finished initial condition and per umbrella round lets
// `--resume DIR` continue a killed run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "ensemble_statistics.hpp"
#include "io/configuration_file.hpp"
#include "io/crystallize_checkpoint.hpp"
#include "io/crystallize_checkpoint_check.hpp"
#include "io/crystallize_interrupt.hpp"
#include "io/crystallize_records.hpp"
#include "io/interrupt_notice.hpp"
#include "io/output.hpp"
#include "io/output_folder.hpp"
#include "io/part_checkpoint.hpp"
#include "io/scene_schema.hpp"
#include "measurements/measurements.hpp"
#include "parallel/parallel_jobs.hpp"
#include "parallel/partition.hpp"
#include "parallel/run_timing.hpp"
#include "protocols/cooling_run.hpp"
#include "protocols/knobbed_mixture.hpp"
#include "protocols/number_text.hpp"
#include "protocols/progress_shown.hpp"
#include "protocols/umbrella_sampling.hpp"
#include "random_placement.hpp"

namespace grains {

namespace {

// Mean and standard error over initial conditions (null with one).
nlohmann::json mean_and_error(const std::vector<double>& v) {
    return mean_error_json(mean_and_stderr(v));
}

// Compaction against cooling is judged where T first falls below this: hard disks at p = 5e-3
// and T = 1e-4 have pA/(NT) ~ 60, about 94% of close packing, so an equilibrated liquid there
// is nearly as dense as the cold packing.
constexpr double kColdTemperature = 1e-4;

constexpr const char* kHeader = "ic,time,temperature,nkk_over_n";
constexpr const char* kEnsembleHeader = "ic,time,area,packing_fraction,phase,round,pressure";

// Before any job starts: the keys that only this command reads, the time step, and the
// ensemble (a barostat or piston the box cannot take is refused naming the key).
void check_crystallize(const Scene& sc, const Snapshot& lattice) {
    const std::size_t n = lattice.size();
    const Scene::Crystallize& c = sc.crystallize;
    if (static_cast<std::size_t>(sc.knobs.count) > n)
        throw SceneError(sc.label() + ": key 'knobs.count' = " + std::to_string(sc.knobs.count) +
                         " is more than the " + std::to_string(n) + " grains of the lattice");
    if (c.constant_pressure && !(c.pressure > 0.0))
        throw SceneError(sc.label() +
                         ": key 'crystallize.pressure' must be > 0 with crystallize.ensemble = "
                         "\"constant_pressure\"");
    // Cooling ends once T falls below stop_temperature: at or above the start it would end
    // with the liquid and report it as the cooled packing.
    if (!(c.stop_temperature < c.start_temperature))
        throw SceneError(
            sc.label() +
            ": key 'crystallize.stop_temperature' = " + number_text(c.stop_temperature) +
            " must be below crystallize.start_temperature = " + number_text(c.start_temperature) +
            " (cooling stops once T falls below it: the run would end as a liquid)");
    // The frames are samples (every k-th); umbrella sampling's path is assembled from its
    // rounds' winners after the fact, and has no trajectory yet.
    if (c.trajectory_every > 0 && c.trajectory_every % c.sample_every != 0)
        throw SceneError(sc.label() + ": key 'crystallize.trajectory_every' = " +
                         std::to_string(c.trajectory_every) + " must be a multiple of " +
                         "crystallize.sample_every = " + std::to_string(c.sample_every) +
                         " (a frame is a sample)");
    if (c.trajectory_every > 0 && c.umbrella)
        throw SceneError(sc.label() + ": key 'crystallize.trajectory_every' is for cooling: "
                                      "umbrella sampling writes no trajectory yet (set it to 0)");
    using Selection = Scene::Crystallize::Selection;
    if (c.umbrella && c.selection == Selection::persistent && c.persist_time >= c.round_time)
        throw SceneError(
            sc.label() + ": key 'crystallize.persist_time' = " + number_text(c.persist_time) +
            " must be less than crystallize.round_time = " + number_text(c.round_time) +
            " (a drop must hold within a round to win it)");
    // Between walls a core's centre reaches a wall over the mirror ghost's barrier U(0) / 2 =
    // eps / 4: a start below a tenth of it keeps that crossing rare (scenes/crystallize.toml,
    // 8 initial conditions: 0.025 ran, also with knobs at offset 1 or the piston at its limit;
    // 0.05 lost a core within the melt, and 0.7, the time step's own limit, within 5 time units).
    if (lattice.box.has_walls() && sc.crystallize.start_temperature > 0.025 * sc.law.eps) {
        char b[320];
        std::snprintf(b, sizeof b,
                      ": key 'crystallize.start_temperature' = %g must be at most eps / 40 = %g "
                      "between walls: a grain reaches a wall's far side over the barrier eps / 4, "
                      "and a hotter liquid pushes cores through the walls",
                      sc.crystallize.start_temperature, 0.025 * sc.law.eps);
        throw SceneError(sc.label() + b);
    }
    // A light knob spin sets the time step (dt ~ sqrt(inertia)): knobs.inertia = 1e-12 on
    // scenes/crystallize.toml ran 10 minutes without ending a 25-time-unit run.
    if (sc.knobs.inertia > 0.0 && sc.knobs.count > 0 && sc.knobs.n > 0) {
        double m_min = std::numeric_limits<double>::infinity();
        for (double m : lattice.mass)
            m_min = std::min(m_min, m);
        const double i_min = 1e-2 * default_moment_of_inertia(m_min, sc.lattice.sigma);
        if (!(sc.knobs.inertia >= i_min)) {
            char b[320];
            std::snprintf(b, sizeof b,
                          ": key 'knobs.inertia' = %g must be at least %g (1/100 of m sigma^2 / 8 "
                          "for the lightest grain, m = %g): the knobs' spin sets the time step, "
                          "dt ~ sqrt(inertia), and a lighter spin takes over 10 times the steps; "
                          "0 gives m sigma^2 / 8",
                          sc.knobs.inertia, i_min, m_min);
            throw SceneError(sc.label() + b);
        }
    }
    if (c.constant_pressure) {
        auto fmt_g = [](double v) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "%g", v);
            return std::string(buf);
        };
        const PressureLimit p_max = crystallize_pressure_limit(sc, lattice);
        if (!(c.pressure <= p_max.value))
            throw SceneError(sc.label() + ": key 'crystallize.pressure' = " + fmt_g(c.pressure) +
                             " is above " + fmt_g(p_max.value) +
                             ", the largest pressure this scene's box takes: " + p_max.reason +
                             "; use " + fmt_g(p_max.value) + " or a lower crystallize.pressure");
    }
    const Mixture m = make_mixture(sc, lattice, 0, 0);
    const RestartPoint s = start_point(
        sc, lattice.box, m, crystallize_dt(sc, make_body_state(lattice.box, sc.law.eps, m.bodies)));
    // Each phase's steps counted in floating point before any count is formed: 1e12 at most.
    auto phase = [&](const char* key, double t) {
        const double steps = t / s.dt, limit = static_cast<double>(kMaxSteps);
        if (steps <= limit)
            return;
        // A set dynamics.dt far below the automatic one is what to name, where the automatic
        // step would fit. Bounds are rounded inwards at six digits, so following them runs.
        if (sc.dynamics.dt > 0.0) {
            // The bound serves every phase: the longest one sets it.
            const double longest =
                std::max({c.melt_time, c.max_time, c.umbrella ? c.round_time : 0.0});
            Scene automatic = sc;
            automatic.dynamics.dt = 0.0;
            const double dt0 =
                crystallize_dt(automatic, make_body_state(lattice.box, sc.law.eps, m.bodies));
            if (t / dt0 <= limit)
                throw SceneError(
                    sc.label() + ": key 'dynamics.dt' = " + number_text(s.dt) + " with " + key +
                    " = " + number_text(t) + " gives " + number_text(steps) +
                    " steps, more than the limit of 1e12 steps of a phase: use "
                    "dynamics.dt >= " +
                    number_text(longest / limit * (1.0 + 1e-5)) + " (or 0, automatic)");
        }
        const std::string at = sc.dynamics.dt > 0.0 ? " at dynamics.dt = " : " at dt = ";
        throw SceneError(sc.label() + ": key '" + key + "' = " + number_text(t) + " gives " +
                         number_text(steps) + " steps" + at + number_text(s.dt) +
                         ", more than the limit of 1e12 steps of a phase: use " + key +
                         " <= " + number_text(limit * s.dt * (1.0 - 1e-5)));
    };
    // The engine checks the box's ring against the step at the loose start, where the bulk
    // modulus is about p; the cold packing's is that of the hexagonal spring network,
    // K_c = sqrt(3) eps / (2 sigma^2) (~170 p at p = 5e-3), on the crystal's area N sqrt(3)/2
    // sigma^2: it must ring within the same omega dt <= 0.5 (5e-9 on
    // scenes/crystallize_pressure.toml blew the box up to packing fraction 0.02).
    if (c.constant_pressure) {
        const BarostatCoupling bc = barostat_coupling(sc, lattice.box, m.bodies, s.dt);
        const bool box = momentum_fixed(lattice.box);
        const double stiffness = cold_barostat_stiffness(sc, lattice.box, m.bodies.size());
        const double ring = std::sqrt(stiffness / bc.mass) * s.dt;
        if (!(ring <= 0.5)) {
            const std::string as_set =
                c.barostat_mass > 0.0
                    ? "key 'crystallize.barostat_mass' = " + number_text(c.barostat_mass) +
                          " must be at least " + number_text(bc.mass * ring * ring / 0.25)
                    : "key 'crystallize.barostat_time' = " + number_text(bc.time) +
                          (c.barostat_time > 0.0 ? "" : " (automatic)") + " must be at least " +
                          number_text(bc.time * ring / 0.5);
            throw SceneError(sc.label() + ": " + as_set + ": the cold packing's " +
                             (box ? "box" : "piston") +
                             " would ring at omega dt = " + number_text(ring) +
                             " (at most 0.5) at the time step " + number_text(s.dt));
        }
    }
    phase("crystallize.melt_time", c.melt_time);
    phase("crystallize.max_time", c.max_time);
    if (c.umbrella)
        phase("crystallize.round_time", c.round_time);
    // The damping rates go to the engine as they are: finite (the schema) and not negative.
    if (!(c.rotational_damping <= 1e300))
        throw SceneError(sc.label() + ": key 'crystallize.rotational_damping' = " +
                         number_text(c.rotational_damping) + " must be finite");
    try {
        (void)start_trajectory(sc, lattice.box, s, true);
    } catch (const std::invalid_argument& e) {
        if (!c.constant_pressure)
            throw SceneError(sc.label() + ": the mixture's run cannot start: " + e.what());
        // The barostat's (or piston's) keys first: their mass and damping set its ring and decay
        // rates, which the engine refuses against the step.
        throw SceneError(
            sc.label() + ": keys 'crystallize.barostat_mass' = " + number_text(c.barostat_mass) +
            " and 'crystallize.barostat_damping' = " + number_text(c.barostat_damping) +
            ", where 0 and -1 would mean the defaults from the packing, with "
            "'crystallize.pressure' = " +
            number_text(c.pressure) + ": " + e.what());
    }
}

// The snapshot nearest each asked-for N_kk (ties: the coldest).
nlohmann::json pick_snapshots(const std::vector<double>& wanted,
                              const std::vector<nlohmann::json>& per_ic) {
    nlohmann::json out = nlohmann::json::array();
    for (double want : wanted) {
        const nlohmann::json* best = nullptr;
        double gap = 0.0;
        for (const nlohmann::json& j : per_ic) {
            if (!j.contains("snapshots"))
                continue;
            for (const auto& s : j.at("snapshots")) {
                const double g = std::abs(s["nkk"].get<double>() - want);
                if (!best || g < gap ||
                    (g == gap &&
                     s["temperature"].get<double>() < (*best)["temperature"].get<double>())) {
                    best = &s;
                    gap = g;
                }
            }
        }
        if (best) {
            nlohmann::json s = *best;
            s["wanted_nkk"] = want;
            out.push_back(s);
        }
    }
    return out;
}

MeasureResult run_crystallize(const MeasureInput& in) {
    const auto t0 = std::chrono::steady_clock::now();
    const Scene& sc = in.scene;
    const Scene::Crystallize& c = sc.crystallize;
    const Snapshot lattice = build_snapshot(sc);
    const std::size_t n = lattice.size();
    check_crystallize(sc, lattice);
    const CheckpointEntryCheck entry_check(sc, lattice);
    CrystallizeCheckpoint ck(
        CheckpointOptions{in.checkpoint_dir, in.resume}, crystallize_fingerprint(sc),
        static_cast<std::size_t>(c.initial_conditions),
        [&](std::size_t ic, const nlohmann::json& e, bool finished) {
            finished ? entry_check.finished(ic, e) : entry_check.in_progress(ic, e);
        });
    // Interrupted, the run keeps its finished initial conditions: summary.json marked
    // interrupted lists them, and one line says how to go on.
    const std::size_t n_ics = static_cast<std::size_t>(c.initial_conditions);
    std::optional<InterruptNotice> notice;
    if (ck.on() && partition::is_root()) {
        const std::string dir = in.checkpoint_dir;
        const std::string kept =
            in.part_of.empty()
                ? "the finished initial conditions are kept in '" + dir + "'"
                : in.part_of + ", this curve's finished initial conditions in '" + dir + "'";
        notice.emplace("interrupted: " + kept +
                           " (summary.json says which); continue with: " + resume_command(dir),
                       [&ck, dir, n_ics](int sig) {
                           write_interrupted_summary(
                               dir, interrupted_crystallize_summary(ck.finished_on_disk(), n_ics),
                               sig);
                       });
    }
    if (ck.resumed_finished() > 0 && in.progress && partition::is_root())
        std::fprintf(stderr, "crystallize: resuming %s: %zu initial condition%s finished\n",
                     ck.path().c_str(), ck.resumed_finished(),
                     ck.resumed_finished() == 1 ? "" : "s");
    // A finished initial condition's trajectory is part of the result this run completes: the
    // resumed folder holds every file an uninterrupted run writes.
    if (c.trajectory_every > 0 && !in.checkpoint_dir.empty())
        for (std::size_t ic = 0; ic < n_ics; ++ic) {
            const std::string t = in.checkpoint_dir + "/trajectory_" + std::to_string(ic) + ".xyz";
            std::error_code ec;
            if (ck.finished(ic) && std::filesystem::is_regular_file(t, ec))
                keep_output(t);
        }
    // Umbrella sampling may share the copies of one initial condition over a team of ranks.
    const int per_ic = c.umbrella ? in.ranks_per_ic : 1;
    if (per_ic > c.copies)
        throw SceneError(sc.label() + ": --ranks-per-ic " + std::to_string(per_ic) +
                         " is more than the crystallize.copies = " + std::to_string(c.copies) +
                         " copies of an initial condition");
    const partition::Team team = partition::team_of(per_ic);
    // The team's messages as CBOR of the checkpoint's JSON (bit-exact: doubles as hex floats).
    auto send = [team](const nlohmann::json& j, int from) {
        std::string bytes;
        if (team.rank == from) {
            const std::vector<std::uint8_t> b = nlohmann::json::to_cbor(j);
            bytes.assign(b.begin(), b.end());
        }
        return nlohmann::json::from_cbor(partition::team_broadcast(team, bytes, from));
    };
    CopyTeam copy_team;
    copy_team.rank = team.rank;
    copy_team.size = team.size;
    copy_team.min = [team](std::pair<long, long> v) { return partition::team_min(team, v); };
    copy_team.share_time = [send](double v, int from) {
        return send(nlohmann::json(v), from).get<double>();
    };
    copy_team.share_round = [send](const RoundShare& s, int from) {
        return round_share_from_json(send(round_share_json(s), from));
    };
    const auto results = run_dealt_jobs(
        static_cast<std::size_t>(c.initial_conditions), in.threads, "crystallize",
        [&](std::size_t ic) {
            if (const nlohmann::json* done = ck.finished(ic))
                return *done;
            nlohmann::json r;
            if (c.umbrella) {
                std::optional<UmbrellaProgress> resume;
                if (const nlohmann::json* at = ck.in_progress(ic))
                    resume = umbrella_progress_from_json(*at);
                UmbrellaHooks hooks;
                hooks.resume = resume ? &*resume : nullptr;
                hooks.on_round = [&, ic](const UmbrellaProgress& st) {
                    ck.save_progress(ic, umbrella_progress_json(st));
                };
                hooks.team = copy_team;
                int owner = 0;
                r = crystallize_run_json(run_umbrella_ic(sc, lattice, ic, hooks, &owner));
                if (team.size > 1) // whole on the member that ran the last trajectory on
                    r = send(r, owner);
            } else if (c.trajectory_every > 0 && !in.checkpoint_dir.empty()) {
                // Every k-th sample a frame; the file is put in place whole with the result.
                XyzWriter xyz(in.checkpoint_dir + "/trajectory_" + std::to_string(ic) + ".xyz");
                const long k = c.trajectory_every / c.sample_every;
                const double split = species_mass_split(sc);
                long seen = 0;
                // The last sample, kept until the next: the run's final state ends the file
                // whatever trajectory_every, as grains nkk reads the last frame as the result.
                std::optional<std::pair<State, PathSample>> last;
                const auto frame = [&](const Simulation& s, const PathSample& p) {
                    if (seen++ % k == 0) {
                        xyz.write(s.state(), p.time, split, p.temperature); // the CSV's T
                        last.reset();
                    } else if (last) { // assigned, not made anew: no allocation per sample
                        last->first = s.state();
                        last->second = p;
                    } else {
                        last.emplace(s.state(), p);
                    }
                };
                r = crystallize_run_json(run_cooling_ic(sc, lattice, ic, frame));
                if (last)
                    xyz.write(last->first, last->second.time, split, last->second.temperature);
                xyz.commit();
            } else {
                r = crystallize_run_json(run_cooling_ic(sc, lattice, ic));
            }
            if (team.rank == 0) { // one member checkpoints a shared initial condition
                ck.save_finished(ic, r);
                if (in.progress && progress_shown()) // each as it finishes, not only at the end
                    std::fprintf(stderr, "crystallize: %s\n",
                                 crystallize_ic_line(r, n_ics).c_str());
            }
            return r;
        },
        in.progress, per_ic, {}, ck.resumed_finished());
    rethrow_first_error(results);
    if (partition::is_root())
        ck.keep_files(); // this run's own, beside its results
    PhaseTimer timer(AppPhase::analysis);
    const double core_area =
        static_cast<double>(n) * std::numbers::pi * sc.lattice.sigma * sc.lattice.sigma / 4.0;
    CsvTable t{"crystallize.csv", kHeader, {}};
    CsvTable e{"crystallize_ensemble.csv", kEnsembleHeader, {}};
    nlohmann::json per = nlohmann::json::array();
    std::vector<nlohmann::json> full;
    std::vector<double> finals, liquids, liquid_phi, final_phi, rounds, liquid_psi6, final_psi6;
    std::vector<double> liquid_t;     // per IC: the melt's mean kinetic temperature
    std::vector<double> random_final; // per IC: random placement on its final Voronoi graph
    std::vector<double> cold_ratio;   // per IC: phi when first below kColdTemperature / final
    std::map<std::string, long> stops, finishes;
    double edges = 0.0;
    for (const JobResult& r : results) {
        nlohmann::json j = r.value;
        const double ic = j["ic"].get<double>();
        double phi_sum = 0.0, phi_cold = -1.0;
        long phi_n = 0;
        std::vector<double> melt_t; // the melt's kinetic temperatures
        for (const auto& row : j["path"]) {
            const PathSample s = sample_from_json(row);
            if (phi_cold < 0.0 && s.phase != 0 && s.temperature < kColdTemperature)
                phi_cold = core_area / s.area;
            t.rows.push_back({ic, s.time, s.temperature, s.nkk_over_n});
            e.rows.push_back({ic, s.time, s.area, core_area / s.area, static_cast<double>(s.phase),
                              static_cast<double>(s.round), s.pressure});
            if (s.phase == 0) {
                phi_sum += core_area / s.area;
                melt_t.push_back(s.temperature);
                ++phi_n;
            }
        }
        if (melt_t.size() >= 2) { // its second half: the first holds the start's transient
            const std::size_t h = melt_t.size() / 2;
            double t_sum = 0.0;
            for (std::size_t i = h; i < melt_t.size(); ++i)
                t_sum += melt_t[i];
            j["liquid_temperature"] = t_sum / static_cast<double>(melt_t.size() - h);
            liquid_t.push_back(j["liquid_temperature"].get<double>());
        }
        j["liquid_packing_fraction"] = phi_n > 0 ? phi_sum / static_cast<double>(phi_n) : 0.0;
        j["final_packing_fraction"] = core_area / j["final_area"].get<double>();
        if (phi_cold > 0.0) { // never cold: the budget ended first (stopped_by says so)
            j["cold_packing_fraction"] = phi_cold;
            j["cold_over_final_packing_fraction"] =
                phi_cold / j["final_packing_fraction"].get<double>();
            cold_ratio.push_back(j["cold_over_final_packing_fraction"].get<double>());
        }
        const long final_edges = sample_from_json(j["path"].back()).edges;
        j["final_edges"] = final_edges;
        j["random_placement_final_nkk_over_n"] =
            random_placement_nkk(static_cast<std::size_t>(final_edges), n,
                                 static_cast<std::size_t>(sc.knobs.count)) /
            static_cast<double>(n);
        random_final.push_back(j["random_placement_final_nkk_over_n"].get<double>());
        full.push_back(j);
        j.erase("path");
        j.erase("snapshots");
        finals.push_back(j["final_nkk_over_n"].get<double>());
        liquids.push_back(j["liquid_nkk_over_n"].get<double>());
        liquid_phi.push_back(j["liquid_packing_fraction"].get<double>());
        final_phi.push_back(j["final_packing_fraction"].get<double>());
        liquid_psi6.push_back(j["liquid_psi6"].get<double>());
        final_psi6.push_back(j["final_psi6"].get<double>());
        if (c.umbrella)
            rounds.push_back(j["rounds"].get<double>());
        ++stops[j["stopped_by"].get<std::string>()];
        if (j.contains("finished_by"))
            ++finishes[j["finished_by"].get<std::string>()];
        edges += j["liquid_mean_edges"].get<double>();
        per.push_back(j);
    }
    edges /= static_cast<double>(results.size());
    const double k = static_cast<double>(sc.knobs.count), nn = static_cast<double>(n);
    nlohmann::json s;
    s["ensemble"] = c.constant_pressure ? "constant pressure" : "constant volume";
    s["method"] = c.umbrella ? "umbrella sampling" : "cooling";
    if (c.constant_pressure) {
        s["pressure"] = c.pressure;
        s["barostat"] = lattice.box.periodic_y ? "box barostat (isotropic)" : "wall piston";
        s["melt_thermostat"] =
            c.thermostat == Scene::Crystallize::Thermostat::langevin ? "langevin" : "bussi";
    }
    if (c.umbrella) {
        s["copies"] = c.copies;
        s["delta_n"] = c.delta_n;
        s["round_time"] = c.round_time;
        using Sel = Scene::Crystallize::Selection;
        s["selection"] = c.selection == Sel::persistent
                             ? "persistent"
                             : (c.selection == Sel::inherent ? "inherent" : "instantaneous");
        s["select_until_cold"] = c.select_until_cold;
        s["rounds"] = mean_and_error(rounds);
    }
    s["stopped_by"] = stops;
    if (c.umbrella)
        s["finished_by"] = finishes; // the cooling after selection ended
    s["n_grains"] = n;
    s["n_knobbed"] = sc.knobs.count;
    s["knobs_per_grain"] = sc.knobs.n;
    s["box"] = {{"lx", lattice.box.Lx},
                {"ly", lattice.box.Ly},
                {"periodic_x", lattice.box.periodic_x},
                {"periodic_y", lattice.box.periodic_y}};
    s["packing_fraction_cores"] = core_area / lattice.box.area();
    s["liquid_packing_fraction"] = mean_and_error(liquid_phi);
    s["final_packing_fraction"] = mean_and_error(final_phi);
    if (!cold_ratio.empty()) {
        // How far compaction lags cooling: phi when T first falls below kColdTemperature, over
        // the final phi (1: compacted by then; the rest is the cold packing yielding).
        nlohmann::json cr = mean_and_error(cold_ratio);
        cr["min"] = *std::min_element(cold_ratio.begin(), cold_ratio.end());
        cr["within_10_percent"] =
            std::count_if(cold_ratio.begin(), cold_ratio.end(), [](double r) { return r >= 0.9; });
        cr["of"] = cold_ratio.size();
        cr["temperature"] = kColdTemperature;
        s["cold_over_final_packing_fraction"] = cr;
    }
    // Mean local hexatic order over the Voronoi neighbours: 1 on a perfect hexagonal lattice.
    s["liquid_psi6"] = mean_and_error(liquid_psi6);
    s["final_psi6"] = mean_and_error(final_psi6);
    // The mean kinetic temperature of the melt's second half (constant pressure: thermostatted
    // at start_temperature), to judge the thermostat by.
    if (!liquid_t.empty()) {
        s["liquid_temperature"] = mean_and_error(liquid_t);
        if (c.constant_pressure)
            s["liquid_temperature"]["thermostat_target"] = c.start_temperature;
    }
    s["dt"] = per[0]["dt"];
    const bool langevin_melt =
        c.constant_pressure && c.thermostat == Scene::Crystallize::Thermostat::langevin;
    s["temperature_dof"] =
        momentum_fixed(lattice.box)
            ? std::string("2 per grain less 2 (momentum fixed), 1 per knobbed grain") +
                  (langevin_melt ? "; in the Langevin melt 2 per grain (its bath takes momentum)"
                                 : "")
            : "2 per grain, 1 per knobbed grain (walls: momentum not fixed)";
    s["rotational_damping"] = c.rotational_damping;
    s["initial_conditions"] = per;
    s["final_nkk_over_n"] = mean_and_error(finals);
    s["liquid_nkk_over_n"] = mean_and_error(liquids);
    // Knobs placed at random on a graph of E edges: E[N_kk] = E k (k - 1) / (N (N - 1)).
    s["liquid_mean_edges"] = edges;
    s["random_placement_nkk_over_n"] =
        k > 1.0 ? edges * k * (k - 1.0) / (nn * (nn - 1.0)) / nn : 0.0;
    // The same on each initial condition's final graph, E_final K (K - 1) / (N (N - 1)) / N:
    // what N_kk/N of the cooled packing would be with its knobs placed at random.
    s["random_placement_final_nkk_over_n"] = mean_and_error(random_final);
    if (!c.snapshot_nkk.empty())
        s["snapshots"] = pick_snapshots(c.snapshot_nkk, full);
    s["wall_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // A resumed result's cost: this run's and the earlier runs' until their last save.
    s["all_runs_wall_seconds"] = ck.earlier_seconds() + s["wall_seconds"].get<double>();
    MeasureResult r;
    r.summary = s;
    r.tables.push_back(std::move(t));
    r.tables.push_back(std::move(e));
    return r;
}

void report_crystallize(const MeasureInput&, const MeasureResult& r) {
    const nlohmann::json& j = r.summary;
    std::printf("crystallize (%s, %s): %d knobbed (%d knobs) of %d grains, dt %.4g time units "
                "(temperatures k_B T in eps, time = sqrt(m sigma^2 / eps))\n",
                j["ensemble"].get<std::string>().c_str(), j["method"].get<std::string>().c_str(),
                j["n_knobbed"].get<int>(), j["knobs_per_grain"].get<int>(),
                j["n_grains"].get<int>(), j["dt"].get<double>());
    std::printf("  %-4s %-10s %-10s %-10s %-8s %-10s %s\n", "ic", "liquid", "final", "final T",
                "phi", "steps", "stopped by");
    std::printf("  %-4s %-21s %-10s\n", "", "(N_kk/N)", "(eps)");
    for (const auto& c : j["initial_conditions"])
        std::printf("  %-4d %-10.4f %-10.4f %-10.3g %-8.4f %-10ld %s\n", c["ic"].get<int>(),
                    c["liquid_nkk_over_n"].get<double>(), c["final_nkk_over_n"].get<double>(),
                    c["final_temperature"].get<double>(), c["final_packing_fraction"].get<double>(),
                    c["steps"].get<long>(), c["stopped_by"].get<std::string>().c_str());
    // Every ensemble value with its standard error over the initial conditions (said once).
    const std::size_t n_ics = j["initial_conditions"].size();
    // A run the budget stopped is still cooling: its "final" values are not of a cold packing.
    std::size_t by_budget = 0;
    double warmest = 0.0;
    for (const auto& c : j["initial_conditions"])
        if (c["stopped_by"].get<std::string>() == "budget") {
            ++by_budget;
            warmest = std::max(warmest, c["final_temperature"].get<double>());
        }
    if (by_budget > 0)
        std::fprintf(
            stderr,
            "grains: warning: crystallize: %zu of %zu initial conditions stopped by the "
            "budget (crystallize.max_time) before T fell below crystallize.stop_temperature "
            "(the warmest at T = %.3g eps): their final values are of packings still "
            "cooling; raise crystallize.max_time or crystallize.damping\n",
            by_budget, n_ics, warmest);
    if (n_ics > 1)
        // A heading of the lines below (under the per-IC rows it read as theirs, which have none).
        std::printf("over the %zu initial conditions (+-: their standard error):\n", n_ics);
    else
        std::printf("  (one initial condition: no standard errors, which take at least two; "
                    "set crystallize.initial_conditions)\n");
    // A value of one initial condition among several (only one got cold) says so where it stands.
    const auto me = [&j, n_ics](const char* key, int digits) {
        return mean_error_text(j[key], digits) + (n_ics > 1 && !j[key]["stderr"].is_number()
                                                      ? " (one initial condition: no error)"
                                                      : "");
    };
    const nlohmann::json& rp = j["random_placement_final_nkk_over_n"];
    char random_final[96];
    // A periodic Voronoi graph of N points has 3N edges: then the value is the same on all.
    if (!rp["stderr"].is_number())
        std::snprintf(random_final, sizeof random_final, "%.4f", rp["mean"].get<double>());
    else if (rp["stderr"].get<double>() > 1e-9 * std::abs(rp["mean"].get<double>()))
        std::snprintf(random_final, sizeof random_final, "%.4f +- %.4f", rp["mean"].get<double>(),
                      rp["stderr"].get<double>());
    else
        std::snprintf(random_final, sizeof random_final, "%.4f, the same on every graph",
                      rp["mean"].get<double>());
    std::printf("  N_kk/N liquid %s (random placement on its mean graph %.4f), final %s (random "
                "placement on each final graph %s)\n",
                me("liquid_nkk_over_n", 4).c_str(), j["random_placement_nkk_over_n"].get<double>(),
                me("final_nkk_over_n", 4).c_str(), random_final);
    std::printf("  packing fraction liquid %s, final %s; psi6 liquid %s, final %s\n",
                me("liquid_packing_fraction", 4).c_str(), me("final_packing_fraction", 4).c_str(),
                me("liquid_psi6", 3).c_str(), me("final_psi6", 3).c_str());
    if (j.contains("liquid_temperature")) {
        const nlohmann::json& lt = j["liquid_temperature"];
        std::printf("  liquid kinetic temperature (the melt's second half) %.4g",
                    lt["mean"].get<double>());
        if (lt["stderr"].is_number())
            std::printf(" +- %.2g", lt["stderr"].get<double>());
        std::printf(" eps");
        if (lt.contains("thermostat_target"))
            std::printf(
                " (thermostat at %.4g: %+.1f%%)", lt["thermostat_target"].get<double>(),
                100.0 * (lt["mean"].get<double>() / lt["thermostat_target"].get<double>() - 1.0));
        std::printf("\n");
    }
    if (j.contains("cold_over_final_packing_fraction")) {
        const nlohmann::json& c = j["cold_over_final_packing_fraction"];
        std::printf("  cold / final packing-fraction ratio (phi when T first fell below %.0e, "
                    "over the final phi): %s "
                    "(lowest %.3f; %d of %d within 10%%)\n",
                    c["temperature"].get<double>(),
                    me("cold_over_final_packing_fraction", 3).c_str(), c["min"].get<double>(),
                    c["within_10_percent"].get<int>(), c["of"].get<int>());
    }
    std::printf("  %.2f s (all runs of this result: %.2f s)\n", j["wall_seconds"].get<double>(),
                j["all_runs_wall_seconds"].get<double>());
}

} // namespace

MeasurementEntry crystallize_measurement() {
    MeasurementEntry m;
    m.name = "crystallize";
    m.help = "cool a knobbed mixture (constant volume or pressure, cooling or umbrella sampling), "
             "N_kk/N and T recorded";
    m.resumable = true;
    m.team_ranks = true;
    // The built-in device is a driven crystal, not a knobbed mixture to melt.
    m.scene_required =
        "scenes/crystallize.toml (constant volume), scenes/crystallize_pressure.toml "
        "(constant pressure) or scenes/crystallize_umbrella.toml (umbrella "
        "sampling)";
    m.run = run_crystallize;
    m.report = report_crystallize;
    m.plot = "crystallize"; // N_kk/N and phi against T beside the random placement
    // A knobbed mixture built on the scene's lattice (its masses and ports as build_snapshot
    // places them), cooled with its own damping and pressure: no drive, no pressure.target.
    m.reads = {"model.", "lattice.", "masses.", "ports.", "dynamics.", "knobs.", "crystallize."};
    SweepTable& s = m.sweep;
    // A statistic of the point's summary; nan where it has none (no initial condition got
    // cold enough for the cold packing fraction, say).
    auto stat = [](const char* k, const char* which) {
        return [k, which](const nlohmann::json& r) {
            return r.contains(k) && r[k].is_object() && r[k].contains(which) &&
                           r[k][which].is_number()
                       ? r[k][which].get<double>()
                       : std::nan("");
        };
    };
    s.columns = {
        {"liquid_nkk_over_n", stat("liquid_nkk_over_n", "mean"), "liquid", "%-10.4f",
         "liquid_stderr"},
        {"liquid_stderr", stat("liquid_nkk_over_n", "stderr"), "+-", "%-8.4f"},
        {"final_nkk_over_n", stat("final_nkk_over_n", "mean"), "final", "%-10.4f", "final_stderr"},
        {"final_stderr", stat("final_nkk_over_n", "stderr"), "+-", "%-8.4f"},
        // What a random placement of the knobbed grains gives on the final Voronoi graphs: the
        // value N_kk/N is read against (crystallize.png draws it; the sweep's plot did not).
        {"random_final_nkk_over_n", stat("random_placement_final_nkk_over_n", "mean"), "random",
         "%-8.4f"},
        {"final_packing_fraction", stat("final_packing_fraction", "mean"), "phi", "%-8.4f",
         "final_packing_fraction_stderr"},
        {"final_packing_fraction_stderr", stat("final_packing_fraction", "stderr"), "+-", "%-8.4f"},
        // How far compaction lags the cooling: phi when T first fell below 1e-4 over the final
        // phi (mean and standard error over the initial conditions), and how many were within
        // 10% of their final phi then.
        {"cold_over_final_packing_fraction", stat("cold_over_final_packing_fraction", "mean"),
         "cold/final", "%-11.4f", "cold_over_final_stderr"},
        {"cold_over_final_stderr", stat("cold_over_final_packing_fraction", "stderr"), "+-",
         "%-8.4f"},
        {"cold_within_10_percent", stat("cold_over_final_packing_fraction", "within_10_percent"),
         "within", "%-7.0f"},
        {"cold_of", stat("cold_over_final_packing_fraction", "of"), "of", "%-4.0f"},
        {"wall_seconds", json_number("wall_seconds"), "wall s", "%.2f"}};
    s.plot = "crystallize_sweep"; // N_kk/N (liquid, final) and phi against the key
    s.point = [](const MeasureInput& in) {
        MeasureInput one{in.scene, in.text, in.sets, 1, false};
        nlohmann::json j = run_crystallize(one).summary;
        j.erase("initial_conditions");
        j.erase("snapshots");
        return j;
    };
    s.summary_fields = [](const Scene& base) {
        return nlohmann::json{{"scene_source", base.source},
                              {"ensemble", base.crystallize.constant_pressure ? "constant pressure"
                                                                              : "constant volume"}};
    };
    return m;
}

} // namespace grains
