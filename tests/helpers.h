#pragma once
// Shared by the tests: scenes from TOML text, small renders, tolerances.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "integrators/whitted.h"
#include "io/scene_loader.h"
#include "render/render.h"

namespace rt::test {

inline constexpr double pi = std::numbers::pi;

// A scene file held as one value, the tests' convenience: the scene with
// its file's settings beside it (s.render), so that a test reads
// render(s, s.render) as before the loader returned the two apart.
struct Loaded : Scene {
    SceneSettings render;
    Loaded() = default;
    Loaded(SceneFile&& f) : Scene(std::move(f.scene)), render(f.render) {}  // NOLINT: implicit by design
};

inline Loaded scene_from(const std::string& toml) {
    Loaded s = parse_scene(toml, "test.toml");
    s.prepare(s.render);
    return s;
}

// Radiance along a camera ray r as Whitted with params renders it (the
// file's settings by default); out receives the ray counts.
inline glm::vec3 radiance(const Scene& s, const RenderSettings& params, const Ray& r, RayStats* out = nullptr) {
    RayStats st;
    const glm::vec3 L = Whitted(s, params).trace(r, PathKey{}, st);
    if (out) *out = st;
    return L;
}
inline glm::vec3 radiance(const Loaded& s, const Ray& r, RayStats* out = nullptr) {
    return radiance(s, s.render, r, out);
}

// Two images the same, bit for bit (sizes and every float's bits): the one
// test of "the same image" the suite uses.
inline bool same_bits(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height &&
           std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(glm::vec3)) == 0;
}

// A whole file as text, bytes as they are (empty when it is missing).
inline std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// Writes text to p, bytes as they are; returns p as a string (for a scene's
// text that names the file).
inline std::string write_text(const std::filesystem::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
}

// What a test renders: a copy of the scene's own settings at another size
// and sample count (the scene keeps its own).
inline SceneSettings sized(const SceneSettings& from, int width, int height, int spp) {
    SceneSettings rs = from;
    rs.width = width;
    rs.height = height;
    rs.spp = spp;
    return rs;
}

// An empty folder of the running test's own: the temporary folder / prefix
// + the test's name, emptied first.
inline std::filesystem::path fresh_dir(const std::string& prefix) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::filesystem::path d = std::filesystem::temp_directory_path() / (prefix + info->name());
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

// A path in double quotes, for a command line. (Built by appending:
// "\"" + string&& inlined makes GCC 12 warn of a memcpy past the largest
// object, a false positive.)
inline std::string quoted(const std::filesystem::path& p) {
    std::string s(1, '"');
    s += p.string();
    s += '"';
    return s;
}

// The root is a static, its length unknown where this is inlined: with
// RT_SOURCE_DIR's literal GCC 12 folded the concatenation and warned of a
// memcpy past a temporary's end (-Warray-bounds, a false positive), at one
// checkout's path length or another (CI's /check/work/main, or this one
// where a caller built a path from the result).
inline std::string source_path(const std::string& rel) {
    static const std::string root = RT_SOURCE_DIR;
    std::string s = root;
    s += '/';
    s += rel;
    return s;
}

}  // namespace rt::test
