#include "mechanical_stability.hpp"

#include <cmath>

#include "spectrum.hpp"

namespace grains {

MechanicalStability check_mechanical_stability(const Snapshot& s, const PairLaw& law) {
    return check_mechanical_stability(s, law, s.size() <= kDenseStabilityMaxGrains);
}

MechanicalStability check_mechanical_stability(const Snapshot& s, const PairLaw& law, bool dense) {
    MechanicalStability m;
    m.dense = dense;
    if (!dense) {
        m.n_negative = count_unstable_modes(s, law);
        return m;
    }
    const Spectrum sp = dense_spectrum(s, law);
    for (double l : sp.lambda)
        if (std::abs(l) > sp.zero_tol) {
            m.lambda_min = l;
            break;
        }
    m.n_negative = sp.n_negative;
    return m;
}

} // namespace grains
