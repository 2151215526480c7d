// Voronoi neighbours and N_kk against lattices with known counts and against an O(N^2)
// half-plane-intersection reference built without CGAL.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

#include "helpers.hpp"
#include "model/lattice.hpp"
#include "voronoi_nkk.hpp"

using namespace grains;

namespace {

using Pairs = std::vector<std::pair<std::size_t, std::size_t>>;

// Uniform in [0, 1) from raw 64-bit output: the same on every standard library.
double u01(std::mt19937_64& g) {
    return static_cast<double>(g() >> 11) * 0x1p-53;
}

struct Vertex {
    double x, y;
    long label; // the generator of the edge leaving this vertex; -1: a wall or the start box
};

// The cell of point i as the intersection of the half-planes closer to it than to each image
// (sx, sy shifts in box lengths), by Sutherland-Hodgman clipping of a start rectangle. Returns
// the labelled generators of the edges longer than min_len.
std::vector<long> cell_generators(double xi, double yi, std::vector<Vertex> poly,
                                  const std::vector<std::tuple<double, double, long>>& gens,
                                  double min_len) {
    for (const auto& [gx, gy, label] : gens) {
        const double nx = gx - xi, ny = gy - yi;
        const double c = 0.5 * (nx * (gx + xi) + ny * (gy + yi)); // q . n <= c: closer to i
        auto side = [&](const Vertex& v) { return nx * v.x + ny * v.y - c; };
        std::vector<Vertex> out;
        for (std::size_t k = 0; k < poly.size(); ++k) {
            const Vertex& s = poly[k];
            const Vertex& e = poly[(k + 1) % poly.size()];
            const double ds = side(s), de = side(e);
            auto cut = [&](long lab) {
                const double t = ds / (ds - de);
                return Vertex{s.x + t * (e.x - s.x), s.y + t * (e.y - s.y), lab};
            };
            if (ds <= 0 && de <= 0) {
                out.push_back(s);
            } else if (ds <= 0) {
                out.push_back(s);
                out.push_back(cut(label));
            } else if (de <= 0) {
                out.push_back(cut(s.label));
            }
        }
        poly = std::move(out);
    }
    std::vector<long> labels;
    for (std::size_t k = 0; k < poly.size(); ++k) {
        const Vertex& s = poly[k];
        const Vertex& e = poly[(k + 1) % poly.size()];
        if (std::hypot(e.x - s.x, e.y - s.y) > min_len)
            labels.push_back(s.label);
    }
    return labels;
}

// Reference neighbour pairs: periodic images with shifts -layers .. layers (default 1); walls
// clip the start rectangle directly (the definition, no mirror images). A cell's edge with its
// own image is no pair. Fails the test if a pair is seen through two different images, unless
// `multi` allows it (the pair is then listed once).
Pairs brute_force_pairs(const std::vector<double>& x, const std::vector<double>& y, const Box& box,
                        bool multi = false, int layers = 1) {
    const long n = static_cast<long>(x.size());
    const int w = 2 * layers + 1;
    auto code = [&](long j, int sx, int sy) { return (j * w + (sx + layers)) * w + (sy + layers); };
    std::set<std::tuple<std::size_t, std::size_t, int, int>> edges;
    for (long i = 0; i < n; ++i) {
        std::vector<std::tuple<double, double, long>> gens;
        for (long j = 0; j < n; ++j)
            for (int sx = -layers; sx <= layers; ++sx)
                for (int sy = -layers; sy <= layers; ++sy) {
                    if ((sx != 0 && !box.periodic_x) || (sy != 0 && !box.periodic_y))
                        continue;
                    if (j == i && sx == 0 && sy == 0)
                        continue;
                    gens.emplace_back(x[j] + sx * box.Lx, y[j] + sy * box.Ly, code(j, sx, sy));
                }
        const double x0 = box.periodic_x ? x[i] - layers * box.Lx : 0.0;
        const double x1 = box.periodic_x ? x[i] + layers * box.Lx : box.Lx;
        const double y0 = box.periodic_y ? y[i] - layers * box.Ly : 0.0;
        const double y1 = box.periodic_y ? y[i] + layers * box.Ly : box.Ly;
        std::vector<Vertex> rect{{x0, y0, -1}, {x1, y0, -1}, {x1, y1, -1}, {x0, y1, -1}};
        for (long label : cell_generators(x[i], y[i], rect, gens, 1e-9)) {
            if (label < 0)
                continue;
            const long j = label / (w * w);
            int sx = static_cast<int>((label / w) % w) - layers;
            int sy = static_cast<int>(label % w) - layers;
            if (j == i)
                continue; // the cell borders its own image: no pair
            long a = i, b = j;
            if (b < a) {
                std::swap(a, b);
                sx = -sx;
                sy = -sy;
            }
            edges.emplace(a, b, sx, sy);
        }
    }
    Pairs p;
    for (const auto& [a, b, sx, sy] : edges)
        p.emplace_back(a, b);
    if (multi)
        p.erase(std::unique(p.begin(), p.end()), p.end());
    EXPECT_TRUE(std::adjacent_find(p.begin(), p.end()) == p.end())
        << "the reference saw a pair through two images";
    return p;
}

struct Points {
    std::vector<double> x, y;
    Box box;
};

Points random_points(int n, double Lx, double Ly, bool px, bool py, std::uint64_t seed) {
    std::mt19937_64 g(seed);
    Points p;
    p.box = Box{Lx, Ly, px, py};
    for (int i = 0; i < n; ++i) {
        p.x.push_back(Lx * (px ? u01(g) : 0.001 + 0.998 * u01(g)));
        p.y.push_back(Ly * (py ? u01(g) : 0.001 + 0.998 * u01(g)));
    }
    return p;
}

Points square_lattice(int n, double a, double jitter = 0.0, std::uint64_t seed = 1) {
    std::mt19937_64 g(seed);
    Points p;
    p.box = Box{n * a, n * a, true, true};
    for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) {
            p.x.push_back((c + 0.5) * a + jitter * (u01(g) - 0.5));
            p.y.push_back((r + 0.5) * a + jitter * (u01(g) - 0.5));
        }
    return p;
}

std::vector<bool> all(std::size_t n, bool v) {
    return std::vector<bool>(n, v);
}

} // namespace

TEST(VoronoiNkk, HexagonalLatticeHasSixNeighboursAndThreeNEdges) {
    for (const LatticeSpec l : {LatticeSpec{8, 6, 1.0, false}, LatticeSpec{12, 10, 0.7, false}}) {
        const Snapshot s = hexagonal_lattice(l);
        const VoronoiGraph g = voronoi_neighbours(s.x, s.y, s.box, {l.sigma});
        EXPECT_EQ(g.n_edges(), 3 * s.size());
        for (int k : g.neighbours)
            EXPECT_EQ(k, 6);
    }
}

TEST(VoronoiNkk, DeviceLightSublatticeHasNoKnobbedContacts) {
    // The 21 + 9 device (pattern d): the 9 light grains are the ones the knobbed grains become,
    // every one surrounded by heavy grains, so N_kk = 0; the 21 heavy grains touch each other.
    const Snapshot s = test::device_lattice(0.01, 10.0);
    std::vector<bool> light(s.size()), heavy(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        light[i] = s.mass[i] < 0.05;
        heavy[i] = !light[i];
    }
    ASSERT_EQ(std::count(light.begin(), light.end(), true), 9);
    const VoronoiNkk rl = voronoi_nkk(s, light);
    EXPECT_EQ(rl.n_kk, 0u);
    // 6 x 5 between walls: 6 edges in each of 5 rows, 12 between each of 4 row pairs; the
    // light grains have 4 neighbours in the wall rows 0 and 4 and 6 in row 2.
    EXPECT_EQ(rl.n_edges, 78u);
    for (std::size_t i = 0; i < s.size(); ++i) {
        const std::size_t row = i / 6;
        EXPECT_EQ(rl.neighbours[i], row == 0 || row == 4 ? 4 : 6) << "grain " << i;
    }
    EXPECT_EQ(voronoi_nkk(s, heavy).n_kk, 78u - (3 * 4 + 3 * 6 + 3 * 4));
}

TEST(VoronoiNkk, HandCountedRowPlusOneGrain) {
    // Periodic 6 x 4 hexagonal lattice; knobbed: all of row 0 (6 edges around the ring) and the
    // grain at row 1, column 2, which sits over row-0 columns 2 and 3 (2 more).
    const LatticeSpec l{6, 4, 1.0, false};
    const Snapshot s = hexagonal_lattice(l);
    std::vector<bool> k(s.size(), false);
    for (int c = 0; c < 6; ++c)
        k[lattice_index(l, 0, c)] = true;
    k[lattice_index(l, 1, 2)] = true;
    const VoronoiNkk r = voronoi_nkk(s, k);
    EXPECT_EQ(r.n_kk, 8u);
    const Pairs want{{0, 1}, {0, 5}, {1, 2}, {2, 3}, {2, 8}, {3, 4}, {3, 8}, {4, 5}};
    EXPECT_EQ(r.kk_edges, want);
    EXPECT_EQ(voronoi_nkk(s, all(s.size(), true)).n_kk, 3 * s.size());
    EXPECT_EQ(voronoi_nkk(s, all(s.size(), false)).n_kk, 0u);
}

TEST(VoronoiNkk, RandomPeriodicPointsMatchBruteForce) {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        // Square and elongated cells: no square domain is needed.
        const Points p = seed % 2 ? random_points(50, 7.0, 7.0, true, true, seed)
                                  : random_points(50, 11.0, 4.5, true, true, seed);
        const VoronoiGraph g = voronoi_neighbours(p.x, p.y, p.box);
        EXPECT_EQ(g.edges, brute_force_pairs(p.x, p.y, p.box)) << "seed " << seed;
        EXPECT_EQ(g.n_edges(), 3 * p.x.size()) << "a periodic triangulation has 3N edges";
    }
}

TEST(VoronoiNkk, RandomPointsBetweenWallsMatchBruteForce) {
    for (std::uint64_t seed = 11; seed <= 15; ++seed) {
        const Points p = random_points(50, 8.0, 6.0, true, false, seed);
        const VoronoiGraph g = voronoi_neighbours(p.x, p.y, p.box);
        EXPECT_EQ(g.edges, brute_force_pairs(p.x, p.y, p.box)) << "seed " << seed;
    }
    // Walls on all four sides (a box not periodic in x).
    for (std::uint64_t seed = 21; seed <= 23; ++seed) {
        const Points p = random_points(50, 7.0, 7.0, false, false, seed);
        const VoronoiGraph g = voronoi_neighbours(p.x, p.y, p.box);
        EXPECT_EQ(g.edges, brute_force_pairs(p.x, p.y, p.box)) << "seed " << seed;
    }
}

TEST(VoronoiNkk, WallsBoundCellsOfALatticeBetweenWalls) {
    const LatticeSpec l{8, 7, 1.0, true};
    const Snapshot s = hexagonal_lattice(l);
    const VoronoiGraph g = voronoi_neighbours(s.x, s.y, s.box);
    EXPECT_EQ(g.edges, brute_force_pairs(s.x, s.y, s.box));
    for (std::size_t i = 0; i < s.size(); ++i) {
        const int row = static_cast<int>(i) / l.nx;
        EXPECT_EQ(g.neighbours[i], row == 0 || row == l.ny - 1 ? 4 : 6) << "grain " << i;
    }
    // A sparse gas between walls: cells reach the walls and far across the box.
    const Points p = random_points(12, 9.0, 5.0, true, false, 77);
    EXPECT_EQ(voronoi_neighbours(p.x, p.y, p.box).edges, brute_force_pairs(p.x, p.y, p.box));
}

TEST(VoronoiNkk, ClusterBesideAnEmptyRegionMatchesBruteForce) {
    // Big cells beside small ones: the first images (a few mean spacings deep) do not bound
    // the big cells, so the construction widens them.
    for (std::uint64_t seed = 31; seed <= 33; ++seed) {
        std::mt19937_64 g(seed);
        Points p;
        p.box = Box{20.0, 20.0, true, true};
        for (int i = 0; i < 240; ++i) {
            p.x.push_back(3.0 * u01(g));
            p.y.push_back(20.0 * u01(g));
        }
        for (int i = 0; i < 20; ++i) {
            p.x.push_back(3.0 + 17.0 * u01(g));
            p.y.push_back(20.0 * u01(g));
        }
        EXPECT_EQ(voronoi_neighbours(p.x, p.y, p.box).edges, brute_force_pairs(p.x, p.y, p.box))
            << "seed " << seed;
    }
}

TEST(VoronoiNkk, CoCircularSquareLatticeCountsFourNeighboursThroughTheTolerance) {
    // Four co-circular centres per square: the Delaunay diagonal has a zero-length dual edge.
    for (double a : {1.0, 0.1}) {
        const Points p = square_lattice(6, a);
        const VoronoiGraph g = voronoi_neighbours(p.x, p.y, p.box, {a});
        EXPECT_EQ(g.n_edges(), 2 * p.x.size());
        for (int k : g.neighbours)
            EXPECT_EQ(k, 4);
        // A negative tolerance counts every Delaunay edge, diagonals included.
        EXPECT_EQ(voronoi_neighbours(p.x, p.y, p.box, {a, -1.0}).n_edges(), 3 * p.x.size());
    }
    // Jitter below the tolerance (1e-9 sigma) leaves edges of ~1e-13: not counted; jitter well
    // above it makes real short edges, which are.
    const Points below = square_lattice(6, 1.0, 1e-13);
    EXPECT_EQ(voronoi_neighbours(below.x, below.y, below.box).n_edges(), 72u);
    const Points above = square_lattice(6, 1.0, 1e-6);
    const VoronoiGraph ga = voronoi_neighbours(above.x, above.y, above.box);
    EXPECT_EQ(ga.n_edges(), 108u);
    EXPECT_EQ(ga.edges, brute_force_pairs(above.x, above.y, above.box));
}

TEST(VoronoiNkk, RefusesBadInput) {
    const Box box{5.0, 5.0, true, true};
    const double nan = std::numeric_limits<double>::quiet_NaN();
    auto refuses = [](auto&& f, const char* what) {
        try {
            f();
            ADD_FAILURE() << "accepted: " << what;
        } catch (const std::invalid_argument& e) {
            EXPECT_FALSE(std::string(e.what()).empty());
        }
    };
    std::vector<double> none;
    refuses([&] { voronoi_neighbours(none, none, box); }, "no grains");
    refuses(
        [&] {
            voronoi_neighbours(std::vector<double>{1, nan, 3}, std::vector<double>{1, 2, 3}, box);
        },
        "NaN");
    refuses(
        [&] {
            voronoi_neighbours(std::vector<double>{1, 2, 3, 1}, std::vector<double>{1, 2, 3, 1},
                               box);
        },
        "duplicate");
    refuses(
        [&] {
            // Equal after wrapping: x = 1 and x = 6 in a box of length 5.
            voronoi_neighbours(std::vector<double>{1, 2, 3, 6}, std::vector<double>{1, 2, 3, 1},
                               box);
        },
        "duplicate across the boundary");
    refuses(
        [&] {
            voronoi_neighbours(std::vector<double>{1, 2, 3}, std::vector<double>{1, 0, 3},
                               Box{5.0, 5.0, true, false});
        },
        "grain on a wall");
    const Snapshot s = hexagonal_lattice(LatticeSpec{6, 4, 1.0, false});
    refuses([&] { voronoi_nkk(s, std::vector<bool>(3, true)); }, "flag count");
}

// Two grains per row of a periodic hexagonal lattice: neighbours in a row share two cell edges
// (one direct, one through the image); the pair is one neighbour pair, as the reference says.
TEST(VoronoiNkk, PairSharingTwoEdgesThroughImagesCountsOnce) {
    const Snapshot narrow = hexagonal_lattice(LatticeSpec{2, 4, 1.0, false});
    const VoronoiGraph g = voronoi_neighbours(narrow.x, narrow.y, narrow.box);
    const Pairs ref = brute_force_pairs(narrow.x, narrow.y, narrow.box, true);
    EXPECT_EQ(g.edges, ref);
    // Each grain: its row partner and the four grains of the rows above and below, once each.
    for (int k : g.neighbours)
        EXPECT_EQ(k, 5);
}

TEST(VoronoiNkk, WrapsPeriodicCoordinatesAndIgnoresGrainOrder) {
    const LatticeSpec l{6, 4, 1.0, false};
    const Snapshot s = hexagonal_lattice(l);
    std::vector<double> x = s.x, y = s.y;
    for (std::size_t i = 0; i < x.size(); ++i) {
        x[i] += (i % 3 == 0 ? 1.0 : -2.0) * s.box.Lx;
        y[i] -= (i % 2 == 0 ? 3.0 : 0.0) * s.box.Ly;
    }
    EXPECT_EQ(voronoi_neighbours(x, y, s.box).edges, voronoi_neighbours(s.x, s.y, s.box).edges);
}

// Sparse and collinear periodic sets: cells that border their
// own images, or that only images several box lengths away bound. They were refused as "box too
// small for the image construction"; they are counted, as the reference counts them.
TEST(VoronoiNkk, DiluteRowInAHugePeriodicBoxMatchesBruteForce) {
    const Box box{1000.0, 1000.0, true, true};
    const std::vector<double> x{10.0, 11.0, 12.0, 13.0}, y(4, 500.0);
    const VoronoiGraph g = voronoi_neighbours(x, y, box);
    const Pairs want{{0, 1}, {0, 3}, {1, 2}, {2, 3}}; // a ring: 3 and 0 across the wrap
    EXPECT_EQ(g.edges, want);
    EXPECT_EQ(g.edges, brute_force_pairs(x, y, box));
    for (int k : g.neighbours)
        EXPECT_EQ(k, 2);
    // A row of a periodic lattice left alone in a tall box, as a crystallisation box that opens
    // leaves it; and the same between walls (periodic in x only).
    for (const Box b : {Box{8.0, 400.0, true, true}, Box{8.0, 400.0, true, false}}) {
        std::vector<double> rx, ry;
        for (int c = 0; c < 8; ++c) {
            rx.push_back(c + 0.5);
            ry.push_back(200.0 + 1e-3 * (c % 3));
        }
        const VoronoiGraph gr = voronoi_neighbours(rx, ry, b);
        EXPECT_EQ(gr.n_edges(), 8u) << "the row's ring, periodic y " << b.periodic_y;
        EXPECT_EQ(gr.edges, brute_force_pairs(rx, ry, b, true)); // direct and through y images
    }
    // A dilute random gas in a periodic box: a few grains, cells far larger than the spacing.
    for (std::uint64_t seed = 41; seed <= 46; ++seed) {
        const Points p = random_points(3 + static_cast<int>(seed % 4), 500.0,
                                       seed % 2 ? 500.0 : 60.0, true, true, seed);
        EXPECT_EQ(voronoi_neighbours(p.x, p.y, p.box).edges,
                  brute_force_pairs(p.x, p.y, p.box, true, 2))
            << "seed " << seed;
    }
}

TEST(VoronoiNkk, OneAndTwoGrainsAreCounted) {
    for (const Box b : {Box{5.0, 5.0, true, true}, Box{5.0, 5.0, true, false},
                        Box{5.0, 5.0, false, false}, Box{1.0, 1000.0, true, true}}) {
        const VoronoiGraph one =
            voronoi_neighbours(std::vector<double>{0.5}, std::vector<double>{1.0}, b);
        EXPECT_EQ(one.n_edges(), 0u);
        EXPECT_EQ(one.neighbours, std::vector<int>{0});
        const std::vector<double> x{0.5, 0.5}, y{1.0, b.Ly * 0.6};
        const VoronoiGraph two = voronoi_neighbours(x, y, b);
        EXPECT_EQ(two.edges, (Pairs{{0, 1}})) << b.Lx << " x " << b.Ly;
    }
    const std::vector<double> x{1.0, 3.5}, y{2.0, 2.5};
    const Box b{5.0, 5.0, true, true};
    EXPECT_EQ(voronoi_neighbours(x, y, b).edges, brute_force_pairs(x, y, b, true));
}

TEST(VoronoiNkk, CollinearGrainsInAHugeBoxMatchBruteForce) {
    std::mt19937_64 g(7);
    const Box box{1e4, 1e4, true, true};
    for (int line = 0; line < 3; ++line) {
        std::vector<double> x, y;
        for (int i = 0; i < 9; ++i) {
            const double t = 1e4 * u01(g);
            x.push_back(line == 1 ? 5000.0 : t); // 0: a row, 1: a column, 2: a diagonal
            y.push_back(line == 0 ? 5000.0 : line == 1 ? t : t * 0.5 + 100.0);
        }
        EXPECT_EQ(voronoi_neighbours(x, y, box).edges, brute_force_pairs(x, y, box, true))
            << "line " << line;
    }
}
