#pragma once
// Unidirectional path tracing beside Whitted (render.cpp): a camera path
// bounces off diffuse surfaces too (cosine-weighted), so light reaches
// ceilings and bleeds colour. At each diffuse vertex light_samples light
// samples (next-event estimation: a light chosen in proportion to its power,
// the choice's probability in every density; point lights exactly, area
// lights by the sampling strategy of RenderParams::light_strategy); an area
// light that a bounce ray hits instead counts with the power heuristic's
// weight against those light samples (multiple importance sampling, Veach
// 1997, with their count in the weights). Mirrors and glass are delta
// surfaces: glass reflects or refracts by a Fresnel-weighted choice (one
// path, not Whitted's split). Russian roulette from bounce roulette_from on,
// survival min(0.95, the throughput's largest component), and only below
// throughput 1 (a white furnace never fires it); max_bounces bounds a path.
// The light sampling, Fresnel, media and BVH queries are Whitted's own
// functions. Every random number comes from (pixel, sample, bounce) through
// the scene's sampler (light_sample in sampler.h), so images are the same
// for any thread count, tile order and structure.
#include <glm/vec3.hpp>

#include "sampling/sampler.h"
#include "scene/scene.h"
#include "scene/settings.h"
#include "base/stats.h"

namespace rt {

// What tests ask of the path tracer beyond its radiance.
struct PathDebug {
    // How emitters reached from diffuse vertices count: both strategies
    // weighted (the renderer's), light samples alone (bounce rays that hit a
    // light add nothing), or bounce rays alone (no samples of area lights;
    // point lights, which bounce rays never hit, are still sampled).
    enum class Sampling { Mis, LightOnly, BounceOnly } sampling = Sampling::Mis;
    glm::vec3 cut{0.0f};  // out, added to: the throughput of paths stopped by max_bounces
};

// The radiance along camera ray ray (key: its pixel's stream and sample).
glm::vec3 trace_path(const Scene& scene, const RenderParams& params, const Ray& ray, PathKey key, RayStats& stats,
                     PathDebug* debug = nullptr);

}  // namespace rt
