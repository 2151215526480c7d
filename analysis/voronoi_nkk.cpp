// The only translation unit that includes CGAL (compile time, and its number types stay here).
#include "voronoi_nkk.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tuple>

namespace grains {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_2<K, Tds>;
using Point = K::Point_2;

// One copy of a grain: shift s (in box lengths) in a periodic direction; mirrored across a wall
// in a walled direction (then it only stands in for the wall).
struct Image {
    std::uint32_t grain;
    std::int32_t sx, sy;
    bool mirrored;
};

struct AxisCopy {
    double v;
    std::int32_t shift;
    bool mirrored;
};

// Copies of coordinate v in [0, L) (periodic) or (0, L) (walls) that land in [-m, L + m]: in a
// periodic direction every shift whose copy lands there (m may exceed L: a dilute box needs
// images several box lengths away), in the order 0, +1, -1, +2, -2, ...; across a wall one
// mirror image each side.
void axis_copies(double v, double L, bool periodic, double m, std::vector<AxisCopy>& out) {
    out.clear();
    out.push_back({v, 0, false});
    if (periodic) {
        for (std::int32_t s = 1;; ++s) {
            const bool up = v + s * L < L + m, down = v - s * L >= -m;
            if (up)
                out.push_back({v + s * L, s, false});
            if (down)
                out.push_back({v - s * L, -s, false});
            if (!up && !down)
                break;
        }
    } else {
        if (v <= m)
            out.push_back({-v, 0, true});
        if (v >= L - m)
            out.push_back({2.0 * L - v, 0, true});
    }
}

[[noreturn]] void too_small(const std::string& why) {
    throw std::invalid_argument("voronoi: box too small for the image construction: " + why);
}

double wrap(double v, double L) {
    double w = v - L * std::floor(v / L);
    if (w >= L) // v just below a multiple of L rounds up to L
        w -= L;
    return w;
}

// The disk of radius r around (cx, cy) lies where every image is present: then no image left
// out can fall inside it, so the face is Delaunay for the infinite image set too.
bool inside_axis(double c, double r, double L, bool periodic, double m) {
    if (!periodic && m >= L)
        return true; // every mirror image is present: nothing lies beyond
    return c - r > -m && c + r < L + m;
}

struct Attempt {
    bool ok = false;
    std::vector<std::tuple<std::size_t, std::size_t, int, int>> edges; // i, j, sx, sy
};

// The number of copies axis_copies gives all coordinates of one axis, without making them.
double copies_per_axis(double L, bool periodic, double m) {
    return periodic ? 1.0 + 2.0 * std::ceil(m / L) : 3.0;
}

Attempt triangulate(const std::vector<double>& x, const std::vector<double>& y, const Box& box,
                    double mx, double my, double min_length) {
    const std::size_t n = x.size();
    std::vector<Image> images;
    std::vector<std::pair<Point, std::uint32_t>> pts;
    images.reserve(2 * n);
    pts.reserve(2 * n);
    std::vector<AxisCopy> cx, cy;
    for (std::size_t i = 0; i < n; ++i) {
        axis_copies(x[i], box.Lx, box.periodic_x, mx, cx);
        axis_copies(y[i], box.Ly, box.periodic_y, my, cy);
        for (std::size_t a = 0; a < cx.size(); ++a)
            for (std::size_t b = 0; b < cy.size(); ++b) {
                pts.emplace_back(Point(cx[a].v, cy[b].v),
                                 static_cast<std::uint32_t>(images.size()));
                images.push_back({static_cast<std::uint32_t>(i), cx[a].shift, cy[b].shift,
                                  cx[a].mirrored || cy[b].mirrored});
            }
    }
    Delaunay dt;
    dt.insert(pts.begin(), pts.end());
    if (dt.number_of_vertices() != pts.size())
        throw std::invalid_argument("voronoi: two grain images coincide (grains one box length "
                                    "apart, or a grain on a wall)");

    auto original = [&](Delaunay::Vertex_handle v) {
        if (dt.is_infinite(v))
            return false;
        const Image& im = images[v->info()];
        return !im.mirrored && im.sx == 0 && im.sy == 0;
    };
    Attempt out;
    if (dt.dimension() < 2)
        return out; // all centres on one line: the mirror images are still missing
    // A cell of an original grain on the convex hull is unbounded: more images are needed.
    {
        auto f = dt.incident_faces(dt.infinite_vertex()), done = f;
        if (f != nullptr)
            do {
                for (int k = 0; k < 3; ++k)
                    if (original(f->vertex(k)))
                        return out;
            } while (++f != done);
    }
    for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
        if (!original(f->vertex(0)) && !original(f->vertex(1)) && !original(f->vertex(2)))
            continue;
        const Point c =
            CGAL::circumcenter(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point());
        const double r = std::sqrt(CGAL::squared_distance(c, f->vertex(0)->point()));
        if (!std::isfinite(r) || !inside_axis(c.x(), r, box.Lx, box.periodic_x, mx) ||
            !inside_axis(c.y(), r, box.Ly, box.periodic_y, my))
            return out;
    }

    // cot of the angle at c in triangle (a, b, c): the dual edge is |ab|/2 (cot c + cot d).
    auto cot = [](const Point& a, const Point& b, const Point& c) {
        const double ux = a.x() - c.x(), uy = a.y() - c.y();
        const double vx = b.x() - c.x(), vy = b.y() - c.y();
        return (ux * vx + uy * vy) / std::abs(ux * vy - uy * vx);
    };
    for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
        const auto f = e->first;
        const int k = e->second;
        auto va = f->vertex(Delaunay::cw(k)), vb = f->vertex(Delaunay::ccw(k));
        if (!original(va))
            std::swap(va, vb);
        if (!original(va))
            continue;
        const Image& ib = images[vb->info()];
        if (ib.mirrored)
            continue; // a wall edge (own mirror) or a zero-length edge to another's mirror
        const auto vc = f->vertex(k), vd = dt.mirror_vertex(f, k);
        const Point &a = va->point(), &b = vb->point();
        const double ab = std::sqrt(CGAL::squared_distance(a, b));
        const double len = 0.5 * ab * (cot(a, b, vc->point()) + cot(a, b, vd->point()));
        if (!(len > min_length))
            continue;
        std::size_t i = images[va->info()].grain, j = ib.grain;
        int sx = ib.sx, sy = ib.sy;
        if (i == j)
            continue; // the cell borders its own image (a dilute row): no neighbour pair
        if (j < i) {
            std::swap(i, j);
            sx = -sx;
            sy = -sy;
        }
        out.edges.emplace_back(i, j, sx, sy);
    }
    out.ok = true;
    return out;
}

} // namespace

VoronoiGraph voronoi_neighbours(std::span<const double> xs, std::span<const double> ys,
                                const Box& box, const VoronoiOptions& opt) {
    const std::size_t n = xs.size();
    if (n == 0)
        throw std::invalid_argument("voronoi: no grains");
    if (ys.size() != n)
        throw std::invalid_argument("voronoi: " + std::to_string(n) + " x coordinates but " +
                                    std::to_string(ys.size()) + " y coordinates");
    if (n > 0x3fffffffu)
        throw std::invalid_argument("voronoi: more than 2^30 grains");
    if (!(std::isfinite(box.Lx) && box.Lx > 0 && std::isfinite(box.Ly) && box.Ly > 0))
        throw std::invalid_argument("voronoi: box lengths must be finite and positive");
    if (!(std::isfinite(opt.sigma) && opt.sigma > 0) || !std::isfinite(opt.tolerance))
        throw std::invalid_argument("voronoi: sigma must be finite and positive, tolerance finite");
    std::vector<double> x(n), y(n);
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(xs[i]) || !std::isfinite(ys[i]))
            throw std::invalid_argument("voronoi: grain " + std::to_string(i) +
                                        " has a NaN or infinite coordinate");
        x[i] = box.periodic_x ? wrap(xs[i], box.Lx) : xs[i];
        y[i] = box.periodic_y ? wrap(ys[i], box.Ly) : ys[i];
        if ((!box.periodic_x && !(x[i] > 0 && x[i] < box.Lx)) ||
            (!box.periodic_y && !(y[i] > 0 && y[i] < box.Ly)))
            throw std::invalid_argument("voronoi: grain " + std::to_string(i) +
                                        " lies on or outside a wall");
    }
    {
        std::vector<std::size_t> order(n);
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
            return std::tie(x[a], y[a], a) < std::tie(x[b], y[b], b);
        });
        for (std::size_t k = 1; k < n; ++k)
            if (x[order[k]] == x[order[k - 1]] && y[order[k]] == y[order[k - 1]])
                throw std::invalid_argument("voronoi: grains " + std::to_string(order[k - 1]) +
                                            " and " + std::to_string(order[k]) +
                                            " are at the same point");
    }

    // Start with images within a few mean spacings of the box and widen until they bound every
    // cell. Across a wall one mirror image does (m = L); a periodic direction widens on, several
    // box lengths for a dilute or collinear set, up to kMaxImages images in all.
    const double spacing = std::sqrt(box.Lx * box.Ly / static_cast<double>(n));
    double mx = std::min(box.Lx, 3.0 * spacing), my = std::min(box.Ly, 3.0 * spacing);
    const double min_length = opt.tolerance * opt.sigma;
    constexpr double kMaxImages = 1 << 22;
    Attempt a;
    for (;;) {
        a = triangulate(x, y, box, mx, my, min_length);
        if (a.ok)
            break;
        const double nmx = box.periodic_x ? 2.0 * mx : std::min(box.Lx, 2.0 * mx);
        const double nmy = box.periodic_y ? 2.0 * my : std::min(box.Ly, 2.0 * my);
        const double images = static_cast<double>(n) *
                              copies_per_axis(box.Lx, box.periodic_x, nmx) *
                              copies_per_axis(box.Ly, box.periodic_y, nmy);
        if ((nmx == mx && nmy == my) || images > kMaxImages)
            too_small("images up to " + std::to_string(static_cast<long>(std::ceil(mx / box.Lx))) +
                      " x " + std::to_string(static_cast<long>(std::ceil(my / box.Ly))) +
                      " box lengths away do not bound every cell, and " +
                      std::to_string(static_cast<long>(images)) +
                      " images are above the limit of " +
                      std::to_string(static_cast<long>(kMaxImages)));
        mx = nmx;
        my = nmy;
    }

    // Each edge was seen from both ends: keep one. A pair left twice shares two edges through
    // different images (a narrow periodic box, or a dilute one): one neighbour pair all the same.
    std::sort(a.edges.begin(), a.edges.end());
    a.edges.erase(std::unique(a.edges.begin(), a.edges.end()), a.edges.end());
    VoronoiGraph g;
    g.neighbours.assign(n, 0);
    for (const auto& [i, j, sx, sy] : a.edges) {
        if (!g.edges.empty() && g.edges.back() == std::pair{i, j})
            continue;
        g.edges.emplace_back(i, j);
        ++g.neighbours[i];
        ++g.neighbours[j];
    }
    return g;
}

VoronoiNkk voronoi_nkk(std::span<const double> x, std::span<const double> y, const Box& box,
                       const std::vector<bool>& knobbed, const VoronoiOptions& opt) {
    return knobbed_pairs(voronoi_neighbours(x, y, box, opt), knobbed);
}

VoronoiNkk knobbed_pairs(VoronoiGraph g, const std::vector<bool>& knobbed) {
    if (knobbed.size() != g.neighbours.size())
        throw std::invalid_argument("voronoi: " + std::to_string(knobbed.size()) +
                                    " knobbed flags for " + std::to_string(g.neighbours.size()) +
                                    " grains");
    VoronoiNkk r;
    r.n_edges = g.n_edges();
    for (const auto& e : g.edges)
        if (knobbed[e.first] && knobbed[e.second])
            r.kk_edges.push_back(e);
    r.n_kk = r.kk_edges.size();
    r.neighbours = std::move(g.neighbours);
    return r;
}

VoronoiNkk voronoi_nkk(const Snapshot& s, const std::vector<bool>& knobbed,
                       const VoronoiOptions& opt) {
    std::vector<double> x(s.size()), y(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        x[i] = s.px(i);
        y[i] = s.py(i);
    }
    return voronoi_nkk(x, y, s.box, knobbed, opt);
}

} // namespace grains
