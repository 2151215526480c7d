#pragma once
// While one lives, SIGINT and SIGTERM print its message (one line on stderr) and then end the
// process by the same signal with its default action (status 130 or 143 in a shell): for a long
// command whose finished work is kept on disk, so the user learns how to continue. A signal
// ignored when it is made stays ignored.
//
// With a `keep` action, the signal handler only wakes a watcher thread (a handler may call
// nothing but async-signal-safe functions); the watcher runs `keep` (it writes the finished
// parts and the interrupted summary, as ordinary code), then prints the message and ends the
// process by the signal. A second signal while `keep` runs ends the process at once, whatever
// notices start or end meanwhile. Notices nest: the innermost acts, and its end restores the
// enclosing one.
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
    std::string line_; // the message as printed
    bool covers_gap_ = false;
    struct sigaction old_int_ = {}, old_term_ = {};
    std::function<void(int)> keep_;
    std::thread watcher_;
    int pipe_[2] = {-1, -1};
    std::string outer_message_; // an enclosing notice's, restored with its watcher at the end
    int outer_wake_ = -1;
};

// The gaps between the parts of a command whose parts each hold a notice of their own (a
// figure's curves, each a crystallisation or a sweep): from cover_gaps on, the end of the
// outermost notice that keeps parts leaves one with this message and `keep` in charge, so that
// a signal between two parts, or after the last, still keeps what is finished and says how to
// continue; the next part's notice nests in it. uncover_gaps ends it (the command has its
// result, or has failed): a signal then takes its default action again.
void cover_gaps(const std::string& message, std::function<void(int sig)> keep);

// Installs `sa` for SIGINT and SIGTERM, except a signal the process inherited ignored (a
// background job of a script ignores SIGINT; nohup): that one stays ignored. The actions
// before go to old_int and old_term, to be restored.
void take_stop_signals(const struct sigaction& sa, struct sigaction& old_int,
                       struct sigaction& old_term);
void uncover_gaps();

// For a signal handler (async-signal-safe): whether `sig` repeats the first stop signal this
// process took within half a second. `timeout -s INT` sends its signal to the command and again
// to its process group, so one interrupt can arrive twice: the repeat is the same interrupt, not
// the user's second (which ends the process at once). The first call records the signal.
bool repeats_first_signal(int sig);

} // namespace grains
