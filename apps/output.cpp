#include "output.hpp"

#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <stdexcept>
#include <unistd.h>

namespace grains {

namespace {
nlohmann::json node_to_json(const toml::node& n) {
    if (const auto* t = n.as_table())
        return toml_to_json(*t);
    if (const auto* a = n.as_array()) {
        nlohmann::json j = nlohmann::json::array();
        for (const auto& e : *a)
            j.push_back(node_to_json(e));
        return j;
    }
    if (n.is_integer())
        return *n.value<int64_t>();
    if (n.is_floating_point())
        return *n.value<double>();
    if (n.is_boolean())
        return *n.value<bool>();
    if (n.is_string())
        return *n.value<std::string>();
    return nullptr;
}
} // namespace

nlohmann::json toml_to_json(const toml::table& t) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, v] : t)
        j[std::string(k.str())] = node_to_json(v);
    return j;
}

void write_csv(const std::string& path, const std::string& header,
               const std::vector<std::vector<double>>& rows) {
    std::ofstream out(path);
    if (!out)
        throw std::runtime_error("cannot write " + path);
    out.precision(17);
    out << header << "\n";
    for (const auto& r : rows) {
        for (std::size_t c = 0; c < r.size(); ++c)
            out << (c ? "," : "") << r[c];
        out << "\n";
    }
}

void plot(const std::string& kind, const std::string& dir) {
    const std::string script = std::string(GRAINS_SOURCE_DIR) + "/scripts/plot.py";
    // Debian's interpreter carries Debian's matplotlib (scripts/setup installs it); a python3
    // earlier on PATH (pyenv, venv) may not.
    const char* py = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    const std::string cmd = std::string(py) + " '" + script + "' " + kind + " '" + dir + "'";
    std::fflush(stdout); // keep our lines before the script's
    if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "grains: warning: no figure drawn (%s failed)\n", cmd.c_str());
}

void make_out_dir(const std::string& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec)
        throw std::runtime_error("cannot create output folder " + dir + ": " + ec.message());
}

void write_json(const std::string& path, const nlohmann::json& j) {
    std::ofstream out(path);
    if (!out)
        throw std::runtime_error("cannot write " + path);
    out << std::setw(2) << j << "\n";
}

XyzWriter::XyzWriter(const std::string& path) : out_(path) {
    if (!out_)
        throw std::runtime_error("cannot write " + path);
    out_.precision(17);
}

void XyzWriter::write(const State& st, double time, double mass_split) {
    out_ << st.size() << "\n";
    out_ << "Lattice=\"" << st.box.Lx << " 0 0 0 " << st.box.Ly << " 0 0 0 1\" "
         << "Properties=species:S:1:pos:R:3:radius:R:1:mass:R:1 Time=" << time << " pbc=\"T "
         << (st.box.periodic_y ? "T" : "F") << " F\"\n";
    for (std::size_t i = 0; i < st.size(); ++i) {
        const double m = 1.0 / st.inv_mass[i];
        out_ << (m > mass_split ? "L" : "S") << " " << st.box.wrap_x(st.xr[i] + st.ux[i]) << " "
             << st.box.wrap_y(st.yr[i] + st.uy[i]) << " 0 " << 0.5 * st.diameter[i] << " " << m
             << "\n";
    }
    ++frames_;
}

Progress::Progress(std::string label, double total, bool enabled)
    : label_(std::move(label)), total_(total), enabled_(enabled), tty_(isatty(2) != 0),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

void Progress::update(double done) {
    if (!enabled_ || total_ <= 0.0)
        return;
    const auto now = std::chrono::steady_clock::now();
    const double frac = std::min(1.0, done / total_);
    const int decile = static_cast<int>(frac * 10.0);
    if (tty_ ? std::chrono::duration<double>(now - last_).count() < 0.25 : decile == last_decile_)
        return;
    last_ = now;
    last_decile_ = decile;
    const double el = std::chrono::duration<double>(now - start_).count();
    const double eta = frac > 0.0 ? el * (1.0 - frac) / frac : 0.0;
    const int width = 30, fill = static_cast<int>(frac * width);
    std::fprintf(stderr, "%s%s [%.*s%*s] %5.1f%%  %.1fs elapsed, ETA %.1fs%s", tty_ ? "\r" : "",
                 label_.c_str(), fill, "##############################", width - fill, "",
                 100.0 * frac, el, eta, tty_ ? "" : "\n");
}

void Progress::finish() {
    if (!enabled_ || total_ <= 0.0)
        return;
    last_ = std::chrono::steady_clock::time_point{};
    last_decile_ = -1;
    update(total_);
    if (tty_)
        std::fprintf(stderr, "\n");
}

} // namespace grains
