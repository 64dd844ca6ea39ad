#pragma once
// Shared by the tests: scenes from TOML text, small renders, tolerances.
#include <string>

#include "render.h"
#include "scene_loader.h"

namespace rt::test {

inline Scene scene_from(const std::string& toml) {
    Scene s = parse_scene(toml, "test.toml");
    s.prepare();
    return s;
}

inline std::string source_path(const std::string& rel) { return std::string(RT_SOURCE_DIR) + "/" + rel; }

}  // namespace rt::test
