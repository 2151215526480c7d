#pragma once
// The widest band gap against N_kk (the paper's band_Knobs): on the relaxed packing, the
// knobbed grains (given the light mass m_S, the rest m_L = ratio m_S) are placed on the sites
// with each N_kk from 0 to band_knobs.nkk_max, band_knobs.configurations placements each (the
// same placements for every ratio), and the widest gap w of each placement's spectrum is
// averaged.
#include <vector>

#include <nlohmann/json.hpp>

#include "model/snapshot.hpp"
#include "protocols/scene.hpp"

namespace grains {

// Rows: ratio, n_kk, n_kk / N, mean w, standard deviation of w, standard error of the mean,
// placements, distinct placements. Unreachable N_kk values are listed in the summary.
// The N_kk values run as parallel jobs on `threads` workers.
nlohmann::json measure_band_knobs(const Scene& sc, const Snapshot& relaxed, int threads,
                                  std::vector<std::vector<double>>* rows, bool progress);

} // namespace grains
