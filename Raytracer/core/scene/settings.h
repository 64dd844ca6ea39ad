#pragma once
// Settings as plain structs (yocto-gl's params), one word for all of them:
// what to render goes to render() as RenderSettings, how to build the
// structure goes to Scene::prepare() as StructureSettings (its BVH's as
// BvhSettings), the view as CameraSettings. SceneSettings is what a scene
// file's [render] table records: render and structure, plus the PNG encoding.
#include <cstdint>

#include "bvh/config.h"
#include "sampling/sampler.h"

namespace rt {

enum class Structure : std::uint8_t {
    None,  // every ray tests every object
    Bvh,   // one BVH over every bounded object (the original's "only structure")
    Mix,   // a BVH without the few huge or unbounded objects, which are tested directly
};

// How a point on an area light is chosen for a shadow ray.
enum class LightStrategy : std::uint8_t {
    Area,        // uniform over the light's surface
    SolidAngle,  // uniform over the solid angle the light subtends (sphere cap, spherical rectangle)
};

// How light is carried (integrators/whitted.h, integrators/path.h).
enum class IntegratorKind : std::uint8_t {
    Whitted,  // direct light at diffuse surfaces, perfect mirrors and glass split by Fresnel: no noise beyond the
              // lights'
    Path,     // path tracing: light bounced between diffuse surfaces too (colour bleeding, lit ceilings), with noise
};

struct StructureSettings {
    Structure structure = Structure::Mix;  // acceleration structure for all rays (mix: fastest, docs/benchmarks.md)
    BvhSettings bvh;                       // builder and leaf size of the BVH (bvh and mix modes)
    float mix_fraction = 0.25f;            // mix: objects wider than this fraction of the extent of all
                                           // bounded objects stay out of the tree and are tested directly
};

struct RenderSettings {
    int width = 640;                         // image width in pixels
    int height = 480;                        // image height in pixels
    int spp = 4;                             // samples per pixel, placed inside the pixel by the sampler
    SamplerKind sampler = SamplerKind::Cmj;  // how the film and light samples are placed (sampler.h)
    float noise = 0.0f;           // adaptive sampling (adaptive.h): a pixel stops once its estimated relative
                                  // error is below this; 0 = every pixel takes spp samples; needs a progressive sampler
    float noise_floor = 5.1e-6f;  // adaptive: the radiance of one 8-bit output step (the loader sets it from
                                  // white and gamma; this is white 1, gamma 2.2)
    IntegratorKind integrator = IntegratorKind::Whitted;  // Whitted (the default) or path tracing
    int max_depth = 3;      // Whitted: most mirror and glass bounces after the camera ray; deeper paths add black
    int max_bounces = 64;   // path: most bounce rays after the camera ray, a safety bound (roulette ends paths first)
    int roulette_from = 3;  // path: Russian roulette from this bounce on (0: from the first hit)
    float clamp = 0.0f;     // path: the largest radiance (its largest channel) one contribution after the
                            // first bounce may add; brighter ones are scaled down to it (biased: darker
                            // caustics, fewer bright specks); 0 = off
    int light_samples = 1;  // shadow samples per area light per shading point; 1 by the accuracy frontier
                            // (docs/benchmarks.md: at equal time, more camera samples beat more light samples)
    LightStrategy light_strategy =
        LightStrategy::SolidAngle;  // how area lights are sampled; solid angle by measurement
    float min_weight =
        1.0f / 65536.0f;  // glass, mirrors: a branch carrying less than this share of its pixel is not traced
    bool transmissive_shadows = false;  // shadow rays pass glass, attenuated by Fresnel and absorption, unbent
    std::uint64_t seed = 0;             // every random number derives from (seed, pixel, sample)
    int threads = 0;                    // worker threads; 0 = all hardware threads
    int tile = 32;                      // tile edge in pixels
    bool flush_denormals = true;        // x86: flush-to-zero and denormals-are-zero in the render threads
                                        // (no image bit changes on the shipped scenes: a test; some CPUs take
                                        // microcode assists on denormals)
};

struct SceneSettings : RenderSettings, StructureSettings {
    float time = 0.0f;   // a time budget in seconds: the renderer chooses the method and spp (render/budget.h); 0 = off
    float error = 0.0f;  // an error target (relative RMSE): the cheapest method and spp predicted to meet it; 0 = off
    float white = 1.0f;  // encoded white point: PNG value = clamp(L^(1/gamma) / white) * 255
    float gamma = 2.2f;  // display gamma of the PNG encoding (PFM stays linear)
};

}  // namespace rt
