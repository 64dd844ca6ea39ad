#include "integrators/direct_light.h"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <new>
#include <numbers>

#include <glm/geometric.hpp>

#include "base/platform.h"
#include "geometry/rect.h"
#include "geometry/sphere.h"
#include "integrators/vertex.h"
#include "math/offset.h"
#include "math/simd.h"
#include "sampling/sampler.h"

namespace rt {

glm::vec3 shadow_transmittance(const Scene& scene, const RenderSettings& params, const Ray& ray, float tmax,
                               const Media& media, RayStats& stats) {
    RT_COUNT(stats, shadow, 1);
    if (!params.transmissive_shadows) return scene.occluded(ray, tmax, stats) ? glm::vec3(0.0f) : glm::vec3(1.0f);
    const glm::vec3 target = ray.at(tmax);
    glm::vec3 t(1.0f);
    Ray r = ray;
    float left = tmax;
    Media in = media;
    for (int surfaces = 0; surfaces < max_passes; ++surfaces) {
        Hit hit;
        hit.t = left;
        const bool found = scene.intersect(r, hit, stats);
        if (glm::vec3 segment; absorbs(scene, in, hit.t < left ? hit.t : left, segment)) t *= segment;
        if (!found) return t;
        if (emitter(scene, hit) != Object::no_light) return glm::vec3(0.0f);  // emitters are opaque
        const SurfacePoint sp = scene.surface(r, hit);
        const Material& mat = scene.materials[sp.material];
        if (mat.kind != MaterialKind::Dielectric) return glm::vec3(0.0f);
        const float eta = mat.ior >= 1.0f ? 1.0f / mat.ior : mat.ior;  // from the less dense side
        t *= 1.0f - fresnel_dielectric(std::fabs(glm::dot(r.dir, sp.ns)), eta);
        if (std::max(t.x, std::max(t.y, t.z)) <= 0.0f) return glm::vec3(0.0f);
        if (sp.front)
            in.enter(sp.material, mat.priority);
        else
            in.leave(sp.material);
        r.origin = offset_origin(sp.p, -sp.n, sp.err);  // on, unbent, past the surface
        left = glm::dot(target - r.origin, r.dir);
        if (!(left > 0.0f)) return t;
        RT_COUNT(stats, shadow, 1);
    }
    return glm::vec3(0.0f);  // more than max_passes surfaces: treated as blocked
}

namespace {

// The light's area in double (a sphere's overflows float past radius 5e18).
double area_of(const AreaLight& l) {
    if (l.rect()) return double(l.rect()->area());
    const double r = double(l.sphere()->radius);
    return 4.0 * std::numbers::pi * r * r;
}

}  // namespace

LightView::LightView(const AreaLight& l, const glm::vec3& p, LightStrategy strategy)
    : light(l), area(strategy == LightStrategy::Area) {
    // Every sample would be its back (sample_light_view's cos_l < 0): skip the setup.
    unseen = l.rect() && !l.two_sided && l.rect()->behind(p);
    if (area || unseen) return;
    if (l.rect())
        ::new (&rect) SphericalRect(l.rect()->spherical(p));
    else
        ::new (&cone) SphereCone(l.sphere()->cone(p));
}

ShapeSample LightView::sample(const glm::vec2& u) const {
    if (light.rect()) return area ? light.rect()->sample_area(u) : light.rect()->sample_solid_angle(rect, u);
    return area ? light.sphere()->sample_area(u) : light.sphere()->sample_solid_angle(cone, u);
}

float LightView::pdf(const glm::vec3& p, const glm::vec3& q, const glm::vec3& nq) const {
    if (!area) {
        if (light.rect()) return !unseen && rect.solid_angle > 0.0 ? rect.pdf : 0.0f;
        return cone.outside ? cone.pdf : 0.0f;
    }
    const glm::vec3 to = q - p;
    const float d2 = glm::dot(to, to);
    const float per_area = light.rect() ? 1.0f / light.rect()->area() : 1.0f / light.sphere()->area();
    if (per_area >= FLT_MIN && d2 < INFINITY) {
        const float cos_l = std::fabs(glm::dot(nq, to)) / std::sqrt(d2);
        const float pdf = per_area * d2 / cos_l;
        return d2 > 0.0f && pdf < INFINITY ? pdf : 0.0f;
    }
    // In double where float fails: at a sphere light of radius 3e18 and more
    // 1 / area is below float's normal range (flushed to 0 in the render
    // threads), its area overflows past 5e18, the squared distance past 1.8e19.
    const glm::dvec3 dto = glm::dvec3(q) - glm::dvec3(p);
    const double dd2 = glm::dot(dto, dto);
    const double cos_l = std::fabs(glm::dot(glm::dvec3(nq), dto)) / std::sqrt(dd2);
    const float pdf = float(dd2 / (area_of(light) * cos_l));
    return dd2 > 0.0 && pdf < INFINITY ? pdf : 0.0f;
}

glm::vec3 sample_light_view(const Scene& scene, const RenderSettings& params, const LightView& view,
                            const SurfacePoint& sp, const glm::vec3& origin, const glm::vec2& u, const Media& media,
                            RayStats& stats, float* pdf_out, float* cos_out, glm::vec3* wi_out) {
    if (pdf_out) *pdf_out = 0.0f;
    if (view.unseen) return glm::vec3(0.0f);
    const ShapeSample s = view.sample(u);
    if (!(s.pdf > 0.0f) && !view.area) return glm::vec3(0.0f);
    const glm::vec3 to = s.p - sp.p;
    const float d2 = glm::dot(to, to);
    glm::vec3 wi;
    if (d2 < INFINITY) {
        if (!(d2 > 0.0f)) return glm::vec3(0.0f);
        wi = to / std::sqrt(d2);
    } else {  // in double past 1.8e19, where the squared distance overflows float
        const glm::dvec3 dto = glm::dvec3(s.p) - glm::dvec3(sp.p);
        wi = glm::vec3(dto / glm::length(dto));
    }
    const float cos_s = glm::dot(sp.ns, wi);
    if (cos_s <= 0.0f) return glm::vec3(0.0f);  // below the horizon
    const float cos_l = -glm::dot(s.n, wi);
    if (cos_l == 0.0f || (cos_l < 0.0f && !view.light.two_sided)) return glm::vec3(0.0f);  // its back
    // Per steradian. Area sampling's density comes from LightView::pdf
    // where float cannot hold it (1 / area below float's normal range, or
    // the squared distance overflowing): in double there.
    float pdf = s.pdf;
    if (view.area) pdf = s.pdf >= FLT_MIN && d2 < INFINITY ? s.pdf * d2 / std::fabs(cos_l) : view.pdf(sp.p, s.p, s.n);
    if (!(pdf < INFINITY)) return glm::vec3(0.0f);
    if (pdf_out) *pdf_out = pdf;
    if (cos_out) *cos_out = cos_s;
    if (wi_out) *wi_out = wi;
    Ray ray;
    float dist;
    if (!light_shadow_ray(origin, s, cos_l, ray, dist)) return glm::vec3(0.0f);
    const glm::vec3 t = shadow_transmittance(scene, params, ray, dist, media, stats);
    return t * scene.emitted(view.light, s.p) * (cos_s / pdf);
}

glm::vec3 sample_environment(const Scene& scene, const RenderSettings& params, const SurfacePoint& sp,
                             const glm::vec3& origin, const glm::vec2& u, const Media& media, RayStats& stats,
                             float* pdf_out, float* cos_out, glm::vec3* wi_out) {
    *pdf_out = 0.0f;
    glm::vec3 wi;
    float pdf = 0.0f;
    if (!scene.environment->sample(u, wi, pdf)) return glm::vec3(0.0f);
    const float cos_s = glm::dot(sp.ns, wi);
    if (cos_s <= 0.0f || !(glm::dot(sp.n, wi) > 0.0f)) return glm::vec3(0.0f);  // below the horizon
    *pdf_out = pdf;
    *cos_out = cos_s;
    *wi_out = wi;
    const Ray ray{origin, wi};
    glm::vec3 t;
    if (params.transmissive_shadows) {
        t = shadow_transmittance(scene, params, ray, 1e30f, media, stats);  // to infinity, in effect
    } else {
        RT_COUNT(stats, shadow, 1);
        t = scene.occluded(ray, INFINITY, stats) ? glm::vec3(0.0f) : glm::vec3(1.0f);
    }
    return t * scene.environment->radiance(wi) * (cos_s / pdf);
}

bool light_shadow_ray(const glm::vec3& origin, const ShapeSample& s, float cos_l, Ray& ray, float& tmax) {
    // To a point just off the light toward the receiver: the light's own
    // surface does not block its shadow ray; everything else does. The
    // target's step is a few ulps of its coordinates, and the ray's own
    // rounding (its direction, its length) moves its end by a few ulps of the
    // distance, which can be more: the ray stops short by 2^-18 of it.
    const glm::vec3 target = offset_origin(s.p, cos_l > 0.0f ? s.n : -s.n, s.err);
    const glm::vec3 path = target - origin;
    const float length = glm::length(path);
    if (!(length < INFINITY)) {  // in double past 1.8e19, where the squared length overflows float
        const glm::dvec3 dpath = glm::dvec3(target) - glm::dvec3(origin);
        const double dlength = glm::length(dpath);
        tmax = float(dlength * (1.0 - 0x1p-18));
        ray = {origin, glm::vec3(dpath / dlength)};
        return tmax > 0.0f && tmax < INFINITY;
    }
    tmax = length * (1.0f - 0x1p-18f);
    if (!(tmax > 0.0f)) return false;
    ray = {origin, path / length};
    return true;
}

namespace {

// The environment's share of direct_light() (before the albedo: E / pi),
// params.light_samples shadow rays from its importance sampling.
glm::vec3 environment_light(const Scene& scene, const RenderSettings& params, const SurfacePoint& sp,
                            const glm::vec3& origin, PathKey key, const Media& media, RayStats& stats) {
    const LightGrid grid(std::uint32_t(std::max(1, params.light_samples)), std::uint32_t(std::max(1, params.spp)),
                         params.sampler);
    const std::uint64_t pattern = hash(key.stream, 0x656e76ull);  // "env"
    glm::vec3 e(0.0f);
    for (std::uint32_t j = 0; j < grid.n; ++j) {
        float pdf = 0.0f, cos = 0.0f;
        glm::vec3 wi;
        e += sample_environment(scene, params, sp, origin, light_sample(grid, j, key.sample, pattern), media, stats,
                                &pdf, &cos, &wi);
    }
    return e / (std::numbers::pi_v<float> * float(grid.n));
}

// The area lights' and the environment's share of direct_light(), added to
// sum (the point lights'), in the order direct_light() adds it.
glm::vec3 add_area_lights(glm::vec3 sum, const Scene& scene, const RenderSettings& params, const SurfacePoint& sp,
                          const glm::vec3& origin, PathKey key, const Media& media, RayStats& stats) {
    if (scene.environment) sum += environment_light(scene, params, sp, origin, key, media, stats);
    if (scene.area_lights.empty()) return sum;
    const LightGrid grid(std::uint32_t(std::max(1, params.light_samples)), std::uint32_t(std::max(1, params.spp)),
                         params.sampler);
    for (std::size_t i = 0; i < scene.area_lights.size(); ++i) {
        const AreaLight& light = scene.area_lights[i];
        // A one-sided rectangle seen from behind gives nothing: no samples.
        if (light.rect() && !light.two_sided && !(glm::dot(sp.p - light.rect()->corner, light.rect()->normal) > 0.0f))
            continue;
        const std::uint64_t pattern = hash(key.stream, 0x6c69676874ull + i);  // "light"
        const LightView view(light, sp.p, params.light_strategy);
        glm::vec3 e(0.0f);
        for (std::uint32_t j = 0; j < grid.n; ++j)
            e += sample_light_view(scene, params, view, sp, origin, light_sample(grid, j, key.sample, pattern), media,
                                   stats);
        sum += e / (std::numbers::pi_v<float> * float(grid.n));
    }
    return sum;
}

// What point light `light` gives points p with shading normals n, N at a
// time (math/simd.h), in two steps so that one point can stop after the
// first. Step one: the squared distance d2 and the cosine at the point;
// the lanes lit (d2 > 0: a light on the surface itself lights nothing;
// cos > 0: Lambert's cosine clamps the back to 0, NaN included).
template <int N>
inline Mask<N> point_light_facing(const PointLight& light, const Vec3<N>& p, const Vec3<N>& n, Float<N>& d2,
                                  Float<N>& cos) {
    const Vec3<N> to = Vec3<N>(light.position) - p;
    d2 = dot(to, to);
    cos = dot(n, to / sqrt(d2));
    return (d2 > Float<N>(0.0f)) & (cos > Float<N>(0.0f));
}
// Step two: the shadow ray from origin (its direction and length) and the
// light's share before the surface's albedo, intensity cos / (pi d2).
template <int N>
inline void point_light_shadow(const PointLight& light, const Vec3<N>& origin, const Float<N>& d2, const Float<N>& cos,
                               Vec3<N>& dir, Float<N>& dist, Float<N>& scale) {
    const Vec3<N> to_light = Vec3<N>(light.position) - origin;
    dist = sqrt(dot(to_light, to_light));
    dir = to_light / dist;
    scale = Float<N>(light.intensity) * cos / (Float<N>(std::numbers::pi_v<float>) * d2);
}
// Both steps for one point: false (no shadow ray, exactly 0) when the light
// lies behind the surface or on it.
RT_ALWAYS_INLINE bool point_light_ray(const PointLight& light, const glm::vec3& p, const glm::vec3& n,
                                      const glm::vec3& origin, Ray& ray, float& dist, float& scale) {
    Float<1> d2, cos, length, share;
    if (!point_light_facing<1>(light, Vec3<1>(p), Vec3<1>(n), d2, cos).m) return false;
    Vec3<1> dir;
    point_light_shadow<1>(light, Vec3<1>(origin), d2, cos, dir, length, share);
    ray = {origin, dir.lane(0)};
    dist = length.v;
    scale = share.v;
    return true;
}

}  // namespace

glm::vec3 point_light_term(const Scene& scene, const RenderSettings& params, const PointLight& light,
                           const SurfacePoint& sp, const glm::vec3& origin, const Media& media, RayStats& stats) {
    Ray ray;
    float dist;
    float scale;
    if (!point_light_ray(light, sp.p, sp.ns, origin, ray, dist, scale)) return glm::vec3(0.0f);
    const glm::vec3 t = shadow_transmittance(scene, params, ray, dist, media, stats);
    if (t == glm::vec3(0.0f)) return glm::vec3(0.0f);
    return t * light.color * scale;
}

glm::vec3 direct_light(const Scene& scene, const RenderSettings& params, const SurfacePoint& sp, PathKey key,
                       const Media& media, RayStats& stats) {
    glm::vec3 sum(0.0f);
    const glm::vec3 origin = offset_origin(sp.p, sp.n, sp.err);
    for (const PointLight& light : scene.point_lights)
        sum += point_light_term(scene, params, light, sp, origin, media, stats);
    return add_area_lights(sum, scene, params, sp, origin, key, media, stats);
}

void direct_light_packet(const Scene& scene, const RenderSettings& params, const SurfacePoint* sp, const PathKey* keys,
                         unsigned lanes, glm::vec3* out, RayStats& stats) {
    if (params.transmissive_shadows) {  // shadow rays that pass glass go one by one
        for (unsigned m = lanes; m; m &= m - 1) {
            const int k = std::countr_zero(m);
            out[k] = direct_light(scene, params, sp[k], keys[k], Media{}, stats);
        }
        return;
    }
    constexpr int W = packet_width;
    glm::vec3 sum[W], origin[W];
    const int first = std::countr_zero(lanes);
    for (int k = 0; k < W; ++k) {  // lanes not used copy one that is: never read, never garbage
        sum[k] = glm::vec3(0.0f);
        origin[k] = offset_origin(sp[(lanes >> k) & 1u ? k : first].p, sp[(lanes >> k) & 1u ? k : first].n,
                                  sp[(lanes >> k) & 1u ? k : first].err);
    }
    const Vec3<W> P = Vec3<W>::from([&](int k) { return sp[(lanes >> k) & 1u ? k : first].p; });
    const Vec3<W> Ns = Vec3<W>::from([&](int k) { return sp[(lanes >> k) & 1u ? k : first].ns; });
    const Vec3<W> O = Vec3<W>::from([&](int k) { return origin[k]; });
    for (const PointLight& light : scene.point_lights) {
        Ray rays[W];
        float dist[W], scale[W];
        // point_light_ray() on all lanes at once.
        Float<W> d2, cos, dist4, scale4;
        const unsigned cast = lanes & point_light_facing<W>(light, P, Ns, d2, cos).bits();
        Vec3<W> dir;
        point_light_shadow<W>(light, O, d2, cos, dir, dist4, scale4);
        float dx[W], dy[W], dz[W];
        dir.x.store(dx);
        dir.y.store(dy);
        dir.z.store(dz);
        dist4.store(dist);
        scale4.store(scale);
        for (int k = 0; k < W; ++k) rays[k] = {origin[k], {dx[k], dy[k], dz[k]}};
        if (cast == 0) continue;
        RT_COUNT(stats, shadow, lane_count(cast));
        const unsigned blocked = scene.occluded_packet(rays, dist, cast, stats);
        // As direct_light() computes it, with t = 1 for a ray nothing blocks.
        for (unsigned m = cast & ~blocked; m; m &= m - 1) {
            const int k = std::countr_zero(m);
            sum[k] += glm::vec3(1.0f) * light.color * scale[k];
        }
    }
    for (unsigned m = lanes; m; m &= m - 1) {
        const int k = std::countr_zero(m);
        out[k] = add_area_lights(sum[k], scene, params, sp[k], origin[k], keys[k], Media{}, stats);
    }
}

}  // namespace rt
