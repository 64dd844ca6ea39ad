#pragma once
// Unidirectional path tracing beside Whitted (integrators/whitted.h): a camera path
// bounces off diffuse surfaces too (cosine-weighted), so light reaches
// ceilings and bleeds colour. At each diffuse vertex light_samples light
// samples (next-event estimation: a light chosen in proportion to its power,
// the choice's probability in every density; point lights exactly, area
// lights by the sampling strategy of RenderSettings::light_strategy); an area
// light that a bounce ray hits instead counts with the power heuristic's
// weight against those light samples (multiple importance sampling, Veach
// 1997, with their count in the weights). Mirrors and glass are delta
// surfaces: glass reflects or refracts by a Fresnel-weighted choice (one
// path, not Whitted's split). Russian roulette from bounce roulette_from on,
// survival min(0.95, the throughput's largest component), and only below
// throughput 1 (a white furnace never fires it); max_bounces bounds a path.
// The light sampling, Fresnel, media and BVH queries are Whitted's own
// functions (integrators/direct_light.h, integrators/dielectric.h). Every random number comes from (pixel, sample,
// bounce) through the scene's sampler (light_sample in sampler.h), so images are the same for any thread count, tile
// order and structure.
#include <cstdint>

#include <glm/vec3.hpp>

#include "integrators/dielectric.h"  // Media
#include "integrators/integrator.h"
#include "integrators/light_picker.h"

namespace rt {

struct PathDebug;  // integrators/testing.h

// How emitters reached from diffuse vertices count: both strategies weighted
// (the renderer's), light samples alone (bounce rays that hit a light add
// nothing), or bounce rays alone (no samples of area lights; point lights,
// which bounce rays never hit, are still sampled). The tests choose the
// other two (integrators/testing.h).
enum class PathSampling : std::uint8_t { Mis, LightOnly, BounceOnly };

class PathTracer final : public Integrator {
public:
    PathTracer(const Scene& scene, const RenderSettings& params);
    // Each ray alone: paths are incoherent after their first hit.
    void radiance(const Ray* rays, const PathKey* keys, int count, glm::vec3* out, RayStats& stats) const override;
    // The radiance along camera ray ray (key: its pixel's stream and sample).
    glm::vec3 trace(const Ray& ray, PathKey key, RayStats& stats) const { return trace(ray, key, stats, nullptr); }

private:
    friend glm::vec3 trace_path_debug(const PathTracer&, const Ray&, PathKey, RayStats&, PathDebug&);
    glm::vec3 trace(const Ray& ray, PathKey key, RayStats& stats, PathDebug* debug) const;
    // The sum of the light samples at vertex sp, each its light's estimate
    // divided by its choice's probability, weighed by lobe (path.cpp: at a
    // diffuse vertex the irradiance, whose mean over the samples the caller
    // turns into radiance; at a rough one the reflected radiance itself);
    // last: no bounce ray follows, so the light samples count in full.
    template <class Lobe>
    glm::vec3 light_samples(const SurfacePoint& sp, const Media& media, PathKey key, int bounce, bool last,
                            PathSampling sampling, RayStats& stats, const Lobe& lobe) const;
    // The weight of area light `light`, met at p (normal n) by the bounce ray
    // that left from with density from_pdf, against its light samples.
    float bounce_weight(std::uint32_t light, const glm::vec3& from, float from_pdf, const glm::vec3& p,
                        const glm::vec3& n, PathSampling sampling) const;

    const Scene& scene_;
    const RenderSettings params_;
    const LightPicker lights_;          // which light each light sample goes to
    const LightGrid light_grid_, one_;  // light_samples and 1 sample per vertex, over the pixel's spp
};

}  // namespace rt
