#include "io/interrupt_notice.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>

namespace grains {

namespace {

// Formatted before the handler is installed: a handler may only call async-signal-safe
// functions (write, signal, raise), so it neither formats nor allocates.
char g_message[4096];
std::size_t g_length = 0;
int g_wake = -1; // the watcher's pipe, or -1: the handler ends the process itself

void end_by(int sig) {
    ssize_t rc = ::write(STDERR_FILENO, g_message, g_length);
    (void)rc;
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

void on_interrupt(int sig) {
    if (g_wake >= 0) {
        const unsigned char b = static_cast<unsigned char>(sig);
        ssize_t rc = ::write(g_wake, &b, 1);
        (void)rc;
        return;
    }
    end_by(sig);
}

} // namespace

InterruptNotice::InterruptNotice(const std::string& message, std::function<void(int)> keep)
    : keep_(std::move(keep)) {
    outer_message_.assign(g_message, g_length);
    outer_wake_ = g_wake;
    const std::string line = "\ngrains: " + message + "\n";
    g_length = std::min(line.size(), sizeof g_message);
    std::memcpy(g_message, line.data(), g_length);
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
            end_by(sig);
        });
        g_wake = pipe_[1];
    } else {
        g_wake = -1;
    }
    struct sigaction sa = {};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND; // a second signal takes the default action: the end at once
    // A signal the caller ignores (a background job of a script ignores SIGINT) stays ignored.
    sigaction(SIGINT, nullptr, &old_int_);
    sigaction(SIGTERM, nullptr, &old_term_);
    if (old_int_.sa_handler != SIG_IGN)
        sigaction(SIGINT, &sa, nullptr);
    if (old_term_.sa_handler != SIG_IGN)
        sigaction(SIGTERM, &sa, nullptr);
}

InterruptNotice::~InterruptNotice() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
    if (watcher_.joinable()) {
        g_wake = outer_wake_;
        const unsigned char quit = 0;
        ssize_t rc = ::write(pipe_[1], &quit, 1);
        (void)rc;
        watcher_.join();
    }
    g_wake = outer_wake_;
    g_length = outer_message_.size();
    std::memcpy(g_message, outer_message_.data(), g_length);
    for (int& fd : pipe_)
        if (fd >= 0) {
            ::close(fd);
            fd = -1;
        }
}

} // namespace grains
