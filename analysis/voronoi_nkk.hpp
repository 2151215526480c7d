#pragma once
// Voronoi neighbours of grain centres and N_kk, the number of knobbed-knobbed pairs whose Voronoi
// cells share an edge (the paper's measure of how far a mixture is from the alternating pattern).
//
// Cells are those of ALL grain centres. A periodic direction is handled by periodic images, a
// walled direction by mirror images across each wall: the mirror image stands in for the wall,
// so a grain's cell is bounded by the wall and wall edges are not counted as neighbours. (A box
// that is not periodic in x has walls at x = 0 and Lx in the same way.) The Delaunay
// triangulation of centres plus images is CGAL's, with exact predicates; only the dual edge
// lengths below are computed in floating point.
//
// Degenerate points: when four or more centres lie on a common circle (a square lattice) the
// Delaunay triangulation picks an arbitrary diagonal whose dual Voronoi edge has zero length.
// An edge counts only if its dual Voronoi edge is longer than tolerance * sigma (default 1e-9);
// a negative tolerance counts every Delaunay edge.
//
// Refused with std::invalid_argument: no grains, size mismatch, NaN or infinite coordinates, a
// non-positive or non-finite box length, a grain on or outside a wall, two grains at the same
// point (after wrapping periodic coordinates into [0, L)), and a set whose cells are bounded only
// by images beyond 2^22 images in all. A periodic direction adds images layer on layer (several
// box lengths away for a dilute or collinear set: a few grains in a large box, one row, one
// grain) until every cell is bounded. A cell that borders its own periodic image (one row in a
// periodic direction) has no neighbour pair there; two cells that share two edges through
// different images (a narrow or dilute periodic box) are one neighbour pair, counted once.
// Periodic coordinates may lie anywhere: they are wrapped.
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include "model/box.hpp"
#include "model/snapshot.hpp"

namespace grains {

struct VoronoiOptions {
    double sigma = 1.0;      // length scale of the tolerance (grain diameter)
    double tolerance = 1e-9; // an edge counts if its Voronoi edge is longer than tolerance * sigma
};

struct VoronoiGraph {
    // One entry {i, j}, i < j, per pair of cells sharing an edge, sorted.
    std::vector<std::pair<std::size_t, std::size_t>> edges;
    std::vector<int> neighbours; // per grain: number of grains whose cells share an edge with it
    std::size_t n_edges() const { return edges.size(); }
};

struct VoronoiNkk {
    std::size_t n_kk = 0;    // knobbed-knobbed pairs whose cells share an edge
    std::size_t n_edges = 0; // grain-grain Voronoi edges (wall edges excluded)
    std::vector<int> neighbours;
    std::vector<std::pair<std::size_t, std::size_t>> kk_edges; // the n_kk pairs, i < j, sorted
};

VoronoiGraph voronoi_neighbours(std::span<const double> x, std::span<const double> y,
                                const Box& box, const VoronoiOptions& opt = {});

VoronoiNkk voronoi_nkk(std::span<const double> x, std::span<const double> y, const Box& box,
                       const std::vector<bool>& knobbed, const VoronoiOptions& opt = {});

// N_kk from a graph already built (voronoi_neighbours), for a caller that needs the graph too.
VoronoiNkk knobbed_pairs(VoronoiGraph g, const std::vector<bool>& knobbed);

// Same, on a snapshot's current positions (reference + displacement).
VoronoiNkk voronoi_nkk(const Snapshot& s, const std::vector<bool>& knobbed,
                       const VoronoiOptions& opt = {});

} // namespace grains
