#pragma once
// While one lives, SIGINT and SIGTERM print its message (one line on stderr) and then end the
// process by the same signal with its default action (status 130 or 143 in a shell): for a long
// command whose finished work is kept on disk, so the user learns how to continue. A signal
// ignored when it is made stays ignored.
//
// With a `keep` action, the signal handler only wakes a watcher thread (a handler may call
// nothing but async-signal-safe functions); the watcher runs `keep` (it writes the finished
// parts and the interrupted summary, as ordinary code), then prints the message and ends the
// process by the signal. A second signal while `keep` runs ends the process at once. Notices
// nest: the innermost acts, and its end restores the enclosing one.
#include <csignal>
#include <functional>
#include <string>
#include <thread>

namespace grains {

class InterruptNotice {
  public:
    explicit InterruptNotice(const std::string& message, std::function<void(int sig)> keep = {});
    InterruptNotice(const InterruptNotice&) = delete;
    InterruptNotice& operator=(const InterruptNotice&) = delete;
    ~InterruptNotice();

  private:
    struct sigaction old_int_ = {}, old_term_ = {};
    std::function<void(int)> keep_;
    std::thread watcher_;
    int pipe_[2] = {-1, -1};
    std::string outer_message_; // an enclosing notice's, restored with its watcher at the end
    int outer_wake_ = -1;
};

} // namespace grains
