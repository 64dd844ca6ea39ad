#pragma once
// Shared by the tests: scenes from TOML text, small renders, tolerances.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "render.h"
#include "scene_loader.h"

namespace rt::test {

inline Scene scene_from(const std::string& toml) {
    Scene s = parse_scene(toml, "test.toml");
    s.prepare(s.render);
    return s;
}

// A whole file as text, bytes as they are (empty when it is missing).
inline std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

inline std::string source_path(const std::string& rel) { return std::string(RT_SOURCE_DIR) + "/" + rel; }

}  // namespace rt::test
