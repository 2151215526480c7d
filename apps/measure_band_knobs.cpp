#include "measure_band_knobs.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "band_gap.hpp"
#include "knob_placements.hpp"
#include "output.hpp"
#include "run_timing.hpp"
#include "spectrum.hpp"

namespace grains {

nlohmann::json measure_band_knobs(const Scene& sc, const Snapshot& relaxed,
                                  std::vector<std::vector<double>>* rows, bool progress) {
    const auto t0 = std::chrono::steady_clock::now();
    PhaseTimer timer(AppPhase::analysis);
    const Scene::BandKnobsSpec& b = sc.band_knobs;
    if (b.ratios.empty())
        throw SceneError(sc.source + ": key 'band_knobs.ratios' must list at least one ratio");
    const std::size_t n = relaxed.size();
    const double m_s = sc.masses.m_small;
    nlohmann::json curves = nlohmann::json::array(), unreachable = nlohmann::json::array();
    double max_residual = 0.0;
    Progress bar("band_knobs", static_cast<double>(b.nkk_max + 1), progress);
    std::vector<std::vector<std::vector<double>>> by_ratio(b.ratios.size());
    for (long nkk = 0; nkk <= b.nkk_max; ++nkk) {
        KnobPlacementOptions o;
        o.n_knobbed = static_cast<std::size_t>(b.n_knobbed);
        o.target_nkk = static_cast<std::size_t>(nkk);
        o.count = static_cast<std::size_t>(b.configurations);
        o.seed = static_cast<std::uint64_t>(b.seed) * 1000003u + static_cast<std::uint64_t>(nkk);
        KnobPlacements pl;
        try {
            pl = sample_knob_placements(relaxed, o);
        } catch (const std::runtime_error& e) {
            unreachable.push_back({{"n_kk", nkk}, {"reason", e.what()}});
            bar.update(static_cast<double>(nkk + 1));
            continue;
        }
        for (std::size_t r = 0; r < b.ratios.size(); ++r) {
            double sum = 0.0, sum2 = 0.0;
            for (const auto& k : pl.placements) {
                Snapshot s = relaxed;
                for (std::size_t i = 0; i < n; ++i)
                    s.mass[i] = k[i] ? m_s : b.ratios[r] * m_s;
                const Spectrum sp = dense_spectrum(s, sc.law);
                max_residual = std::max(max_residual, sp.max_residual);
                const double w = band_gaps(sp.omega).widest.width();
                sum += w;
                sum2 += w * w;
            }
            const double m = static_cast<double>(pl.placements.size());
            const double mean = sum / m;
            const double sd =
                m > 1 ? std::sqrt(std::max(0.0, (sum2 - m * mean * mean) / (m - 1))) : 0.0;
            by_ratio[r].push_back({b.ratios[r], static_cast<double>(nkk),
                                   static_cast<double>(nkk) / static_cast<double>(n), mean, sd,
                                   sd / std::sqrt(m), m, static_cast<double>(pl.distinct)});
        }
        bar.update(static_cast<double>(nkk + 1));
    }
    bar.finish();
    for (std::size_t r = 0; r < b.ratios.size(); ++r) {
        nlohmann::json pts = nlohmann::json::array();
        for (const auto& row : by_ratio[r]) {
            pts.push_back({{"n_kk", row[1]},
                           {"n_kk_over_n", row[2]},
                           {"mean_w", row[3]},
                           {"std_w", row[4]},
                           {"stderr_mean_w", row[5]},
                           {"placements", row[6]},
                           {"distinct_placements", row[7]}});
            if (rows)
                rows->push_back(row);
        }
        curves.push_back({{"ratio", b.ratios[r]}, {"points", pts}});
    }
    nlohmann::json j;
    j["n_grains"] = n;
    j["n_knobbed"] = b.n_knobbed;
    j["configurations"] = b.configurations;
    j["curves"] = curves;
    j["unreachable_n_kk"] = unreachable;
    j["max_eigen_residual"] = max_residual;
    j["wall_seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return j;
}

} // namespace grains
