#include "parallel/progress.hpp"

#include <algorithm>
#include <cstdio>
#include <unistd.h>
#include <utility>

#include "parallel/partition.hpp"

namespace grains {

double eta_seconds(double elapsed, double done, double total, double restored) {
    // Restored units finish at once and say nothing of the rate.
    const double d = std::min(done, total), ran = d - restored;
    return ran > 0.0 ? elapsed * (total - d) / ran : -1.0;
}

Progress::Progress(std::string label, double total, bool enabled, double restored,
                   std::chrono::steady_clock::time_point start)
    : label_(std::move(label)), total_(total), restored_(restored), enabled_(enabled),
      tty_(isatty(2) != 0), start_(start), last_(start_) {
    enabled_ = enabled_ && partition::is_root() && progress_shown();
}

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
    const double left = eta_seconds(el, done, total_, restored_);
    char eta[32] = "ETA --";
    if (left >= 0.0)
        std::snprintf(eta, sizeof eta, "ETA %.1fs", left);
    const int width = 30, fill = static_cast<int>(frac * width);
    std::fprintf(stderr, "%s%s [%.*s%*s] %5.1f%%  %.1fs elapsed, %s%s", tty_ ? "\r" : "",
                 label_.c_str(), fill, "##############################", width - fill, "",
                 100.0 * frac, el, eta, tty_ ? "" : "\n");
}

void Progress::finish() {
    if (!enabled_ || total_ <= 0.0)
        return;
    // Off a terminal each line stays: a 100% line already written is not written again.
    if (!tty_ && last_decile_ == 10)
        return;
    last_ = std::chrono::steady_clock::time_point{};
    last_decile_ = -1;
    update(total_);
    if (tty_)
        std::fprintf(stderr, "\n");
}

void Progress::abandon() {
    if (enabled_ && total_ > 0.0 && tty_)
        std::fprintf(stderr, "\n");
}

} // namespace grains
