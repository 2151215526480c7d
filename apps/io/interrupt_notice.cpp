#include "io/interrupt_notice.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstring>

namespace grains {

namespace {

// Formatted before the handler is installed: a handler may only call async-signal-safe
// functions (write, signal, raise), so it neither formats nor allocates.
char g_message[1024];
std::size_t g_length = 0;

void on_interrupt(int sig) {
    ssize_t rc = ::write(STDERR_FILENO, g_message, g_length);
    (void)rc;
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

} // namespace

InterruptNotice::InterruptNotice(const std::string& message) {
    const std::string line = "\ngrains: " + message + "\n";
    g_length = std::min(line.size(), sizeof g_message);
    std::memcpy(g_message, line.data(), g_length);
    struct sigaction sa = {};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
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
}

} // namespace grains
