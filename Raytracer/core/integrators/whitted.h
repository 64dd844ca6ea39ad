#pragma once
// Whitted-style light transport (Whitted 1980): at a diffuse surface the
// direct light of every light (integrators/direct_light.h), at a mirror its
// reflection, at glass both the reflected and the refracted ray weighted by
// Fresnel's R and 1 - R; no random choice anywhere but the light samples,
// so its only noise is theirs (and, at a rough conductor, the one reflected
// ray's that each camera sample draws).
#include <atomic>

#include <glm/vec3.hpp>

#include "integrators/dielectric.h"
#include "integrators/integrator.h"

namespace rt {

class Whitted final : public Integrator {
public:
    // cancel, when given, is polled at every mirror and glass branch: with
    // min_weight 0 a Whitted tree can hold 2^max_depth branches, and one
    // pixel would otherwise not return before the user gave up.
    Whitted(const Scene& scene, const RenderSettings& params, const std::atomic<bool>* cancel = nullptr)
        : scene_(scene), params_(params), cancel_(cancel) {}

    // Up to four camera rays: their first hits are one packet
    // (Scene::intersect_packet), and so are the shadow rays toward each point
    // light from those that land on diffuse surfaces; the rest continue one
    // by one. out[k] is trace(rays[k], keys[k], stats), bit for bit.
    void radiance(const Ray* rays, const PathKey* keys, int count, glm::vec3* out, RayStats& stats) const override;

    // Radiance arriving along ray. depth: bounces taken before this ray
    // (mirror and glass together, up to params.max_depth); weight: the share
    // of its pixel this ray carries (branches below params.min_weight are
    // not traced); media: what the ray travels in; key: the path's random
    // stream (each branch hashes its own; see PathKey).
    glm::vec3 trace(const Ray& ray, int depth, float weight, const Media& media, PathKey key, RayStats& stats) const {
        return trace_from(ray, depth, weight, media, key, stats, nullptr);
    }
    // A camera ray's radiance: depth 0, weight 1, in vacuum.
    glm::vec3 trace(const Ray& ray, PathKey key, RayStats& stats) const {
        return trace(ray, 0, 1.0f, Media{}, key, stats);
    }

private:
    // trace(), and when first is given, the first intersection of ray
    // already made (a miss when !first->found()).
    glm::vec3 trace_from(const Ray& ray, int depth, float weight, const Media& media, PathKey key, RayStats& stats,
                         const Hit* first) const;
    // A rough conductor (integrators/ggx.h; tint its colour at the hit) at sp, met by ray: the point
    // lights' highlights and one reflected ray drawn from the visible normals
    // with its weight F G2 / G1 (distribution ray tracing, Cook et al. 1984):
    // its noise falls as the pixel's samples grow.
    glm::vec3 rough_reflection(const Ray& ray, const SurfacePoint& sp, float roughness, const glm::vec3& tint,
                               int depth, float weight, const Media& media, PathKey key, RayStats& stats) const;
    // Rough glass (integrators/ggx.h) at sp, crossing c: the point lights'
    // highlights on the ray's side and one reflected or refracted ray, chosen
    // by the facet's Fresnel reflectance, with its weight G2 / G1.
    glm::vec3 rough_glass(const Ray& ray, const SurfacePoint& sp, float roughness, const Crossing& c, int depth,
                          float weight, const Media& media, PathKey key, RayStats& stats) const;
    bool cancelled() const { return cancel_ && cancel_->load(std::memory_order_relaxed); }

    const Scene& scene_;
    const RenderSettings params_;
    const std::atomic<bool>* cancel_;
};

}  // namespace rt
