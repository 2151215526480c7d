#pragma once
// What `grains crystallize` shows of its finished initial conditions before the end: the line
// printed as each one finishes, and the summary.json an interrupt writes beside the checkpoint.
#include <cstddef>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace grains {

// "initial condition 3 of 8 finished: N_kk/N liquid 0.1234, final 0.0567; T 1e-05; ..."
std::string crystallize_ic_line(const nlohmann::json& result, std::size_t n_ics);

// The interrupted run's summary: the finished initial conditions (without their paths and
// snapshots, which the checkpoint keeps), which they are, and how many the run has.
nlohmann::json interrupted_crystallize_summary(const std::map<std::size_t, nlohmann::json>& done,
                                               std::size_t n_ics);

} // namespace grains
