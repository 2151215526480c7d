// Configuration files: written and read back bit for bit (from text, from a State of knobbed
// bodies, from a plain State), and malformed files refused with the file and line named.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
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
    // Bodies with 0, 3 and 6 knobs between walls, turned by angles in (-pi, pi]: written, read,
    // rebuilt with make_body_state; every site (cores and knobs), mass and orientation is the
    // same double as before.
    std::mt19937_64 g(11);
    const Box box{6.0, 5.2, true, false};
    std::vector<BodySpec> bodies;
    for (int i = 0; i < 24; ++i) {
        BodySpec b;
        b.x = box.Lx * u01(g);
        b.y = 0.6 + (box.Ly - 1.2) * u01(g);
        b.mass = 0.01 * (1.0 + 9.0 * (i % 2));
        b.geometry = KnobGeometry{std::vector<int>{0, 3, 6}[i % 3], 1.0, 0.5};
        b.theta = b.geometry.n_knobs ? M_PI * (1.0 - 2.0 * u01(g)) : 0.0;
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

// ASE writes a file back with its own species column first and the others after it, 8 decimals:
// the columns are found by name, the rest ignored.
TEST(ConfigurationFile, ReadsColumnsInAnyOrderWithOthersBeside) {
    const std::string head = "Lattice=\"6 0 0 0 4 0 0 0 1\" Properties=species:S:1:pos:R:3:"
                             "type:S:1:diameter:R:1:radius:R:1:masses:R:1:theta:R:1:knobs:I:1 "
                             "pbc=\"T F F\" walls=\"y\" knob_offset=0.5\n";
    const Configuration c =
        parse_configuration("1\n" + head + "X 1.5 1 0 L 1 0.5 0.1 0.25 0\n", "f.xyz");
    ASSERT_EQ(c.size(), 1u);
    EXPECT_EQ(c.grains[0].species, "L");
    EXPECT_EQ(c.grains[0].x, 1.5);
    EXPECT_EQ(c.grains[0].mass, 0.1);
    EXPECT_EQ(c.grains[0].theta, 0.25);
    // A radius written to 8 decimals of a diameter of 1/3 is half of it.
    EXPECT_NO_THROW(parse_configuration(
        "1\n" + head + "X 1.5 1 0 L 0.33333333 0.16666667 0.1 0.25 0\n", "f.xyz"));
    const std::string no_theta = "Lattice=\"6 0 0 0 4 0 0 0 1\" Properties=type:S:1:pos:R:3:"
                                 "diameter:R:1:radius:R:1:masses:R:1:knobs:I:1 pbc=\"T F F\" "
                                 "walls=\"y\" knob_offset=0.5\n";
    try {
        parse_configuration("1\n" + no_theta + "L 1 1 0 1 0.5 0.1 0\n", "f.xyz");
        ADD_FAILURE() << "a file without theta was read";
    } catch (const ConfigurationError& e) {
        EXPECT_NE(std::string(e.what()).find("f.xyz:2: Properties must hold"), std::string::npos)
            << e.what();
    }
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
        {"2\n" + head + ok, "f.xyz:4: the count says 2 rows, the file has 1"},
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
    // A periodic direction takes a coordinate outside the box and wraps it, but not one so far
    // out that the wrap would lose its digits: that is refused with the hint to wrap it.
    const Configuration out =
        parse_configuration("1\n" + head + "S -5 1 0 1 0.5 0.01 0 0\n", "f.xyz");
    EXPECT_DOUBLE_EQ(out.grains[0].x, 1.0);
    EXPECT_EQ(out.wrapped, 1u);
    try {
        parse_configuration("1\n" + head + "S 1e300 1 0 1 0.5 0.01 0 0\n", "f.xyz");
        ADD_FAILURE() << "1e300 accepted";
    } catch (const ConfigurationError& e) {
        EXPECT_NE(std::string(e.what()).find("wrap it into the box (ASE: atoms.wrap())"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_THROW(read_configuration("/nonexistent/grains/c.xyz"), ConfigurationError);
    // A file that ends inside its last line (`head -c`) is said to be cut short where that line
    // is the one refused; a whole file without its last newline reads as any other.
    const std::string whole = "1\n" + head + "S 1 1 0 1 0.5 0.01 0 0";
    EXPECT_NO_THROW(parse_configuration(whole, "f.xyz"));
    try {
        parse_configuration(whole.substr(0, whole.size() - 9), "f.xyz");
        ADD_FAILURE() << "a cut row accepted";
    } catch (const ConfigurationError& e) {
        EXPECT_NE(std::string(e.what()).find("f.xyz:3: expected 9 fields"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("was it cut short?"), std::string::npos) << e.what();
    }
    // A whole last line refused for its value is not called cut (only too few fields or a
    // number cut to no number are); a header cut inside a field is.
    try {
        parse_configuration("1\n" + head + "S 1 1 0 1 0.5 -0.01 0 0", "f.xyz");
        ADD_FAILURE() << "a negative mass accepted";
    } catch (const ConfigurationError& e) {
        EXPECT_NE(std::string(e.what()).find("f.xyz:3:"), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).find("cut short"), std::string::npos) << e.what();
    }
    try {
        parse_configuration("1\n" + head.substr(0, 12), "f.xyz");
        ADD_FAILURE() << "a cut header accepted";
    } catch (const ConfigurationError& e) {
        EXPECT_NE(std::string(e.what()).find("f.xyz:2:"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("was it cut short?"), std::string::npos) << e.what();
    }
}

// A periodic configuration shifted by whole box lengths (every row, knobs too: an editor, or
// ASE before atoms.wrap()) is the same configuration: read back, its grains are where the
// unshifted file puts them, and each is counted as wrapped.
TEST(ConfigurationFile, ShiftedByWholeBoxLengthsIsTheSameConfiguration) {
    std::mt19937_64 g(11);
    const Configuration c = random_configuration(g, false);
    const std::string text = format_configuration(c);
    const Configuration base = parse_configuration(text, "base.xyz");
    std::istringstream in(text);
    std::ostringstream shifted;
    std::string line;
    for (int k = 0; std::getline(in, line); ++k) {
        if (k < 2) {
            shifted << line << "\n";
            continue;
        }
        std::istringstream row(line);
        std::string species;
        double x = 0, y = 0;
        row >> species >> x >> y;
        std::string rest;
        std::getline(row, rest);
        shifted.precision(17);
        shifted << species << " " << x + 20.0 * c.box.Lx << " " << y - 7.0 * c.box.Ly << rest
                << "\n";
    }
    const Configuration moved = parse_configuration(shifted.str(), "moved.xyz");
    ASSERT_EQ(moved.size(), base.size());
    EXPECT_EQ(base.wrapped, 0u);
    EXPECT_EQ(moved.wrapped, base.size());
    for (std::size_t i = 0; i < base.size(); ++i) {
        EXPECT_NEAR(moved.grains[i].x, base.grains[i].x, 1e-12 * c.box.Lx) << i;
        EXPECT_NEAR(moved.grains[i].y, base.grains[i].y, 1e-12 * c.box.Ly) << i;
        EXPECT_EQ(moved.grains[i].theta, base.grains[i].theta) << i;
    }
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

namespace {

// The knob rows of a configuration's text: (x, y, diameter) after each knobbed grain's row.
std::vector<std::array<double, 3>> knob_rows_of(const std::string& text) {
    std::vector<std::array<double, 3>> rows;
    std::istringstream in(text);
    std::string line;
    std::getline(in, line);
    std::getline(in, line);
    while (std::getline(in, line)) {
        std::istringstream f(line);
        std::string type;
        double x, y, z, d;
        f >> type >> x >> y >> z >> d;
        if (type == "knob")
            rows.push_back({x, y, d});
    }
    return rows;
}

} // namespace

TEST(ConfigurationFile, KnobsAreRowsOfTheirOwnWhereTheEngineHasThem) {
    // A periodic box with bodies of 3 and 6 knobs turned by any angle, some beyond +-pi: each knob
    // is a row of type "knob" at the engine's own site (wrapped into the box), with the knob's
    // diameter; theta is written in (-pi, pi]; the count line counts grains and knob rows.
    std::mt19937_64 g(5);
    const Box box{7.0, 6.5, true, true};
    std::vector<BodySpec> bodies;
    for (int i = 0; i < 12; ++i) {
        BodySpec b;
        b.x = box.Lx * u01(g);
        b.y = box.Ly * u01(g);
        b.geometry = KnobGeometry{i % 3 == 0 ? 0 : i % 3 == 1 ? 3 : 6, 1.0, 0.5};
        b.theta = b.geometry.n_knobs ? 20.0 * (u01(g) - 0.5) : 0.0;
        bodies.push_back(b);
    }
    bodies[1].theta = -M_PI; // the open end of (-pi, pi]: written as +pi
    const State st = make_body_state(box, 1.0, bodies);
    const Configuration c = configuration_of(st, 0.05);
    const std::string text = format_configuration(c);
    std::size_t knobs = 0;
    for (const BodySpec& b : bodies)
        knobs += static_cast<std::size_t>(b.geometry.n_knobs);
    EXPECT_EQ(text.substr(0, text.find('\n')), std::to_string(bodies.size() + knobs));
    for (std::size_t i = 0; i < c.size(); ++i) {
        EXPECT_GT(c.grains[i].theta, -M_PI) << i;
        EXPECT_LE(c.grains[i].theta, M_PI) << i;
        EXPECT_NEAR(std::remainder(c.grains[i].theta - bodies[i].theta, 2.0 * M_PI), 0.0, 1e-14)
            << i;
    }
    EXPECT_EQ(c.grains[1].theta, M_PI);
    const auto rows = knob_rows_of(text);
    ASSERT_EQ(rows.size(), knobs);
    std::size_t r = 0;
    for (std::size_t b = 0; b < st.bodies.size(); ++b)
        for (std::uint32_t k = 1; k < st.bodies.count[b]; ++k, ++r) {
            const std::size_t site = st.bodies.first[b] + k;
            double dx = rows[r][0] - (st.xr[site] + st.ux[site]);
            double dy = rows[r][1] - (st.yr[site] + st.uy[site]);
            dx -= box.Lx * std::round(dx / box.Lx);
            dy -= box.Ly * std::round(dy / box.Ly);
            EXPECT_LT(std::hypot(dx, dy), 1e-13) << "knob row " << r;
            EXPECT_GE(rows[r][0], 0.0);
            EXPECT_LT(rows[r][0], box.Lx);
            EXPECT_DOUBLE_EQ(rows[r][2], knob_diameter(1.0));
        }
    // Read back: the grains alone, the same as without the knob rows.
    const Configuration back = parse_configuration(text, "mem");
    expect_same(c, back);
    std::string without;
    std::istringstream in(text);
    std::size_t line_no = 0;
    for (std::string line; std::getline(in, line); ++line_no) {
        if (line_no == 0)
            line = std::to_string(bodies.size());
        if (line.rfind("knob ", 0) != 0)
            without += line + "\n";
    }
    expect_same(c, parse_configuration(without, "mem"));
}

TEST(ConfigurationFile, RefusesKnobRowsThatDisagreeWithTheirGrain) {
    const Box box{6.0, 6.0, true, false};
    std::vector<BodySpec> bodies(2);
    bodies[0].x = 1.5, bodies[0].y = 2.0, bodies[0].geometry = KnobGeometry{3, 1.0, 0.5};
    bodies[0].theta = 0.3;
    bodies[1].x = 4.0, bodies[1].y = 3.0; // plain
    const std::string text =
        format_configuration(configuration_of(make_body_state(box, 1.0, bodies), 0.05));
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);)
        lines.push_back(l);
    ASSERT_EQ(lines.size(), 2u + 5u); // grain, its 3 knobs, the plain grain
    auto joined = [](const std::vector<std::string>& ls) {
        std::string s;
        for (const auto& l : ls)
            s += l + "\n";
        return s;
    };
    auto refused = [&](std::vector<std::string> ls, const std::string& want) {
        try {
            parse_configuration(joined(ls), "k.xyz");
            ADD_FAILURE() << "accepted; wanted " << want;
        } catch (const ConfigurationError& e) {
            EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
        }
    };
    auto moved = lines; // a knob moved by 1e-3
    {
        std::istringstream f(moved[4]);
        std::string type;
        double x;
        f >> type >> x;
        moved[4] = "knob " + std::to_string(x + 1e-3) + moved[4].substr(moved[4].find(' ', 5));
    }
    refused(moved, "k.xyz:5: knob 2 of the grain before it lies at");
    auto partial = lines; // two of its three knobs
    partial.erase(partial.begin() + 5);
    partial[0] = "5";
    refused(partial, "k.xyz:6: grain 1 has 3 knobs but 2 knob rows follow it");
    auto stray = lines; // a knob row after the plain grain
    stray.push_back(lines[3]);
    stray[0] = "7";
    refused(stray, "k.xyz:8: a knob row must follow a grain with knobs");
    auto heavy = lines; // a knob with a mass
    heavy[3].replace(heavy[3].rfind(" 0 "), 3, " 1 ");
    refused(heavy, "k.xyz:4: a knob row has z = 0, mass = 0 and knobs = 0");
}
