#include "io/interrupt_notice.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>

namespace grains {

namespace {

// Formatted before the handler is installed: a handler may only call async-signal-safe
// functions (write, signal, raise), so it neither formats nor allocates.
char g_message[4096];
std::size_t g_length = 0;
int g_wake = -1; // the watcher's pipe, or -1: the handler ends the process itself
// Set by the first signal a handler takes: from then on any signal ends the process at once,
// even one that reaches a notice started after it (SA_RESETHAND resets only the handler the
// first signal ran).
volatile std::sig_atomic_t g_taken = 0;
int g_depth = 0; // notices alive

void end_by(int sig, const char* message, std::size_t length) {
    ssize_t rc = ::write(STDERR_FILENO, message, length);
    (void)rc;
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

volatile std::sig_atomic_t g_first_signal = 0;
struct timespec g_first_at = {};

void on_interrupt(int sig) {
    if (repeats_first_signal(sig))
        return;    // the same interrupt, delivered twice (timeout's group signal)
    if (g_taken) { // a second signal: the end at once, said in one line
        static const char second[] =
            "\ngrains: a second signal: ending now, before the first one's summary is written; "
            "the parts finished before it stay in their checkpoint (--resume continues them)\n";
        end_by(sig, second, sizeof second - 1);
        return;
    }
    g_taken = 1;
    if (g_wake >= 0) {
        const unsigned char b = static_cast<unsigned char>(sig);
        ssize_t rc = ::write(g_wake, &b, 1);
        (void)rc;
        return;
    }
    end_by(sig, g_message, g_length);
}

struct GapCover {
    std::string message;
    std::function<void(int)> keep;
    std::unique_ptr<InterruptNotice> notice; // the one in charge between two parts
};

GapCover& gap_cover() {
    static GapCover g;
    return g;
}

} // namespace

InterruptNotice::InterruptNotice(const std::string& message, std::function<void(int)> keep)
    : line_("\ngrains: " + message + "\n"), keep_(std::move(keep)) {
    outer_message_.assign(g_message, g_length);
    outer_wake_ = g_wake;
    g_length = std::min(line_.size(), sizeof g_message);
    std::memcpy(g_message, line_.data(), g_length);
    if (keep_ && ::pipe(pipe_) == 0) {
        ::fcntl(pipe_[1], F_SETFD, FD_CLOEXEC);
        ::fcntl(pipe_[0], F_SETFD, FD_CLOEXEC);
        watcher_ = std::thread([this] {
            unsigned char b = 0;
            while (true) {
                const ssize_t n = ::read(pipe_[0], &b, 1);
                if (n < 0 && errno == EINTR)
                    continue;
                if (n != 1 || b == 0) // the notice ends: no signal came
                    return;
                break;
            }
            const int sig = b;
            try {
                keep_(sig);
            } catch (const std::exception& e) {
                std::fprintf(stderr, "\ngrains: error: keeping the finished parts: %s\n", e.what());
            }
            std::fflush(stdout);
            // This notice's own message: another may have started while `keep` ran.
            end_by(sig, line_.data(), line_.size());
        });
        g_wake = pipe_[1];
    } else {
        g_wake = -1;
    }
    struct sigaction sa = {};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    // The handler stays: a second signal ends the process at once, said (on_interrupt), and a
    // repeat of the first (timeout's) is not taken for a second (SA_RESETHAND took it so, and
    // ended the process without a word before its summary was written).
    sa.sa_flags = 0;
    take_stop_signals(sa, old_int_, old_term_);
    ++g_depth;
}

InterruptNotice::~InterruptNotice() {
    // The outermost part's notice ends: the gap until the next part's is covered by a notice
    // that takes over before this one lets go, so that no moment is without a handler.
    GapCover& g = gap_cover();
    bool hand_over = g_depth == 1 && keep_ && !covers_gap_ && g.keep && !g.notice;
    if (hand_over) {
        try {
            auto next = std::make_unique<InterruptNotice>(g.message, g.keep);
            next->covers_gap_ = true;
            next->old_int_ = old_int_; // its end restores what this one found
            next->old_term_ = old_term_;
            next->outer_message_ = outer_message_;
            next->outer_wake_ = outer_wake_;
            g.notice = std::move(next);
        } catch (const std::exception&) { // no thread to be had: the gap stays open
            hand_over = false;
        }
    }
    if (!hand_over) {
        sigaction(SIGINT, &old_int_, nullptr);
        sigaction(SIGTERM, &old_term_, nullptr);
        g_wake = outer_wake_;
    }
    if (watcher_.joinable()) {
        const unsigned char quit = 0;
        ssize_t rc = ::write(pipe_[1], &quit, 1);
        (void)rc;
        watcher_.join(); // a signal taken: `keep` runs to its end, then the process ends
    }
    if (!hand_over) {
        g_length = outer_message_.size();
        std::memcpy(g_message, outer_message_.data(), g_length);
    }
    for (int& fd : pipe_)
        if (fd >= 0) {
            ::close(fd);
            fd = -1;
        }
    --g_depth;
}

void cover_gaps(const std::string& message, std::function<void(int)> keep) {
    GapCover& g = gap_cover();
    g.message = message;
    g.keep = std::move(keep);
}

void take_stop_signals(const struct sigaction& sa, struct sigaction& old_int,
                       struct sigaction& old_term) {
    sigaction(SIGINT, nullptr, &old_int);
    sigaction(SIGTERM, nullptr, &old_term);
    if (old_int.sa_handler != SIG_IGN)
        sigaction(SIGINT, &sa, nullptr);
    if (old_term.sa_handler != SIG_IGN)
        sigaction(SIGTERM, &sa, nullptr);
}

bool repeats_first_signal(int sig) {
    struct timespec now = {};
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (!g_first_signal) {
        g_first_at = now;
        g_first_signal = sig;
        return false;
    }
    const double since = static_cast<double>(now.tv_sec - g_first_at.tv_sec) +
                         1e-9 * static_cast<double>(now.tv_nsec - g_first_at.tv_nsec);
    return sig == g_first_signal && since < 0.5;
}

void uncover_gaps() {
    GapCover& g = gap_cover();
    g.keep = nullptr; // its notice's end leaves none after it
    g.notice.reset();
}

} // namespace grains
