#pragma once
// One fuzz input for each target, shared by the libFuzzer targets and the
// regression tests that replay tests/fuzz/regressions/ (scene inputs) and
// tests/fuzz/regressions-merge/ (merge inputs). Bad input must end in
// InputError; anything else (a crash, a sanitizer report, another exception,
// a failed RT_CHECK) is a finding.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <string_view>

#include "base/error.h"
#include "io/image_file.h"
#include "io/scene_loader.h"
#include "render/render.h"
#include "slices.h"

namespace rt::fuzz {

// A folder of this process's own for the files an input carries, removed at exit.
inline const std::filesystem::path& work_dir() {
    struct Dir {
        std::filesystem::path path;
        Dir() {
            path = std::filesystem::temp_directory_path() / ("rt_fuzz_" + std::to_string(std::random_device{}()));
            std::filesystem::create_directories(path);
        }
        ~Dir() {
            std::error_code ec;
            std::filesystem::remove_all(path, ec);
        }
    };
    static const Dir dir;
    return dir.path;
}

// Writes bytes to dir / name, or removes that file when there are none.
inline void put_file(const std::string& name, std::string_view bytes, bool present) {
    const std::filesystem::path p = work_dir() / name;
    std::error_code ec;
    std::filesystem::remove(p, ec);
    if (present) std::ofstream(p, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

// The part of input before the line "#" + marker, and the part after it.
inline std::pair<std::string_view, std::string_view> split(std::string_view input, std::string_view marker,
                                                           bool& found) {
    const std::string sep = "\n#" + std::string(marker) + "\n";
    const auto at = input.find(sep);
    found = at != std::string_view::npos;
    if (!found) return {input, {}};
    return {input.substr(0, at), input.substr(at + sep.size())};
}

// A scene file's text, parsed, and when it parses, prepared and rendered
// small (sizes, samples, depth and generated counts capped) so that the
// values it holds reach the camera, the structures and the shading. After
// a line "#OBJ" the input holds an OBJ file, written as fuzz.obj beside the
// scene, where a [[mesh]] entry's file = "fuzz.obj" finds it; after a line
// "#MTL" inside that part, a material file, written as fuzz.mtl (for
// "mtllib fuzz.mtl" and materials = "mtl").
inline void run_one(std::string_view input) {
    bool has_obj = false, has_mtl = false;
    const auto [text, rest] = split(input, "OBJ", has_obj);
    const auto [obj, mtl] = split(rest, "MTL", has_mtl);
    put_file("fuzz.obj", obj, has_obj);
    put_file("fuzz.mtl", mtl, has_mtl);
    SceneFile file;
    try {
        file = parse_scene(text, (work_dir() / "fuzz.toml").string());
    } catch (const InputError&) {
        return;
    }
    Scene& scene = file.scene;
    SceneSettings& r = file.render;
    r.width = std::min(r.width, 6);
    r.height = std::min(r.height, 6);
    r.spp = std::min(r.spp, 2);
    r.max_depth = std::min(r.max_depth, 4);
    r.max_bounces = std::min(r.max_bounces, 4);
    r.light_samples = std::min(r.light_samples, 4);
    r.threads = 1;
    r.bvh.threads = 1;
    for (RandomSpheres& g : scene.random_spheres) g.count = std::min(g.count, 40);
    for (Structure s : {Structure::None, Structure::Bvh, Structure::Mix}) {
        r.structure = s;
        scene.prepare(r);
        const RenderResult result = render(scene, r);
        for (const glm::vec3& p : result.image.pixels)
            RT_CHECK(!(p.x < 0.0f) && !(p.y < 0.0f) && !(p.z < 0.0f));  // NaN may come from NaN input; negative never
    }
}

// --merge's readers: a slice's sidecar text, then after a line "#PFM" its
// PFM's bytes, written as slice.pfm.slice and slice.pfm and merged; a second
// "#PFM" part, when there is one, is a second slice's PFM under the same
// sidecar (slice2.pfm, its sidecar a copy with "slice 2 2").
inline void run_merge(std::string_view input) {
    bool has_pfm = false, has_second = false;
    const auto [sidecar, rest] = split(input, "PFM", has_pfm);
    const auto [pfm, second] = split(rest, "PFM", has_second);
    put_file("slice.pfm.slice", sidecar, true);
    put_file("slice.pfm", pfm, has_pfm);
    std::vector<std::string> inputs{(work_dir() / "slice.pfm").string()};
    if (has_second) {
        std::string other(sidecar);
        if (const auto at = other.find("slice 1 2"); at != std::string::npos) other.replace(at, 9, "slice 2 2");
        put_file("slice2.pfm.slice", other, true);
        put_file("slice2.pfm", second, true);
        inputs.push_back((work_dir() / "slice2.pfm").string());
    }
    try {
        read_pfm(inputs[0], nullptr, std::uint64_t(1) << 24);
    } catch (const InputError&) {}
    try {
        app::merge_slices(inputs, (work_dir() / "merged.pfm").string());
    } catch (const InputError&) {}
}

}  // namespace rt::fuzz
