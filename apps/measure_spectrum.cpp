#include "band_gap.hpp"
#include "measure.hpp"
#include "partial_spectrum.hpp"
#include "spectrum.hpp"

#include <cmath>
#include <cstdio>

namespace grains {

void announce_dense_spectrum(std::size_t n_grains) {
    // BM_DenseSpectrum: 509 s at 3000 grains, 7.3 s at 1020 (2 cores, AVX-512): N^3.9 here.
    const double seconds = 509.0 * std::pow(static_cast<double>(n_grains) / 3000.0, 3.9);
    if (seconds < 5.0)
        return;
    std::fprintf(stderr,
                 "grains: dense eigensolver on %zu modes: about %.0f s here (no progress "
                 "until it ends); analysis.method = \"partial\" finds band edges faster\n",
                 2 * n_grains, seconds);
}

nlohmann::json measure_spectrum(const Scene& sc, PreparedScene& p, SpectrumData* data) {
    const Snapshot s = p.sim->state().snapshot();
    nlohmann::json j = describe(sc, p);
    const bool dense =
        sc.analysis.method == "dense" || (sc.analysis.method == "auto" && s.size() <= 3000);
    j["method"] = dense ? "dense" : "partial";
    const double target = sc.analysis.target_omega;
    std::vector<double> omega;
    if (dense) {
        announce_dense_spectrum(s.size());
        const Spectrum sp = dense_spectrum(s, sc.law);
        omega = sp.omega;
        const BandGaps g = band_gaps(omega, sc.analysis.gap_threshold);
        j["omega_max"] = omega.back();
        j["gap_width"] = g.widest.width();
        j["gap_low"] = g.widest.low;
        j["gap_high"] = g.widest.high;
        nlohmann::json gaps = nlohmann::json::array();
        for (const Gap& x : g.above_threshold)
            gaps.push_back({{"low", x.low}, {"high", x.high}, {"width", x.width()}});
        j["gaps_above_threshold"] = gaps;
        j["n_zero_modes"] = sp.n_zero;
        j["n_negative_modes"] = sp.n_negative;
        j["mechanically_stable"] = sp.stable();
        j["max_residual"] = sp.max_residual;
        j["wall_seconds"] = sp.wall_seconds;
    } else {
        const PartialSpectrum ps = partial_spectrum(s, sc.law, target, sc.analysis.partial_modes);
        omega = ps.omega;
        j["max_residual"] = ps.max_residual;
        j["wall_seconds"] = ps.wall_seconds;
        j["spectra_iterations"] = ps.iterations;
    }
    if (target > 0.0) {
        const Gap g = gap_containing(omega, target);
        j["target_omega"] = target;
        j["target_in_gap"] = g.width() > sc.analysis.gap_threshold; // a gap, not mode spacing
        j["target_gap_low"] = g.low;
        j["target_gap_high"] = g.high;
    }
    if (data)
        data->omega = std::move(omega);
    return j;
}

} // namespace grains
