#pragma once
// Direct light at a diffuse surface point: point lights exactly, area lights
// by stratified shadow samples, and shadow rays that glass either blocks or,
// with RenderSettings::transmissive_shadows, attenuates.
#include <cstdint>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "base/stats.h"
#include "geometry/hit.h"
#include "geometry/rect.h"
#include "geometry/sphere.h"
#include "integrators/dielectric.h"
#include "sampling/sampler.h"
#include "scene/scene.h"
#include "scene/settings.h"

namespace rt {

// The fraction of light that arrives along ray over (0, tmax): 0 or 1 when
// glass blocks like any object; with params.transmissive_shadows each glass
// surface passed multiplies it by 1 - R (R for incidence from the less dense
// side at the angle the straight ray makes with the normal: no total
// internal reflection, no bending; the usual approximation), and each segment
// inside a medium by its Beer-Lambert absorption. media: where ray starts.
glm::vec3 shadow_transmittance(const Scene& scene, const RenderSettings& params, const Ray& ray, float tmax,
                               const Media& media, RayStats& stats);

// An area light as one shading point p sees it: the strategy's setup
// (spherical rectangle, cone) done once, then sampled light_samples times.
struct LightView {
    const AreaLight& light;
    bool area;            // area strategy (no setup)
    bool unseen = false;  // a one-sided rect seen from behind (Rect::behind): no setup, every sample gives 0
    // The solid-angle setup, the one the light's shape needs, constructed
    // only then (not for area sampling or unseen lights): these are about
    // 360 bytes, and zeroing both for every shading point measured 3 % of
    // the path tracer's time on scenes/cornell.toml.
    union {
        SphericalRect rect;  // solid angle, Rect
        SphereCone cone;     // solid angle, Sphere
    };

    LightView(const AreaLight& l, const glm::vec3& p, LightStrategy strategy);
    // u in [0, 1)^2 to a point on the light and its density (ShapeSample).
    ShapeSample sample(const glm::vec2& u) const;
    // The density per steradian, seen from p (the constructor's), with which
    // sample() picks the direction toward q, a point of the light with
    // outward normal nq (0 where it never does): what multiple importance
    // sampling weighs a ray that found q by other means against.
    float pdf(const glm::vec3& p, const glm::vec3& q, const glm::vec3& nq) const;
};

// One light sample of a view: the light's radiance L toward sp times
// cos_s / pdf (pdf per steradian, cos_s the cosine at sp.ns; written to *pdf
// and *cos_s when given, pdf 0 for no sample; the unit direction toward the
// sample to *wi) times the shadow ray's transmittance from origin. Its mean
// over u is the irradiance.
// direct_light() and the path tracer use it.
glm::vec3 sample_light_view(const Scene& scene, const RenderSettings& params, const LightView& view,
                            const SurfacePoint& sp, const glm::vec3& origin, const glm::vec2& u, const Media& media,
                            RayStats& stats, float* pdf = nullptr, float* cos_s = nullptr, glm::vec3* wi = nullptr);

// One sample of the environment light (Scene::environment, which must be set)
// at sp: its radiance along the sampled direction times cos_s / pdf times the
// shadow ray's transmittance (to infinity) from origin; *pdf (0 for no
// sample), *cos_s and *wi as sample_light_view's. Its mean is the irradiance.
glm::vec3 sample_environment(const Scene& scene, const RenderSettings& params, const SurfacePoint& sp,
                             const glm::vec3& origin, const glm::vec2& u, const Media& media, RayStats& stats,
                             float* pdf, float* cos_s, glm::vec3* wi);

// The shadow ray from origin (a shading point's, offset) to light sample s,
// whose outward normal s.n meets the direction toward the receiver at
// cos_l = -dot(s.n, s.p - p): it ends just off the light's surface on the
// receiver's side, stopping short by 2^-18 of its length. False (no ray)
// when that length is 0.
bool light_shadow_ray(const glm::vec3& origin, const ShapeSample& s, float cos_l, Ray& ray, float& tmax);

// What point light `light` gives the diffuse surface at sp before its albedo
// (intensity colour max(0, cos) / (pi d^2), times the shadow ray's
// transmittance from origin): exactly 0, with no shadow ray, from behind.
glm::vec3 point_light_term(const Scene& scene, const RenderSettings& params, const PointLight& light,
                           const SurfacePoint& sp, const glm::vec3& origin, const Media& media, RayStats& stats);

// What the lights give a diffuse surface at sp, before its albedo: E / pi,
// the environment's (when set) by params.light_samples samples of it,
// E the irradiance. Point lights: the sum over unoccluded lights of
// intensity * color * max(0, cos) / d^2 (a light behind the surface adds
// exactly 0 and casts no shadow ray). Area lights: params.light_samples
// samples each, stratified over the light for this shading point and, with
// the other camera samples of the pixel (key.sample of params.spp), for the
// pixel (light_sample in sampler.h); the pattern from key.stream and the
// light's index, so lights, bounces and pixels are decorrelated.
glm::vec3 direct_light(const Scene& scene, const RenderSettings& params, const SurfacePoint& sp, PathKey key,
                       const Media& media, RayStats& stats);
// direct_light() at up to packet_width (math/simd.h) surface points in vacuum (lane k: sp[k],
// keys[k], used when bit k of lanes is set; out[k] receives it): each point
// light's opaque shadow rays from all of them are one packet
// (Scene::occluded_packet). Bit for bit one call of direct_light() per lane.
void direct_light_packet(const Scene& scene, const RenderSettings& params, const SurfacePoint* sp, const PathKey* keys,
                         unsigned lanes, glm::vec3* out, RayStats& stats);

}  // namespace rt
