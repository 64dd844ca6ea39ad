#pragma once
// Entry points for the tests alone: what they ask of the integrators beyond
// radiance. Nothing in the renderer includes this header.
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "integrators/direct_light.h"
#include "integrators/path.h"

namespace rt {

struct PathDebug {
    using Sampling = PathSampling;  // integrators/path.h
    Sampling sampling = Sampling::Mis;
    glm::vec3 cut{
        0.0f};  // out, added to: the throughput of paths stopped by max_bounces (their final ray hit a surface)
};

// PathTracer::trace, counting strategies as debug says.
glm::vec3 trace_path_debug(const PathTracer& path, const Ray& ray, PathKey key, RayStats& stats, PathDebug& debug);

// One sample of the irradiance that area light `light` gives the surface at
// sp (normal sp.n), from u in [0, 1)^2 mapped to the light by strategy:
// L cos_s / pdf (pdf per steradian), times the shadow ray's transmittance.
// Its mean over u is the irradiance E. origin: the shadow rays' start.
glm::vec3 sample_area_light(const Scene& scene, const RenderSettings& params, const AreaLight& light,
                            const SurfacePoint& sp, const glm::vec3& origin, const glm::vec2& u, LightStrategy strategy,
                            const Media& media, RayStats& stats);

}  // namespace rt
