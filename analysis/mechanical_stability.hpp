#pragma once
// Whether a relaxed packing sits at a minimum of its energy: the number of negative eigenvalues
// of its dynamical matrix, and its lowest non-zero eigenvalue when that comes for free.
#include <cstddef>

#include "model/pair_law.hpp"
#include "model/snapshot.hpp"

namespace grains {

// Up to this many grains the dense spectrum decides (milliseconds here, and it also gives the
// lowest non-zero mode); above it, the inertia of the sparse Hessian, which scales to any N.
inline constexpr std::size_t kDenseStabilityMaxGrains = 300;

struct MechanicalStability {
    long n_negative = 0;     // eigenvalues below minus the zero-mode tolerance
    bool dense = false;      // the dense spectrum was computed (lambda_min is set)
    double lambda_min = 0.0; // lowest non-zero eigenvalue of the dynamical matrix (dense only)
    bool stable() const { return n_negative == 0; }
};

// The policy above: dense for s.size() <= kDenseStabilityMaxGrains, sparse inertia otherwise.
MechanicalStability check_mechanical_stability(const Snapshot& s, const PairLaw& law);
// One path forced (dense or sparse inertia), to compare them.
MechanicalStability check_mechanical_stability(const Snapshot& s, const PairLaw& law, bool dense);

} // namespace grains
