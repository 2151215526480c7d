#pragma once
// Bond-orientational order of a 2D configuration over a neighbour graph.
#include <span>

#include "model/box.hpp"
#include "voronoi_nkk.hpp"

namespace grains {

// Mean over points of the local hexatic order |psi6_j| = |sum_k exp(6 i theta_jk)| / n_j over
// the neighbours k of j in `g` (minimum images in periodic directions): 1 on a hexagonal
// lattice, 0 on a square one, ~0.3-0.5 in a dense liquid. A point without neighbours counts 0.
double mean_local_psi6(const VoronoiGraph& g, std::span<const double> x, std::span<const double> y,
                       const Box& box);

} // namespace grains
