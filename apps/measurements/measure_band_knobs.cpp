#include "measurements/measure_band_knobs.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "band_gap.hpp"
#include "io/output.hpp"
#include "io/scene_description.hpp"
#include "knob_placements.hpp"
#include "measurements/measure.hpp"
#include "measurements/measurements.hpp"
#include "parallel/parallel_jobs.hpp"
#include "parallel/run_timing.hpp"
#include "protocols/prepare_scene.hpp"
#include "spectrum.hpp"

namespace grains {

namespace {

// One N_kk value: its placements (drawn exactly uniformly among all with that N_kk) and, for
// every ratio, the mean and spread of w.
nlohmann::json band_knobs_point(const Scene& sc, const Snapshot& relaxed,
                                const KnobPlacements& pl) {
    const Scene::BandKnobsSpec& b = sc.band_knobs;
    nlohmann::json j;
    j["n_kk"] = pl.target_nkk;
    if (!pl.unreachable.empty()) {
        j["unreachable"] = pl.unreachable;
        return j;
    }
    const std::size_t n = relaxed.size();
    double max_residual = 0.0;
    nlohmann::json per_ratio = nlohmann::json::array();
    for (double ratio : b.ratios) {
        double sum = 0.0, sum2 = 0.0;
        for (const auto& k : pl.placements) {
            Snapshot s = relaxed;
            for (std::size_t i = 0; i < n; ++i)
                s.mass[i] = k[i] ? sc.masses.m_small : ratio * sc.masses.m_small;
            const Spectrum sp = dense_spectrum(s, sc.law);
            max_residual = std::max(max_residual, sp.max_residual);
            const double w = band_gaps(sp.omega).widest.width();
            sum += w;
            sum2 += w * w;
        }
        const double m = static_cast<double>(pl.placements.size());
        const double mean = sum / m;
        // band_knobs.configurations >= 2: a spread needs two placements (one would read 0).
        const double sd =
            m > 1 ? std::sqrt(std::max(0.0, (sum2 - m * mean * mean) / (m - 1))) : 0.0;
        per_ratio.push_back({{"ratio", ratio},
                             {"mean_w", mean},
                             {"std_w", sd},
                             {"stderr_mean_w", sd / std::sqrt(m)}});
    }
    j["placements"] = pl.placements.size();
    j["distinct_placements"] = pl.distinct;
    j["placement_method"] = pl.method;
    if (pl.level_size > 0)
        j["placements_with_this_nkk"] = pl.level_size; // the level set's exact size
    j["ratios"] = per_ratio;
    j["max_eigen_residual"] = max_residual;
    j["eigen_residual_kind"] = "trace and norm"; // eigenvalues only: no vectors are kept
    return j;
}

} // namespace

nlohmann::json measure_band_knobs(const Scene& sc, const Snapshot& relaxed, int threads,
                                  std::vector<std::vector<double>>* rows, bool progress) {
    const auto t0 = std::chrono::steady_clock::now();
    PhaseTimer timer(AppPhase::analysis);
    const Scene::BandKnobsSpec& b = sc.band_knobs;
    if (b.ratios.empty())
        throw SceneError(sc.label() + ": key 'band_knobs.ratios' must list at least one ratio");
    const std::size_t n = relaxed.size();
    if (static_cast<std::size_t>(b.n_knobbed) > n)
        throw SceneError(sc.label() +
                         ": key 'band_knobs.n_knobbed' = " + std::to_string(b.n_knobbed) +
                         " is more than the " + std::to_string(n) + " grains of the lattice");
    // Every placement is a dense eigensolve (eigenvalues only: 11 s at 3000 grains, 0.4-0.6 s at
    // 1020, measured in bench/README.md): refuse sizes beyond the dense limit, and say how long
    // the rest will take when it is more than a few seconds. Each solve already runs on every
    // core (OpenBLAS), so parallel placements share the cores rather than divide the time.
    if (n > 3000)
        throw SceneError(sc.label() + ": band_knobs needs a dense spectrum per placement; " +
                         std::to_string(n) + " grains is above the dense limit of 3000");
    const double solves = static_cast<double>(b.configurations) *
                          static_cast<double>(b.nkk_max + 1) * static_cast<double>(b.ratios.size());
    const double seconds = solves * dense_spectrum_seconds(n, false);
    if (progress && seconds > 30.0)
        std::fprintf(stderr,
                     "grains: band_knobs: %.0f dense eigensolves of %zu modes, about %.0f s\n",
                     solves, 2 * n, seconds);
    KnobPlacementOptions o;
    o.n_knobbed = static_cast<std::size_t>(b.n_knobbed);
    o.count = static_cast<std::size_t>(b.configurations);
    o.seed = static_cast<std::uint64_t>(b.seed);
    std::vector<std::size_t> targets;
    for (long k = 0; k <= b.nkk_max; ++k)
        targets.push_back(static_cast<std::size_t>(k));
    const std::vector<KnobPlacements> placements = sample_knob_placements(relaxed, o, targets);
    const auto results = run_parallel_jobs(
        targets.size(), threads, "band_knobs",
        [&](std::size_t k) { return band_knobs_point(sc, relaxed, placements[k]); }, progress);
    rethrow_first_error(results);
    nlohmann::json curves = nlohmann::json::array(), unreachable = nlohmann::json::array();
    double max_residual = 0.0;
    for (std::size_t r = 0; r < b.ratios.size(); ++r) {
        nlohmann::json pts = nlohmann::json::array();
        for (const JobResult& res : results) {
            const nlohmann::json& p = res.value;
            if (p.contains("unreachable"))
                continue;
            const nlohmann::json& q = p["ratios"][r];
            const double nkk = p["n_kk"].get<double>();
            pts.push_back({{"n_kk", nkk},
                           {"n_kk_over_n", nkk / static_cast<double>(n)},
                           {"mean_w", q["mean_w"]},
                           {"std_w", q["std_w"]},
                           {"stderr_mean_w", q["stderr_mean_w"]},
                           {"placements", p["placements"]},
                           {"distinct_placements", p["distinct_placements"]},
                           {"placement_method", p["placement_method"]},
                           {"placements_with_this_nkk", p.value("placements_with_this_nkk", 0)}});
            if (rows)
                rows->push_back({b.ratios[r], nkk, nkk / static_cast<double>(n),
                                 q["mean_w"].get<double>(), q["std_w"].get<double>(),
                                 q["stderr_mean_w"].get<double>(), p["placements"].get<double>(),
                                 p["distinct_placements"].get<double>()});
        }
        curves.push_back({{"ratio", b.ratios[r]}, {"points", pts}});
    }
    for (const JobResult& res : results) {
        if (res.value.contains("unreachable"))
            unreachable.push_back(
                {{"n_kk", res.value["n_kk"]}, {"reason", res.value["unreachable"]}});
        else
            max_residual = std::max(max_residual, res.value["max_eigen_residual"].get<double>());
    }
    nlohmann::json j;
    j["n_grains"] = n;
    j["n_knobbed"] = b.n_knobbed;
    j["configurations"] = b.configurations;
    j["curves"] = curves;
    j["unreachable_n_kk"] = unreachable;
    j["max_eigen_residual"] = max_residual;
    j["eigen_residual_kind"] = "trace and norm"; // eigenvalues only: no vectors are kept
    j["wall_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return j;
}

namespace {

constexpr const char* kHeader =
    "ratio,n_kk,n_kk_over_n,mean_w,std_w,stderr_mean_w,placements,distinct_placements";

// The band_knobs keys a single key's limits cannot check, before anything is relaxed.
void check_band_knobs(const Scene& sc) {
    const long n = static_cast<long>(sc.lattice.nx) * sc.lattice.ny;
    if (sc.band_knobs.ratios.empty())
        throw SceneError(sc.label() + ": key 'band_knobs.ratios' must list at least one ratio");
    if (sc.band_knobs.n_knobbed > n)
        throw SceneError(sc.label() + ": key 'band_knobs.n_knobbed' = " +
                         std::to_string(sc.band_knobs.n_knobbed) + " is more than the " +
                         std::to_string(n) + " grains of the lattice");
}

MeasureResult run_band_knobs(const MeasureInput& in) {
    check_band_knobs(in.scene);
    PreparedScene p = prepare_scene(in.scene, 1);
    const Snapshot relaxed = p.sim->state().snapshot();
    CsvTable t{"band_knobs.csv", kHeader, {}};
    nlohmann::json j = measure_band_knobs(in.scene, relaxed, in.threads, &t.rows, in.progress);
    j["packing"] = describe(in.scene, p);
    MeasureResult r;
    r.summary = j;
    r.tables.push_back(std::move(t));
    return r;
}

void report_band_knobs(const MeasureInput&, const MeasureResult& r) {
    const nlohmann::json& j = r.summary;
    std::printf("band gap against N_kk: %d knobbed (light) of %d grains, %d placements per N_kk\n",
                j["n_knobbed"].get<int>(), j["n_grains"].get<int>(),
                j["configurations"].get<int>());
    std::printf("  %-8s %-6s %-9s %-10s %-10s %s\n", "mL/mS", "N_kk", "N_kk/N", "<w>", "sd(w)",
                "distinct");
    for (const auto& c : j["curves"])
        for (const auto& q : c["points"])
            std::printf("  %-8.4g %-6d %-9.4f %-10.5g %-10.3g %d\n", c["ratio"].get<double>(),
                        q["n_kk"].get<int>(), q["n_kk_over_n"].get<double>(),
                        q["mean_w"].get<double>(), q["std_w"].get<double>(),
                        q["distinct_placements"].get<int>());
    // Unreached N_kk values as runs (a large band_knobs.nkk_max leaves many above the edges).
    const auto& un = j["unreachable_n_kk"];
    for (std::size_t i = 0; i < un.size();) {
        std::size_t e = i;
        while (e + 1 < un.size() && un[e + 1]["n_kk"].get<int>() == un[e]["n_kk"].get<int>() + 1)
            ++e;
        std::printf("  N_kk = %d%s%s: not reached (%s)\n", un[i]["n_kk"].get<int>(),
                    e > i ? " to " : "",
                    e > i ? std::to_string(un[e]["n_kk"].get<int>()).c_str() : "",
                    un[i]["reason"].get<std::string>().c_str());
        i = e + 1;
    }
    std::printf("  largest eigen-residual %.2g, %.2f s\n", j["max_eigen_residual"].get<double>(),
                j["wall_seconds"].get<double>());
}

} // namespace

MeasurementEntry band_knobs_measurement() {
    MeasurementEntry m;
    m.name = "band_knobs";
    m.run = run_band_knobs;
    m.report = report_band_knobs;
    m.plot = "band_knobs";
    m.reads = device_keys();
    m.reads.insert(m.reads.end(), {"drive.enabled", "drive.omega", "band_knobs."});
    // Against one parameter: <w> at the lowest reachable N_kk of the first ratio.
    SweepTable& s = m.sweep;
    auto first_point = [](const char* k) {
        return [k](const nlohmann::json& r) {
            const auto& pts = r["curves"][0]["points"];
            return pts.empty() ? NAN : pts[0][k].get<double>();
        };
    };
    s.columns = {{"n_kk", first_point("n_kk"), "N_kk", "%-6.0f"},
                 {"mean_w", first_point("mean_w"), "<w>", "%-10.5g"},
                 {"std_w", first_point("std_w"), "sd(w)", "%-10.3g"},
                 {"wall_seconds", json_number("wall_seconds"), "wall s", "%.2f"}};
    s.network = true;
    s.point = [](const MeasureInput& in) {
        MeasureInput one{in.scene, in.text, in.sets, 1, false};
        nlohmann::json j = run_band_knobs(one).summary;
        j.erase("packing");
        return j;
    };
    s.summary_fields = [](const Scene& base) {
        return nlohmann::json{{"scene_source", base.source}};
    };
    return m;
}

} // namespace grains
