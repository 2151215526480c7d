#pragma once
// Scenes from TOML: the built-in device, a file, "key=value" overrides; validated on load against
// the schema (scene_schema.hpp), so a Scene that exists is one the commands may run.
#include <string>
#include <vector>

#include "io/scene_schema.hpp"
#include "protocols/scene.hpp"

namespace grains {

// The N = 30 device of ThreePort, compiled in from scenes/device.toml.
const char* builtin_device_scene();

// Parses TOML text (source names it in errors), applies "key=value" overrides, validates.
Scene parse_scene(const std::string& text, const std::string& source,
                  const std::vector<std::string>& overrides = {});
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});
// The text of a scene file: refuses an empty path, a directory, a device or pipe, and a file
// above kMaxSceneBytes.
std::string read_scene_file(const std::string& path);

} // namespace grains
