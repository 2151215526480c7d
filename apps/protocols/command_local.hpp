#pragma once
// A value each command owns (its clock, its output folders, its resume line, its ranks' record),
// as HOOMD-blue's ExecutionConfiguration belongs to a simulation rather than to the process: a
// Scope makes it fresh when the command starts and drops it when the command ends, so commands
// run one after another in one process (a Python session) share nothing, and a folder's lock
// ends with its command. One command at a time per process: a second live Scope of a kind is
// refused (std::logic_error). Outside any command current() is nullptr, and each user says what
// it does then (a library call: nothing is timed, staged or locked).
#include <atomic>
#include <stdexcept>

namespace grains {

template <class T> class CommandLocal {
  public:
    // The live command's value, or nullptr. Threads a command starts may read it: it is set
    // before they start and cleared after they end.
    static T* current() { return slot().load(std::memory_order_acquire); }

    class Scope {
      public:
        Scope() {
            T* none = nullptr;
            if (!slot().compare_exchange_strong(none, &value_, std::memory_order_acq_rel))
                throw std::logic_error("one grains command at a time per process: another is "
                                       "still running");
        }
        ~Scope() { slot().store(nullptr, std::memory_order_release); }
        Scope(const Scope&) = delete;
        Scope& operator=(const Scope&) = delete;
        T& value() { return value_; }

      private:
        T value_;
    };

  private:
    static std::atomic<T*>& slot() {
        static std::atomic<T*> s{nullptr};
        return s;
    }
};

} // namespace grains
