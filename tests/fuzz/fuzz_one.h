#pragma once
// One fuzz input: a scene file's text, parsed, and when it parses, prepared
// and rendered small (sizes, samples, depth and generated counts capped) so
// that the values it holds reach the camera, the structures and the shading.
// Bad input must end in InputError; anything else (a crash, a sanitizer
// report, another exception) is a finding. Shared by the libFuzzer target and
// the regression test that replays tests/fuzz/regressions/.
#include <algorithm>
#include <string_view>

#include "error.h"
#include "render.h"
#include "scene_loader.h"

namespace rt::fuzz {

inline void run_one(std::string_view text) {
    Scene scene;
    try {
        scene = parse_scene(text, "fuzz.toml");
    } catch (const InputError&) {
        return;
    }
    RenderSettings& r = scene.render;
    r.width = std::min(r.width, 6);
    r.height = std::min(r.height, 6);
    r.spp = std::min(r.spp, 2);
    r.max_depth = std::min(r.max_depth, 4);
    r.light_samples = std::min(r.light_samples, 4);
    r.threads = 1;
    for (RandomSpheres& g : scene.random_spheres) g.count = std::min(g.count, 40);
    for (Structure s : {Structure::None, Structure::Bvh, Structure::Mix}) {
        r.structure = s;
        scene.prepare(scene.render);
        const RenderResult result = render(scene, scene.render);
        for (const glm::vec3& p : result.image.pixels)
            RT_CHECK(!(p.x < 0.0f) && !(p.y < 0.0f) && !(p.z < 0.0f));  // NaN may come from NaN input; negative never
    }
}

}  // namespace rt::fuzz
