#include "io/crystallize_interrupt.hpp"

#include <cstdio>

namespace grains {

std::string crystallize_ic_line(const nlohmann::json& r, std::size_t n_ics) {
    auto number = [&r](const char* k) {
        return r.contains(k) && r[k].is_number() ? r[k].get<double>() : 0.0;
    };
    // Umbrella sampling: selection ended by `stopped`, the cooling that followed by `after`.
    const std::string stopped = r.value("stopped_by", std::string("?"));
    std::string after = r.value("finished_by", std::string());
    if (after == stopped)
        after.clear();
    char b[400];
    std::snprintf(b, sizeof b,
                  "initial condition %ld (numbered 0 to %zu) finished: N_kk/N liquid %.4f, final "
                  "%.4f; final T %.3g; %.0f steps; stopped by %s%s%s",
                  static_cast<long>(number("ic")), n_ics > 0 ? n_ics - 1 : 0,
                  number("liquid_nkk_over_n"), number("final_nkk_over_n"),
                  number("final_temperature"), number("steps"), stopped.c_str(),
                  after.empty() ? "" : "; then cooled on until ", after.c_str());
    return b;
}

nlohmann::json interrupted_crystallize_summary(const std::map<std::size_t, nlohmann::json>& done,
                                               std::size_t n_ics) {
    nlohmann::json s = {{"version", GRAINS_VERSION},
                        {"checkpoint", "crystallize_checkpoint.json"},
                        {"initial_conditions_total", n_ics},
                        {"finished", nlohmann::json::array()},
                        {"initial_conditions", nlohmann::json::array()}};
    for (const auto& [ic, r] : done) {
        nlohmann::json j = r;
        j.erase("path");
        j.erase("snapshots");
        s["finished"].push_back(ic);
        s["initial_conditions"].push_back(j);
    }
    return s;
}

} // namespace grains
