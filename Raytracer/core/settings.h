#pragma once
// Render settings shared by the app, the benchmark and the tests.
#include <cstdint>

#include <glm/vec3.hpp>

#include "bvh.h"

namespace rt {

enum class Structure : std::uint8_t {
    None,  // every ray tests every object
    Bvh,   // one BVH over every bounded object (the original's "only structure")
    Mix,   // a BVH without the few huge or unbounded objects, which are tested directly
};

struct RenderSettings {
    int width = 640;                        // image width in pixels
    int height = 480;                       // image height in pixels
    int spp = 4;                            // samples per pixel, stratified and jittered inside the pixel
    int max_depth = 3;                      // most reflection bounces after the camera ray; deeper paths add black
    std::uint64_t seed = 0;                 // every random number derives from (seed, pixel, sample)
    glm::vec3 background{0.0f};             // radiance of rays that leave the scene
    float white = 1.0f;                     // encoded white point: PNG value = clamp(L^(1/gamma) / white) * 255
    float gamma = 2.2f;                     // display gamma of the PNG encoding (PFM stays linear)
    int threads = 0;                        // worker threads; 0 = all hardware threads
    int tile = 32;                          // tile edge in pixels
    Structure structure = Structure::Mix;   // acceleration structure for all rays (mix: fastest, see README)
    BvhConfig bvh;                          // builder and leaf size of the BVH (bvh and mix modes)
    float mix_fraction = 0.25f;             // mix: objects wider than this fraction of the extent of all
                                            // bounded objects stay out of the tree and are tested directly
};

}  // namespace rt
