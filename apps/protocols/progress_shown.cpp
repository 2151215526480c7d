#include "protocols/progress_shown.hpp"

namespace grains {

namespace {
bool g_progress_shown = true;
} // namespace

void set_progress_shown(bool shown) {
    g_progress_shown = shown;
}
bool progress_shown() {
    return g_progress_shown;
}

} // namespace grains
