#include "io/scene_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/data_dir.hpp"
#include "io/scene_device.hpp" // generated from scenes/device.toml
#include "io/scene_schema.hpp"
#include "model/contacts.hpp"
#include "protocols/number_text.hpp"

namespace grains {

const char* builtin_device_scene() {
    return kDeviceSceneToml;
}

namespace {

void merge_into(toml::table& dst, const toml::table& src) {
    for (const auto& [k, v] : src) {
        toml::table* d = dst.get_as<toml::table>(k);
        if (d && v.is_table())
            merge_into(*d, *v.as_table());
        else
            dst.insert_or_assign(k, v);
    }
}

void apply_override(toml::table& root, const std::string& source, const std::string& kv) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
        throw SceneError(source + ": --set '" + kv + "' must look like key=value");
    const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
    toml::table t;
    try {
        t = toml::parse(key + " = " + value);
    } catch (const toml::parse_error&) {
        // A number TOML cannot hold (an integer beyond 64 bits, a float beyond 1.8e308) is a
        // number out of range, not a word.
        char* end = nullptr;
        (void)std::strtod(value.c_str(), &end);
        if (!value.empty() && end == value.c_str() + value.size() &&
            !std::isspace(static_cast<unsigned char>(value[0])))
            throw SceneError(source + ": --set '" + kv + "': " + value.substr(0, 40) +
                             " is a number out of range (integers fit in 64 bits, floats within "
                             "1.8e308; write 1e20 for a large float)");
        try { // a bare word: take it as a string
            t = toml::parse(key + " = \"" + value + "\"");
        } catch (const toml::parse_error&) {
            throw SceneError(source + ": --set '" + kv + "' is not a valid key=value");
        }
    }
    merge_into(root, t);
}

} // namespace

Scene parse_scene(const std::string& text, const std::string& source,
                  const std::vector<std::string>& overrides) {
    Scene sc;
    sc.source = source;
    sc.overrides = overrides;
    try {
        sc.resolved = toml::parse(text, source);
    } catch (const toml::parse_error& e) {
        std::ostringstream o;
        o << source << ":" << e.source().begin.line << ": " << e.description();
        throw SceneError(o.str());
    }
    for (const std::string& kv : overrides)
        apply_override(sc.resolved, source, kv);
    for (const auto& [table, keys] : sc.resolved)
        if (const toml::table* t = keys.as_table())
            for (const auto& [k, v] : *t)
                sc.given_keys.push_back(std::string(table.str()) + "." + std::string(k.str()));
    // Each key's type, default and limits come from its schema entry (scene_schema.cpp); the
    // checks that tie keys together follow the keys they need, so the first error is the same.
    // Errors name the scene with its --set changes, as every later message about it does.
    SchemaReader rd(sc.resolved, sc.label());
    for (const SchemaKey& k : scene_schema()) {
        k.store(sc, rd, k.key);
        if (k.then_check)
            k.then_check(sc, rd);
    }
    rd.reject_unknown();
    return sc;
}

std::string read_scene_file(const std::string& path) {
    namespace fs = std::filesystem;
    if (path.empty())
        throw SceneError("the scene path is empty: give a scene file, or none for the built-in "
                         "device");
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (ec || !fs::exists(st)) {
        // A shipped scene named from another folder (scenes/crystallize.toml away from the
        // checkout): the message names where the installed copy is.
        std::string hint;
        try {
            const fs::path rel = fs::path(path).lexically_normal();
            const fs::path shipped = data_dir() / rel;
            if (rel.is_relative() && *rel.begin() == "scenes" && fs::is_regular_file(shipped, ec))
                hint = "; the shipped scene of that name is " + shipped.string();
        } catch (const std::runtime_error&) { // no data folder: no hint
        }
        throw SceneError(path + ": cannot open the scene file (no such file" +
                         (hint.empty() ? std::string(")") : ")" + hint));
    }
    if (fs::is_directory(st))
        throw SceneError(path + ": is a directory, not a scene file");
    if (!fs::is_regular_file(st))
        throw SceneError(path + ": is not a regular file (a scene is a TOML text file)");
    const auto size = fs::file_size(path, ec);
    if (ec || size > kMaxSceneBytes)
        throw SceneError(path + ": scene files are limited to " + std::to_string(kMaxSceneBytes) +
                         " bytes, this one has " + std::to_string(size));
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw SceneError(path + ": cannot open the scene file");
    std::string text(kMaxSceneBytes + 1, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxSceneBytes) // grew while we read it
        throw SceneError(path + ": scene files are limited to " + std::to_string(kMaxSceneBytes) +
                         " bytes");
    return text;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
    return parse_scene(read_scene_file(path), path, overrides);
}

} // namespace grains
