#pragma once
// Output writers (SPEC section 7): summary.json, extended-XYZ trajectories, progress on stderr.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "state.hpp"

namespace grains {

nlohmann::json toml_to_json(const toml::table& t);

// Plain CSV: a header line, then rows of numbers at full precision.
void write_csv(const std::string& path, const std::string& header,
               const std::vector<std::vector<double>>& rows);

// Runs scripts/plot.py KIND DIR to draw DIR's data as PNG; warns (does not fail) when Python or
// matplotlib is missing.
void plot(const std::string& kind, const std::string& dir);

// Creates DIR if needed (called only after every input has been validated).
void make_out_dir(const std::string& dir);
void write_json(const std::string& path, const nlohmann::json& j);

// Extended XYZ frames that OVITO reads: species (S light / L heavy), position, radius, mass.
class XyzWriter {
  public:
    explicit XyzWriter(const std::string& path);
    void write(const State& st, double time, double mass_split);
    long frames() const { return frames_; }

  private:
    std::ofstream out_;
    long frames_ = 0;
};

// A progress bar with ETA on stderr; redrawn at most a few times a second.
class Progress {
  public:
    Progress(std::string label, double total, bool enabled = true);
    void update(double done);
    void finish();

  private:
    std::string label_;
    double total_;
    bool enabled_, tty_;
    std::chrono::steady_clock::time_point start_, last_;
    int last_decile_ = -1;
};

} // namespace grains
