#pragma once
// While one lives, SIGINT and SIGTERM print its message (one line on stderr) and then end the
// process by the same signal with its default action (status 130 or 143 in a shell): for a long
// command whose finished work is kept on disk, so the user learns how to continue. A signal
// ignored when it is made stays ignored.
#include <csignal>
#include <string>

namespace grains {

class InterruptNotice {
  public:
    explicit InterruptNotice(const std::string& message);
    InterruptNotice(const InterruptNotice&) = delete;
    InterruptNotice& operator=(const InterruptNotice&) = delete;
    ~InterruptNotice();

  private:
    struct sigaction old_int_ = {}, old_term_ = {};
};

} // namespace grains
