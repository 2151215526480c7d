#include "band_gap.hpp"
#include "io/scene_description.hpp"
#include "measurements/measure.hpp"
#include "measurements/measurements.hpp"
#include "parallel/run_timing.hpp"
#include "partial_spectrum.hpp"
#include "protocols/number_text.hpp"
#include "spectrum.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace grains {

double dense_spectrum_seconds(std::size_t n_grains, bool vectors) {
    // LAPACK dsyevd on OpenBLAS, both cores of a 2-core AMD EPYC (2026-12-16, bench/README.md):
    // BM_DenseSpectrum 11.1 s at 3000 grains (24 s when the machine is busy), 0.36-0.60 s at
    // 1020; BM_DenseSpectrumVectors 43 s (51 s busy) and 1.5-2.1 s. N^3 from the 3000-grain
    // anchors fits the 1020 times within their spread.
    const double at_3000 = vectors ? 43.0 : 11.1;
    return at_3000 * std::pow(static_cast<double>(n_grains) / 3000.0, 3.0);
}

void announce_dense_spectrum(std::size_t n_grains, bool vectors) {
    const double seconds = dense_spectrum_seconds(n_grains, vectors);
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
        const Spectrum sp = [&] {
            PhaseTimer timer(AppPhase::analysis);
            return dense_spectrum(s, sc.law);
        }();
        omega = sp.omega;
        const BandGaps g = band_gaps(omega, sc.analysis.gap_threshold);
        j["omega_max"] = omega.back();
        j["gap_width"] = g.widest.width();
        j["gap_low"] = g.widest.low;
        j["gap_high"] = g.widest.high;
        // Which bands the widest gap lies between: the modes below it. A sweep's plot joins
        // the gap of two points only where this is the same (the same pair of bands).
        j["gap_modes_below"] = g.widest.k_low + 1;
        nlohmann::json gaps = nlohmann::json::array();
        for (const Gap& x : g.above_threshold)
            gaps.push_back({{"low", x.low}, {"high", x.high}, {"width", x.width()}});
        j["gaps_above_threshold"] = gaps;
        j["n_zero_modes"] = sp.n_zero;
        j["n_negative_modes"] = sp.n_negative;
        j["mechanically_stable"] = sp.stable();
        j["max_residual"] = sp.max_residual;
        j["residual_kind"] = sp.residual_kind;
        j["wall_seconds"] = sp.wall_seconds;
    } else {
        const PartialSpectrum ps = [&] {
            PhaseTimer timer(AppPhase::analysis);
            return partial_spectrum(s, sc.law, target, sc.analysis.partial_modes);
        }();
        omega = ps.omega;
        j["max_residual"] = ps.max_residual;
        j["wall_seconds"] = ps.wall_seconds;
        j["spectra_iterations"] = ps.iterations;
    }
    if (target > 0.0) {
        Gap g = gap_containing(omega, target);
        // Below the lowest nonzero mode the gap's lower edge is the zero mode: 0, not its
        // rounding (a signed sqrt of -2e-14 is -1.4e-7).
        if (std::abs(g.low) <= 1e-6 && g.high > g.low)
            g.low = 0.0;
        j["target_omega"] = target;
        j["target_in_gap"] = g.width() > sc.analysis.gap_threshold; // a gap, not mode spacing
        j["target_gap_low"] = g.low;
        j["target_gap_high"] = g.high;
        // Above every mode there is no band to lie in (dense: above omega_max; partial: above
        // the highest mode computed).
        j["target_above_spectrum"] = !omega.empty() && target > omega.back();
    }
    if (data)
        data->omega = std::move(omega);
    return j;
}

namespace {

MeasureResult run_spectrum(const MeasureInput& in) {
    PreparedScene p = prepare_scene(in.scene, in.threads);
    SpectrumData d;
    MeasureResult r;
    r.summary = measure_spectrum(in.scene, p, &d);
    if (d.omega.empty())
        throw std::runtime_error("the spectrum has no modes");
    CsvTable t{"spectrum.csv", "k,omega", {}};
    for (std::size_t k = 0; k < d.omega.size(); ++k)
        t.rows.push_back({static_cast<double>(k + 1), d.omega[k]});
    r.tables.push_back(std::move(t));
    return r;
}

void report_spectrum(const MeasureInput& in, const MeasureResult& r) {
    const nlohmann::json& j = r.summary;
    const std::vector<std::vector<double>>& modes = r.tables.front().rows;
    print_packing(j);
    std::printf("spectrum (%s): %zu modes, omega_max %.6g", j["method"].get<std::string>().c_str(),
                modes.size(), modes.back()[1]);
    // A widest spacing below analysis.gap_threshold is mode spacing in a band, no band gap (a
    // uniform lattice's 0.19 read as one).
    const bool gap = !j.contains("gaps_above_threshold") || !j["gaps_above_threshold"].empty();
    if (j.contains("gap_width"))
        std::printf(gap ? ", widest gap %.6g [%.6g, %.6g]"
                        : ", no band gap (the widest spacing, %.6g [%.6g, %.6g], is below "
                          "analysis.gap_threshold = %s: mode spacing in a band)",
                    j["gap_width"].get<double>(), j["gap_low"].get<double>(),
                    j["gap_high"].get<double>(),
                    number_text(in.scene.analysis.gap_threshold).c_str());
    std::printf(" (frequencies in 1 / time, time = sqrt(m sigma^2 / eps))");
    std::printf("\n          max residual %.2e (%s), %.4f s\n", j["max_residual"].get<double>(),
                j.value("residual_kind", "eigen-residual").c_str(),
                j["wall_seconds"].get<double>());
    if (j.contains("target_omega") && j.value("target_above_spectrum", false))
        std::printf("          omega = %.6g lies above the %s (highest mode %.6g)\n",
                    j["target_omega"].get<double>(),
                    j["method"] == "dense" ? "spectrum" : "modes computed", modes.back()[1]);
    else if (j.contains("target_omega"))
        std::printf("          omega = %.6g lies %s [%.6g, %.6g]%s\n",
                    j["target_omega"].get<double>(),
                    j["target_in_gap"].get<bool>() ? "in the gap" : "in a band, between the modes",
                    j["target_gap_low"].get<double>(), j["target_gap_high"].get<double>(),
                    j["target_in_gap"].get<bool>() && j.contains("gap_low") &&
                            j["target_gap_low"] != j["gap_low"]
                        ? " (not the widest gap)"
                        : "");
}

} // namespace

std::vector<double> spectrum_omega(const MeasureResult& r) {
    std::vector<double> omega;
    for (const std::vector<double>& row : r.tables.front().rows)
        omega.push_back(row[1]);
    return omega;
}

MeasurementEntry spectrum_measurement() {
    MeasurementEntry m;
    m.name = "spectrum";
    m.help = "eigenfrequencies and band gaps of the relaxed packing";
    m.run = run_spectrum;
    m.report = report_spectrum;
    m.plot = "spectrum";
    // A spectrum never drives: of the drive it reads whether there is one and its frequency (the
    // time step's steps per period, analysis.target_omega's default).
    m.reads = device_keys();
    m.reads.insert(m.reads.end(), {"drive.enabled", "drive.omega", "analysis."});
    SweepTable& s = m.sweep;
    // An edge of the gap that holds analysis.target_omega; nan where it lies in a band.
    auto target_gap_edge = [](const char* k) {
        return [k](const nlohmann::json& r) {
            return r.value("target_in_gap", false) ? r[k].get<double>() : NAN;
        };
    };
    auto field = [](const char* k, double missing) {
        return [k, missing](const nlohmann::json& r) { return r.value(k, missing); };
    };
    s.columns = {
        {"pressure", field("pressure", 0.0), "pressure", "%-12.6g"},
        {"omega_max",
         [](const nlohmann::json& r) { return r["omega"].get<std::vector<double>>().back(); },
         "omega_max", "%-10.5g"},
        {"gap_width", field("gap_width", 0.0), "gap", "%-10.5g"},
        {"gap_low", field("gap_low", 0.0), "gap_low", "%-10.5g"},
        {"gap_high", field("gap_high", 0.0), "gap_high", "%-10.5g"},
        {"gap_modes_below", field("gap_modes_below", -1.0), "", ""},
        // Printed: over drive.omega (analysis.target_omega's default) it is the column that moves;
        // "w0_" says these three are of the drive frequency, not of the spectrum.
        {"target_in_gap",
         [](const nlohmann::json& r) { return r.value("target_in_gap", false) ? 1.0 : 0.0; },
         "w0_in_gap", "%-10.0f"},
        // Which gap holds the target: often not the widest one the gap columns show.
        {"target_gap_low", target_gap_edge("target_gap_low"), "w0_gap_lo", "%-10.5g"},
        {"target_gap_high", target_gap_edge("target_gap_high"), "w0_gap_hi", "%-10.5g"},
        // Printed: a changed network (a slide) shows in its contact count.
        {"n_contacts", json_number("n_contacts"), "contacts", "%-9.0f"},
        {"control_grain_contacts", field("control_grain_contacts", -1.0), "", ""},
        {"pressure_before_control",
         [](const nlohmann::json& r) {
             return r.value("pressure_before_control", r["pressure"].get<double>());
         },
         "", ""},
        // The control grain's effect, (p_on - p_off) / p_on (paper Fig. dpdr_3Part), where a
        // point resizes it.
        {"control_pressure_drop",
         [](const nlohmann::json& r) {
             if (!r.contains("pressure_before_control"))
                 return static_cast<double>(NAN);
             const double on = r["pressure_before_control"].get<double>();
             return (on - r["pressure"].get<double>()) / on;
         },
         "dp/p_on", "%-10.4g", "",
         [](const Scene& sc) { return sc.pressure.control_delta != 0.0; }}};
    s.note = [](const nlohmann::json& r) {
        // w0_in_gap 0 is both "in a band" and "above every mode": the row says which.
        if (r.value("target_above_spectrum", false) && r.contains("target_omega"))
            return "  omega0 " + number_text(r["target_omega"].get<double>()) +
                   " lies above the spectrum (omega_max " + number_text(r.value("omega_max", 0.0)) +
                   "): in no band";
        if (!r.value("target_in_gap", false) || !r.contains("gap_low") ||
            r["target_gap_low"] == r["gap_low"])
            return std::string();
        return "  omega0 " + number_text(r["target_omega"].get<double>()) +
               " lies in a narrower gap than the widest";
    };
    s.plot = "sweep";
    s.more = {{"spectra.csv", "value,k,omega", {}}};
    s.network = true;
    s.point = [](const MeasureInput& in) { // run_spectrum's, with the relaxed contact network
        PreparedScene p = prepare_scene(in.scene, in.threads);
        SpectrumData d;
        nlohmann::json j = measure_spectrum(in.scene, p, &d);
        if (d.omega.empty())
            throw std::runtime_error("the spectrum has no modes");
        j.erase("scene");
        j["omega"] = d.omega;
        j["contact_network"] = contact_network(p.sim->state().snapshot());
        return j;
    };
    s.summary_fields = [](const Scene& base) {
        return nlohmann::json{{"scene_source", base.source}};
    };
    s.extra = [](double value, nlohmann::json& r, SweepOutput& out) {
        const std::vector<double> om = r["omega"].get<std::vector<double>>();
        for (std::size_t k = 0; k < om.size(); ++k)
            out.more[0].rows.push_back({value, static_cast<double>(k + 1), om[k]});
        r.erase("omega");
    };
    return m;
}

} // namespace grains
