#pragma once
// The scene schema: one row per key a scene may hold (type, default, limits, unit, meaning, the
// Scene field it is stored in and the checks tying it to earlier keys). The loader is a loop
// over the rows; its checks, the defaults in the resolved scene and the key reference in
// docs/scenes.md all come from this table, so they cannot drift apart: a new key is one row
// (and its Scene field).
#include <cstdint>
#include <limits>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

namespace grains {

// Limits the schema's rows and the loader enforce; each error states the one it hit.
inline constexpr std::int64_t kMaxLatticeSide = 100000;
inline constexpr std::int64_t kMaxGrains = 100000000;    // 32-bit neighbour indices, with room
inline constexpr std::int64_t kMaxSteps = 1000000000000; // 1e12 steps: any run, any phase
inline constexpr std::int64_t kMaxInt64 = INT64_MAX;
inline constexpr double kMinEps = 1e-100, kMaxEps = 1e100;
inline constexpr std::size_t kMaxSceneBytes = 1 << 20; // a scene file is text, not data

enum class KeyType { string, boolean, integer, number, numbers, strings, string_lists };

struct Scene;
class SchemaReader;
// Where a key's value is stored in the Scene (read through the reader, so checked), and a check
// that ties it to the keys read before it.
using StoreFn = void (*)(Scene& sc, SchemaReader& rd, std::string_view key);
using CheckFn = void (*)(Scene& sc, SchemaReader& rd);

// A limit or default that is another key's value (read before this key).
enum class KeyRef { none, nx_minus_1, ny_minus_1, n_grains, drive_omega };

// First check of a number (and of each element of an array of numbers).
enum class Sign { any, non_negative, positive };

struct SchemaKey {
    std::string_view key; // dotted path
    KeyType type = KeyType::number;
    // Default: the field of the key's type; arrays default to empty.
    bool bool_default = false;
    std::int64_t int_default = 0;
    double num_default = 0.0;
    std::string_view str_default = {};
    KeyRef default_ref = KeyRef::none; // the default is this other key's value
    // Limits. Strings: the allowed values (none: any string).
    std::span<const std::string_view> allowed = {};
    // Integers: [int_lo, int_hi], the upper end possibly another key's value.
    std::int64_t int_lo = 0, int_hi = 0;
    KeyRef hi_ref = KeyRef::none;
    std::span<const std::int64_t> int_allowed = {}; // non-empty: only these values of the range
    // Numbers: the sign check, then an optional range with a note on why.
    Sign sign = Sign::any;
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool lo_open = false, hi_open = false;
    std::string_view range_note = {};   // "(...)" after the range in the error
    std::string_view sign_note = {};    // a stricter bound that applies with another key's value
    bool range_says_got = true;         // the range error ends with ", got VALUE"
    std::string_view element_noun = {}; // arrays of numbers: "must hold NOUN > 0 and finite"
    std::string_view unit = {};
    std::string_view symbol = {}; // how a figure's axis names the key (mathtext), e.g. $\omega_0$
    std::string_view meaning = {};
    StoreFn store = nullptr;      // every key has one: the loader is a loop over the rows
    CheckFn then_check = nullptr; // run after store (may be null)

    constexpr bool has_range() const {
        return lo != -std::numeric_limits<double>::infinity() ||
               hi != std::numeric_limits<double>::infinity();
    }
    // Builders, so each table row reads as one line.
    constexpr SchemaKey within(double l, double h, bool lopen = false, bool hopen = false) const {
        SchemaKey k = *this;
        k.lo = l, k.hi = h, k.lo_open = lopen, k.hi_open = hopen;
        return k;
    }
    constexpr SchemaKey below(double h, bool open) const {
        SchemaKey k = *this;
        k.hi = h, k.hi_open = open;
        return k;
    }
    constexpr SchemaKey note(std::string_view n) const {
        SchemaKey k = *this;
        k.range_note = n;
        return k;
    }
    // The sign error names it too, so a user is not told ">= 0" and then "> 0" in two tries.
    constexpr SchemaKey sign_also(std::string_view n) const {
        SchemaKey k = *this;
        k.sign_note = n;
        return k;
    }
    constexpr SchemaKey quiet_range() const {
        SchemaKey k = *this;
        k.range_says_got = false;
        return k;
    }
    constexpr SchemaKey only(std::span<const std::int64_t> values) const {
        SchemaKey k = *this;
        k.int_allowed = values;
        return k;
    }
    constexpr SchemaKey upto(KeyRef r) const {
        SchemaKey k = *this;
        k.hi_ref = r;
        return k;
    }
    constexpr SchemaKey defaults_to(KeyRef r) const {
        SchemaKey k = *this;
        k.default_ref = r;
        return k;
    }
    constexpr SchemaKey into(StoreFn f) const {
        SchemaKey k = *this;
        k.store = f;
        return k;
    }
    constexpr SchemaKey sym(std::string_view s) const {
        SchemaKey k = *this;
        k.symbol = s;
        return k;
    }
    constexpr SchemaKey then(CheckFn f) const {
        SchemaKey k = *this;
        k.then_check = f;
        return k;
    }
    constexpr SchemaKey elements(Sign s, std::string_view noun) const {
        SchemaKey k = *this;
        k.sign = s, k.element_noun = noun;
        return k;
    }
};

// Every key, in the order the loader reads them (a key's limits may name an earlier key).
std::span<const SchemaKey> scene_schema();
// What an unknown key's error adds: the nearest known keys ("; did you mean 'masses.ratio'?").
std::string nearest_keys(const std::string& key);
// Edit distance (insertions, deletions, substitutions, swaps of two neighbours) between two
// names: keys, options, commands, string values.
std::size_t edit_distance(std::string_view a, std::string_view b);
// Of `names`, the nearest to `word` by edit_distance, nearer than `below` (the first of equals);
// "" when none is: the "did you mean" of an unknown option, command, figure or column.
std::string nearest_name(std::string_view word, const std::vector<std::string>& names,
                         std::size_t below);
// The entry of a dotted key, or nullptr.
const SchemaKey* find_schema_key(std::string_view key);

// Readable forms of an entry, for the documentation.
std::string type_text(const SchemaKey& k);
std::string default_text(const SchemaKey& k);
std::string limits_text(const SchemaKey& k);
// The key reference of docs/scenes.md: one Markdown table row per key.
std::string schema_markdown();

// Reads the keys of a scene table through their schema entries: the value if present and
// valid, the default (written into the table) if absent; anything else is a SceneError
// "SOURCE: key 'KEY' ...". Remembers what it read, so the keys left over are unknown.
class SchemaReader {
  public:
    SchemaReader(toml::table& root, std::string source) : root_(root), source_(std::move(source)) {}

    [[noreturn]] void fail(const std::string& key, const std::string& what) const;

    std::string string(std::string_view key);
    bool boolean(std::string_view key);
    std::int64_t integer(std::string_view key);
    double number(std::string_view key);
    std::vector<double> numbers(std::string_view key);
    std::vector<std::string> strings(std::string_view key);
    std::vector<std::vector<std::string>> string_lists(std::string_view key);

    // Refuses any leaf of the table that is not a schema key, then checks the loader read every
    // schema key (a key in the table but not read would escape its checks: a logic error).
    void reject_unknown() const;

  private:
    const SchemaKey& entry(std::string_view key, KeyType type) const;
    toml::node* find(const std::string& key);
    std::int64_t ref_int(KeyRef r) const;
    double ref_number(KeyRef r) const;
    template <class V> void put(const std::string& key, V v);

    toml::table& root_;
    std::string source_;
    std::set<std::string, std::less<>> used_;
};

} // namespace grains
