#include "protocols/phase_timer.hpp"

namespace grains {

AppClock& AppClock::instance() {
    static AppClock c;
    return c;
}

} // namespace grains
