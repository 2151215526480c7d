// Configuration files: written and read back bit for bit (from text, from a State of knobbed
// bodies, from a plain State), and malformed files refused with the file and line named.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "body_state.hpp"
#include "helpers.hpp"
#include "io/configuration_file.hpp"
#include "io/output.hpp"
#include "model/lattice.hpp"

using grains::test::same_bits;

using namespace grains;
namespace fs = std::filesystem;

namespace {

double u01(std::mt19937_64& g) {
    return static_cast<double>(g() >> 11) * 0x1p-53;
}

fs::path scratch(const std::string& name) {
    const fs::path d =
        fs::temp_directory_path() / ("grains_conf_" + std::to_string(getpid()) + "_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// Random grains with awkward doubles (no short decimal form) in a box of either kind.
Configuration random_configuration(std::mt19937_64& g, bool walls) {
    Configuration c;
    c.box = Box{6.1 + u01(g), 4.7 + u01(g), true, !walls};
    c.knob_offset = 0.5 + 0.1 * u01(g);
    const int n = 40;
    for (int i = 0; i < n; ++i) {
        ConfiguredGrain k;
        k.x = c.box.Lx * (0.001 + 0.998 * u01(g));
        k.y = c.box.Ly * (0.001 + 0.998 * u01(g));
        k.diameter = 0.8 + 0.4 * u01(g);
        k.mass = std::pow(10.0, -300.0 * u01(g)); // down to denormal-adjacent magnitudes
        k.knobs = std::vector<int>{0, 3, 6}[i % 3];
        k.theta = k.knobs ? 2.0 * M_PI * u01(g) - M_PI : 0.0;
        k.species = std::string(1, k.knobs ? 'K' : 'S'); // GCC 12 -Wrestrict misfires on = "K"
        c.grains.push_back(k);
    }
    return c;
}

void expect_same(const Configuration& a, const Configuration& b) {
    ASSERT_EQ(a.size(), b.size());
    EXPECT_TRUE(same_bits(a.box.Lx, b.box.Lx));
    EXPECT_TRUE(same_bits(a.box.Ly, b.box.Ly));
    EXPECT_EQ(a.box.periodic_x, b.box.periodic_x);
    EXPECT_EQ(a.box.periodic_y, b.box.periodic_y);
    EXPECT_TRUE(same_bits(a.knob_offset, b.knob_offset));
    for (std::size_t i = 0; i < a.size(); ++i) {
        const ConfiguredGrain &p = a.grains[i], &q = b.grains[i];
        EXPECT_EQ(p.species, q.species) << i;
        EXPECT_TRUE(same_bits(p.x, q.x)) << i;
        EXPECT_TRUE(same_bits(p.y, q.y)) << i;
        EXPECT_TRUE(same_bits(p.diameter, q.diameter)) << i;
        EXPECT_TRUE(same_bits(p.mass, q.mass)) << i;
        EXPECT_TRUE(same_bits(p.theta, q.theta)) << i;
        EXPECT_EQ(p.knobs, q.knobs) << i;
    }
}

} // namespace

TEST(ConfigurationFile, TextRoundTripIsBitExact) {
    std::mt19937_64 g(7);
    for (const bool walls : {true, false}) {
        const Configuration c = random_configuration(g, walls);
        const std::string text = format_configuration(c);
        const Configuration back = parse_configuration(text, "mem");
        expect_same(c, back);
        EXPECT_EQ(format_configuration(back), text);
    }
}

TEST(ConfigurationFile, KnobbedStateRoundTripRebuildsTheSameSites) {
    // Bodies with 0, 3 and 6 knobs between walls: written, read, rebuilt with make_body_state;
    // every site (cores and knobs), mass and orientation is the same double as before.
    std::mt19937_64 g(11);
    const Box box{6.0, 5.2, true, false};
    std::vector<BodySpec> bodies;
    for (int i = 0; i < 24; ++i) {
        BodySpec b;
        b.x = box.Lx * u01(g);
        b.y = 0.6 + (box.Ly - 1.2) * u01(g);
        b.mass = 0.01 * (1.0 + 9.0 * (i % 2));
        b.geometry = KnobGeometry{std::vector<int>{0, 3, 6}[i % 3], 1.0, 0.5};
        b.theta = b.geometry.n_knobs ? 2.0 * M_PI * u01(g) : 0.0;
        bodies.push_back(b);
    }
    const State st = make_body_state(box, 1.0, bodies);
    const fs::path d = scratch("state");
    const std::string path = (d / "c.xyz").string();
    write_configuration(path, st, 0.05);
    const Configuration c = read_configuration(path);
    ASSERT_EQ(c.size(), bodies.size());
    const State again = make_body_state(c.box, 1.0, bodies_of(c));
    ASSERT_EQ(again.size(), st.size());
    for (std::size_t i = 0; i < st.size(); ++i) {
        EXPECT_TRUE(same_bits(st.xr[i] + st.ux[i], again.xr[i] + again.ux[i])) << i;
        EXPECT_TRUE(same_bits(st.yr[i] + st.uy[i], again.yr[i] + again.uy[i])) << i;
        EXPECT_TRUE(same_bits(st.diameter[i], again.diameter[i])) << i;
        EXPECT_TRUE(same_bits(st.inv_mass[i], again.inv_mass[i])) << i;
    }
    ASSERT_EQ(again.bodies.size(), st.bodies.size());
    for (std::size_t b = 0; b < st.bodies.size(); ++b)
        EXPECT_TRUE(same_bits(st.bodies.theta[b], again.bodies.theta[b])) << b;
    for (std::size_t i = 0; i < c.size(); ++i) {
        EXPECT_EQ(c.grains[i].knobs, bodies[i].geometry.n_knobs);
        EXPECT_EQ(c.grains[i].species, bodies[i].geometry.n_knobs ? "K"
                                       : bodies[i].mass > 0.05    ? "L"
                                                                  : "S");
    }
    EXPECT_EQ(format_configuration(configuration_of(again, 0.05)), format_configuration(c));
    fs::remove_all(d);
}

TEST(ConfigurationFile, PlainStateKeepsCurrentPositionsAndMasses) {
    const Snapshot s = test::device_lattice(0.01, 10.0);
    State st = State::from_snapshot(s);
    st.ux[3] = 1e-13; // a displacement below the reference's last digit is kept in the sum
    const Configuration c = configuration_of(st, 0.05);
    ASSERT_EQ(c.size(), s.size());
    int heavy = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
        EXPECT_TRUE(same_bits(c.grains[i].x, s.x[i] + st.ux[i])) << i;
        EXPECT_TRUE(same_bits(c.grains[i].mass, 1.0 / (1.0 / s.mass[i]))) << i;
        EXPECT_EQ(c.grains[i].knobs, 0);
        heavy += c.grains[i].species == "L";
    }
    EXPECT_EQ(heavy, 21);
    EXPECT_FALSE(c.box.periodic_y);
    expect_same(c, parse_configuration(format_configuration(c), "mem"));
}

TEST(ConfigurationFile, RefusesMixedKnobOffsets) {
    std::vector<BodySpec> b(2);
    b[0].x = 1.0;
    b[1].x = 3.0;
    b[0].y = b[1].y = 2.0;
    b[0].geometry = KnobGeometry{3, 1.0, 0.5};
    b[1].geometry = KnobGeometry{3, 1.0, 0.4};
    const State st = make_body_state(Box{6.0, 4.0, true, false}, 1.0, b);
    EXPECT_THROW(configuration_of(st, 1.0), std::invalid_argument);
}

TEST(ConfigurationFile, RefusesMalformedFilesNamingTheLine) {
    const std::string head = "Lattice=\"6 0 0 0 4 0 0 0 1\" Properties=species:S:1:pos:R:3:"
                             "diameter:R:1:radius:R:1:mass:R:1:theta:R:1:knobs:I:1 pbc=\"T F F\" "
                             "walls=\"y\" knob_offset=0.5\n";
    const std::string ok = "S 1 1 0 1 0.5 0.01 0 0\n";
    struct Case {
        std::string text, want;
    };
    const std::vector<Case> cases = {
        {"", "f.xyz:1: empty"},
        {"two\n" + head + ok, "f.xyz:1: the number of grains is not an integer"},
        {"0\n" + head, "f.xyz:1: the number of grains must be >= 1"},
        {"1\n", "f.xyz:2: missing header"},
        {"1\nLattice=\"6 0 0 0 4 0 0 0 1\"\n" + ok, "f.xyz:2: header has no Properties="},
        {"1\n" + head.substr(0, head.find(" walls")) + "\n" + ok, "f.xyz:2: header has no walls="},
        {"1\nLattice=\"6 1 0 0 4 0 0 0 1\"" + head.substr(head.find(" Prop")) + ok,
         "f.xyz:2: Lattice must be a rectangle"},
        {"1\nLattice=\"-6 0 0 0 4 0 0 0 1\"" + head.substr(head.find(" Prop")) + ok,
         "f.xyz:2: Lattice lengths must be > 0"},
        {"1\n" + std::string(head).replace(head.find("walls=\"y\""), 9, "walls=\"none\"") + ok,
         "f.xyz:2: walls=\"none\" disagrees with pbc"},
        {"1\n" + std::string(head).replace(head.find("0.5\n"), 3, "nan") + ok,
         "f.xyz:2: knob_offset must be finite"},
        {"1\n" + head + "S 1 1 0 1 0.5 0.01 0\n", "f.xyz:3: expected 9 fields"},
        {"1\n" + head + "S 1 abc 0 1 0.5 0.01 0 0\n", "f.xyz:3: y is not a number: 'abc'"},
        {"1\n" + head + "S nan 1 0 1 0.5 0.01 0 0\n", "f.xyz:3: x must be finite"},
        {"1\n" + head + "S 1 1 0 -1 -0.5 0.01 0 0\n", "f.xyz:3: diameter must be > 0"},
        {"1\n" + head + "S 1 1 0 1 0.6 0.01 0 0\n", "f.xyz:3: radius must be half the diameter"},
        {"1\n" + head + "S 1 1 0 1 0.5 0 0 0\n", "f.xyz:3: mass must be > 0"},
        {"1\n" + head + "S 1 1 0 1 0.5 0.01 0 4\n", "f.xyz:3: knobs must be 0, 3 or 6"},
        {"1\n" + head + "S 1 4.5 0 1 0.5 0.01 0 0\n", "f.xyz:3: y = 4.5 lies outside the walls"},
        {"1\n" + head + "S 1 1 0.2 1 0.5 0.01 0 0\n", "f.xyz:3: z must be 0"},
        {"2\n" + head + ok, "f.xyz:4: the count says 2 grains, the file has 1"},
        {"1\n" + head + ok + ok, "f.xyz:4: more rows than the count of 1"},
    };
    for (const Case& c : cases) {
        try {
            parse_configuration(c.text, "f.xyz");
            ADD_FAILURE() << "accepted: " << c.text;
        } catch (const ConfigurationError& e) {
            EXPECT_NE(std::string(e.what()).find(c.want), std::string::npos)
                << "got: " << e.what() << "\nwant: " << c.want;
        }
    }
    // A periodic direction takes a coordinate up to one box length outside (wrapped when used),
    // not one so far out that the wrap would lose its digits.
    EXPECT_NO_THROW(parse_configuration("1\n" + head + "S -5 1 0 1 0.5 0.01 0 0\n", "f.xyz"));
    EXPECT_THROW(parse_configuration("1\n" + head + "S 1e300 1 0 1 0.5 0.01 0 0\n", "f.xyz"),
                 ConfigurationError);
    EXPECT_THROW(read_configuration("/nonexistent/grains/c.xyz"), ConfigurationError);
}

TEST(ConfigurationFile, WriteIsAllOrNothing) {
    const fs::path d = scratch("atomic");
    const std::string path = (d / "c.xyz").string();
    std::mt19937_64 g(3);
    const Configuration c = random_configuration(g, true);
    write_configuration(path, c);
    const std::string before = format_configuration(c);
    // Into a folder that does not exist: refused, nothing appears.
    EXPECT_THROW(write_configuration((d / "missing" / "c.xyz").string(), c), OutputError);
    EXPECT_FALSE(fs::exists(d / "missing"));
    std::ifstream in(path);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text, before);
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(d))
        ++files;
    EXPECT_EQ(files, 1u) << "no temporary left behind";
    fs::remove_all(d);
}
