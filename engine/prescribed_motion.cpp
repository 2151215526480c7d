#include "prescribed_motion.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace grains {

void PrescribedMotion::start(const Drive& d, State& st, double t) {
    if (d.grain < 0 || static_cast<std::size_t>(d.grain) >= st.size())
        throw std::invalid_argument("drive grain " + std::to_string(d.grain) + " out of range");
    drive_ = d;
    t_ = std::numeric_limits<double>::quiet_NaN();
    y_hold_ = st.uy[grain()];
    since_anchor_ = 0;
    step_dt_ = 0.0; // a new omega: the step's rotation is computed afresh
    place(st, t, 0.0);
}

} // namespace grains
