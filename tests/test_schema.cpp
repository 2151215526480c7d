// The scene schema table against the loader: every key round-trips through --set into the
// resolved scene, absent keys resolve to the table's defaults, and each key's wrong type or
// out-of-limit value gives the one-line error the table describes.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "io/output.hpp"
#include "io/scene_file.hpp"
#include "io/scene_schema.hpp"
#include "protocols/scene.hpp"

using namespace grains;

namespace {

// Keys whose cross-key rules the samples below would otherwise break: periodic needs an even
// ny, run.periods needs a drive, figure.expect_refused names a label, spectra: one per variant.
const char* kBase = "lattice.ny = 6\n"
                    "drive.enabled = true\n"
                    "drive.omega = 1.0\n"
                    "figure.labels = [\"sample\"]\n"
                    "figure.variants = [[\"dynamics.damping=0.5\"]]\n";

std::string num_text(double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.17g", v);
    std::string s = b;
    if (s.find_first_of(".en") == std::string::npos)
        s += ".0";
    return s;
}

std::int64_t upper(const SchemaKey& k) {
    switch (k.hi_ref) { // the base scene: 6 x 6
    case KeyRef::nx_minus_1:
    case KeyRef::ny_minus_1:
        return 5;
    case KeyRef::n_grains:
        return 36;
    default:
        return k.int_hi;
    }
}

// A valid value other than the default, as --set text.
std::string sample(const SchemaKey& k) {
    switch (k.type) {
    case KeyType::string:
        for (const std::string_view a : k.allowed)
            if (a != k.str_default)
                return std::string(a);
        return k.allowed.empty() ? "sample" : std::string(k.str_default); // a bare word
    case KeyType::boolean:
        return k.bool_default ? "false" : "true";
    case KeyType::integer:
        for (const std::int64_t v : k.int_allowed) // a key of a few values: another of them
            if (v != k.int_default)
                return std::to_string(v);
        return std::to_string(k.int_default + 1 <= upper(k) ? k.int_default + 1
                                                            : k.int_default - 1);
    case KeyType::number:
        return num_text(k.num_default > 0.0 ? 2.0 * k.num_default : 0.25);
    case KeyType::numbers:
        return "[0.5, 2.0]";
    case KeyType::strings:
        return "[\"sample\"]";
    case KeyType::string_lists:
        return "[[\"dynamics.damping=0.5\"]]";
    }
    return "";
}

nlohmann::json at(const Scene& sc, std::string_view key) {
    nlohmann::json j = toml_to_json(sc.resolved);
    std::string path = "/" + std::string(key);
    for (char& c : path)
        c = c == '.' ? '/' : c;
    const nlohmann::json::json_pointer p(path);
    return j.contains(p) ? j.at(p) : nlohmann::json();
}

nlohmann::json expected(const SchemaKey& k, const std::string& text) {
    if (k.type == KeyType::string)
        return text;
    return toml_to_json(toml::parse("v = " + text))["v"];
}

TEST(Schema, TableHoldsEachKeyOnce) {
    std::set<std::string_view> seen;
    for (const SchemaKey& k : scene_schema()) {
        EXPECT_TRUE(seen.insert(k.key).second) << k.key;
        EXPECT_FALSE(k.meaning.empty()) << k.key;
        EXPECT_EQ(find_schema_key(k.key), &k);
    }
    EXPECT_EQ(find_schema_key("dynamics.dampin"), nullptr);
}

TEST(Schema, EveryKeyRoundTripsThroughSet) {
    for (const SchemaKey& k : scene_schema()) {
        const std::string value = sample(k);
        SCOPED_TRACE(std::string(k.key) + "=" + value);
        Scene sc;
        ASSERT_NO_THROW(sc = parse_scene(kBase, "t.toml", {std::string(k.key) + "=" + value}));
        EXPECT_EQ(at(sc, k.key), expected(k, value));
    }
}

TEST(Schema, ResolvedSceneHoldsEveryKeyWithItsDefault) {
    const Scene sc = parse_scene("", "t.toml");
    for (const SchemaKey& k : scene_schema()) {
        SCOPED_TRACE(std::string(k.key));
        const nlohmann::json v = at(sc, k.key);
        ASSERT_FALSE(v.is_null()) << "missing from the resolved scene";
        if (k.default_ref == KeyRef::drive_omega)
            EXPECT_EQ(v, at(sc, "drive.omega"));
        else
            EXPECT_EQ(v, expected(k, k.type == KeyType::string ? std::string(k.str_default)
                                                               : default_text(k)));
    }
    // Same values in the struct the commands read.
    EXPECT_EQ(sc.lattice.nx, 6);
    EXPECT_EQ(sc.dynamics.steps_per_period, 256);
    EXPECT_DOUBLE_EQ(sc.gain.periods, 5.9e4);
    EXPECT_EQ(sc.switching.mode, "step");
}

// The refusal of one --set, with the scene's name as "t.toml" (the label's "with --set KV",
// which every message carries, is tested once below).
std::string refusal(const std::string& kv) {
    try {
        parse_scene(kBase, "t.toml", {kv});
    } catch (const SceneError& e) {
        std::string m = e.what();
        const std::string label = "t.toml with --set " + kv + ":";
        if (m.rfind(label, 0) == 0)
            m = "t.toml:" + m.substr(label.size());
        return m;
    }
    return "";
}

TEST(Schema, WrongTypeIsRefusedNamingFileAndKey) {
    for (const SchemaKey& k : scene_schema()) {
        const std::string bad = k.type == KeyType::number    ? "\"x\""
                                : k.type == KeyType::integer ? "1.5"
                                : k.type == KeyType::string  ? "1"
                                                             : "7";
        const std::string msg = refusal(std::string(k.key) + "=" + bad);
        EXPECT_EQ(msg.rfind("t.toml: key '" + std::string(k.key) + "' must be ", 0), 0u)
            << k.key << ": " << msg;
    }
}

TEST(Schema, OutOfLimitIsRefusedNamingTheLimit) {
    for (const SchemaKey& k : scene_schema()) {
        std::string bad, want;
        if (k.type == KeyType::integer) {
            bad = std::to_string(k.int_lo - 1);
            want = "must be an integer in [" + std::to_string(k.int_lo) + ", ";
        } else if (k.type == KeyType::number && k.sign != Sign::any) {
            bad = k.sign == Sign::positive ? "0" : "-1";
            want = k.sign == Sign::positive ? "must be > 0 and finite" : "must be >= 0 and finite";
            // A finite range within the sign's is the one message for every refused value.
            if (k.has_range() && std::isfinite(k.lo) && std::isfinite(k.hi) && k.lo >= 0.0)
                want = "must lie in ";
        } else if (k.type == KeyType::number && k.has_range()) {
            bad = num_text(k.hi + 1.0);
            want = "must lie in";
        } else if (k.type == KeyType::string && !k.allowed.empty()) {
            bad = "nonesuch";
            want = "must be one of ";
        } else if (k.type == KeyType::numbers && k.sign != Sign::any) {
            bad = "[-1.0]";
            want = "must hold ";
        } else {
            continue; // any value of the type is accepted
        }
        const std::string msg = refusal(std::string(k.key) + "=" + bad);
        EXPECT_EQ(msg.rfind("t.toml: key '" + std::string(k.key) + "' " + want, 0), 0u)
            << k.key << "=" << bad << ": " << msg;
    }
    // A stricter bound that another key switches on is named with the sign check's, so one
    // try tells what is allowed: not ">= 0" and then "> 0 when drive.enabled".
    EXPECT_EQ(refusal("drive.omega=-1"), "t.toml: key 'drive.omega' must be >= 0 and finite (> 0 "
                                         "when drive.enabled), got -1");
    // One key, one range message: 0, a negative, a value just below the range and a NaN are
    // refused with the same words as one above it.
    for (const char* v : {"0", "-1", "1e-9", "nan", "2e6"})
        EXPECT_EQ(refusal(std::string("lattice.sigma=") + v)
                      .rfind("t.toml: key 'lattice.sigma' must lie in [1e-06, 1e+06], got ", 0),
                  0u)
            << v;
    // A number's range past its sign check, in the words of the old loader.
    EXPECT_EQ(refusal("lattice.sigma=2e6"),
              "t.toml: key 'lattice.sigma' must lie in [1e-06, 1e+06], got 2000000");
    EXPECT_EQ(refusal("dynamics.dt_safety=1"),
              "t.toml: key 'dynamics.dt_safety' must lie in [1e-06, 1) (a fraction of the "
              "stability limit), got 1");
    EXPECT_EQ(refusal("dynamics.dt_safety=1e-300"),
              "t.toml: key 'dynamics.dt_safety' must lie in [1e-06, 1) (a fraction of the "
              "stability limit), got 1e-300");
    EXPECT_EQ(refusal("pressure.control_delta=0.5"),
              "t.toml: key 'pressure.control_delta' must lie in (-0.5, 0.5)");
}

TEST(Schema, UnknownKeyIsRefusedAfterEveryKnownOne) {
    // A key one letter off suggests the key it was meant to be.
    for (const SchemaKey& k : scene_schema()) {
        const std::string msg = refusal(std::string(k.key) + "x=1");
        const std::string head =
            std::string("t.toml: unknown key '").append(k.key).append("x'; did you mean ");
        EXPECT_EQ(msg.rfind(head, 0), 0u) << msg;
        EXPECT_NE(msg.find(std::string("'").append(k.key).append("'"), head.size()),
                  std::string::npos)
            << msg;
    }
    EXPECT_EQ(refusal("masses.mass_ratio=2"),
              "t.toml: unknown key 'masses.mass_ratio'; did you mean 'masses.ratio'?");
    EXPECT_EQ(refusal("zzz.qqq=1"), "t.toml: unknown key 'zzz.qqq'; docs/scenes.md lists the keys");
    // A refusal of a --set names the change with the scene, as every message about it does.
    try {
        parse_scene(kBase, "t.toml", {"lattice.nx=7", "knobs.n=9"});
        ADD_FAILURE() << "knobs.n = 9 accepted";
    } catch (const SceneError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("t.toml with --set lattice.nx=7, knobs.n=9: key "
                                              "'knobs.n' must be an integer in [0, 6], got 9",
                                              0),
                  0u)
            << e.what();
    }
}

TEST(Schema, MarkdownHasOneRowPerKey) {
    const std::string md = schema_markdown();
    for (const SchemaKey& k : scene_schema())
        EXPECT_NE(md.find("| `" + std::string(k.key) + "` |"), std::string::npos) << k.key;
    EXPECT_NE(md.find("\"switch_sweep\""), std::string::npos);
}

} // namespace

namespace grains {
namespace {

// The Scene struct's own defaults (what protocols built in code start from) are the schema's:
// an empty scene parsed through every row equals Scene{}.
TEST(Schema, StructDefaultsAreTheSchemasDefaults) {
    const Scene parsed = parse_scene("", "<empty>");
    const Scene fresh;
    EXPECT_EQ(parsed.name, fresh.name);
    EXPECT_EQ(parsed.description, fresh.description);
    EXPECT_EQ(parsed.law.eps, fresh.law.eps);
    EXPECT_EQ(parsed.lattice.nx, fresh.lattice.nx);
    EXPECT_EQ(parsed.lattice.ny, fresh.lattice.ny);
    EXPECT_EQ(parsed.lattice.sigma, fresh.lattice.sigma);
    EXPECT_EQ(parsed.lattice.walls, fresh.lattice.walls);
    EXPECT_EQ(parsed.masses.pattern, fresh.masses.pattern);
    EXPECT_EQ(parsed.masses.m_small, fresh.masses.m_small);
    EXPECT_EQ(parsed.masses.ratio, fresh.masses.ratio);
    EXPECT_EQ(parsed.masses.n_large, fresh.masses.n_large);
    EXPECT_EQ(parsed.masses.seed, fresh.masses.seed);
    EXPECT_EQ(parsed.masses.alternate_even_rows, fresh.masses.alternate_even_rows);
    EXPECT_EQ(parsed.masses.list, fresh.masses.list);
    EXPECT_EQ(parsed.lx, fresh.lx);
    EXPECT_EQ(parsed.ly, fresh.ly);
    EXPECT_EQ(parsed.max_wall_overlap, fresh.max_wall_overlap);
    EXPECT_TRUE(parsed.ports == fresh.ports);
    EXPECT_TRUE(parsed.pressure == fresh.pressure);
    EXPECT_TRUE(parsed.dynamics == fresh.dynamics);
    EXPECT_TRUE(parsed.drive == fresh.drive);
    EXPECT_TRUE(parsed.run == fresh.run);
    EXPECT_TRUE(parsed.analysis == fresh.analysis);
    EXPECT_TRUE(parsed.gain == fresh.gain);
    EXPECT_TRUE(parsed.switching == fresh.switching);
    EXPECT_TRUE(parsed.vacf == fresh.vacf);
    EXPECT_TRUE(parsed.band_knobs == fresh.band_knobs);
    EXPECT_TRUE(parsed.knobs == fresh.knobs);
    EXPECT_TRUE(parsed.crystallize == fresh.crystallize);
    EXPECT_TRUE(parsed.figure == fresh.figure);
}

// Every row says where its value goes: the loader has no key of its own.
TEST(Schema, EveryRowStoresItsValue) {
    for (const SchemaKey& k : scene_schema())
        EXPECT_NE(k.store, nullptr) << k.key;
}

} // namespace
} // namespace grains

namespace grains {
namespace {

// A check tying keys together runs after the last key it reads: a bad lattice.ly is named
// before a lattice.lx too wide for the lattice, as the loader did before its rows stored values.
TEST(Schema, FirstErrorIsTheFirstInReadingOrder) {
    try {
        (void)parse_scene("", "<test>", {"lattice.lx=1e9", "lattice.ly=-1"});
        FAIL() << "accepted";
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("'lattice.ly'"), std::string::npos) << e.what();
    }
}

} // namespace
} // namespace grains

TEST(Schema, ModelLawChoosesEveryLawInTheEnginesList) {
    // Each law the engine lists is a value of model.law, and only those.
    PairLaw::for_each_law([](auto tag) {
        using Law = typename decltype(tag)::type;
        const Scene sc =
            parse_scene(kBase, "t.toml", {std::string("model.law=") + Law::name, "model.eps=2.5"});
        EXPECT_TRUE(sc.law.is<Law>()) << Law::name;
        EXPECT_STREQ(sc.law.name(), Law::name);
        EXPECT_EQ(sc.law.eps, 2.5);
    });
    EXPECT_TRUE(parse_scene(kBase, "t.toml").law.is<LinearSpring>()) << "the default";
    try {
        parse_scene(kBase, "t.toml", {"model.law=hooke"});
        FAIL() << "an unknown law is refused";
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("model.law"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("hertzian"), std::string::npos) << e.what();
    }
}
