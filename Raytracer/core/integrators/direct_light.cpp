#include "integrators/direct_light.h"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "math/offset.h"
#include "geometry/rect.h"
#include "sampling/sampler.h"
#include "geometry/sphere.h"

namespace rt {

glm::vec3 shadow_transmittance(const Scene& scene, const RenderParams& params, const Ray& ray, float tmax,
                               const Media& media, RayStats& stats) {
    RT_COUNT(stats, shadow, 1);
    if (!params.transmissive_shadows) return scene.occluded(ray, tmax, stats) ? glm::vec3(0.0f) : glm::vec3(1.0f);
    const glm::vec3 target = ray.at(tmax);
    glm::vec3 t(1.0f);
    Ray r = ray;
    float left = tmax;
    Media in = media;
    for (int surfaces = 0; surfaces < 64; ++surfaces) {
        Hit hit;
        hit.t = left;
        const bool found = scene.intersect(r, hit, stats);
        const int m = in.current();
        if (m >= 0) t *= transmittance(scene.materials[std::size_t(m)].absorption, hit.t < left ? hit.t : left);
        if (!found) return t;
        if (scene.objects()[hit.object]->light != Object::no_light) return glm::vec3(0.0f);  // emitters are opaque
        const SurfacePoint sp = scene.surface(r, hit);
        const Material& mat = scene.materials[sp.material];
        if (mat.kind != MaterialKind::Dielectric) return glm::vec3(0.0f);
        const float eta = mat.ior >= 1.0f ? 1.0f / mat.ior : mat.ior;  // from the less dense side
        t *= 1.0f - fresnel_dielectric(std::fabs(glm::dot(r.dir, sp.ns)), eta);
        if (std::max(t.x, std::max(t.y, t.z)) <= 0.0f) return glm::vec3(0.0f);
        if (sp.front) in.enter(sp.material, mat.priority);
        else in.leave(sp.material);
        r.origin = offset_origin(sp.p, -sp.n, sp.err);  // on, unbent, past the surface
        left = glm::dot(target - r.origin, r.dir);
        if (!(left > 0.0f)) return t;
        RT_COUNT(stats, shadow, 1);
    }
    return glm::vec3(0.0f);  // more than 64 surfaces: treated as blocked
}

namespace {

// The light's area in double (a sphere's overflows float past radius 5e18).
double area_of(const AreaLight& l) {
    if (l.type == LightType::Rect) return double(l.rect->area());
    const double r = double(l.sphere->radius);
    return 4.0 * std::numbers::pi * r * r;
}

}  // namespace

LightView::LightView(const AreaLight& l, const glm::vec3& p, LightStrategy strategy)
    : light(l), area(strategy == LightStrategy::Area) {
    if (area) return;
    if (l.type == LightType::Rect) rect = l.rect->spherical(p);
    else cone = l.sphere->cone(p);
}

ShapeSample LightView::sample(const glm::vec2& u) const {
    if (light.type == LightType::Rect) return area ? light.rect->sample_area(u) : light.rect->sample_solid_angle(rect, u);
    return area ? light.sphere->sample_area(u) : light.sphere->sample_solid_angle(cone, u);
}

float LightView::pdf(const glm::vec3& p, const glm::vec3& q, const glm::vec3& nq) const {
    if (!area) {
        if (light.type == LightType::Rect) return rect.solid_angle > 0.0 ? float(1.0 / rect.solid_angle) : 0.0f;
        return cone.outside ? cone.pdf : 0.0f;
    }
    const glm::vec3 to = q - p;
    const float d2 = glm::dot(to, to);
    const float per_area = light.type == LightType::Rect ? 1.0f / light.rect->area() : 1.0f / light.sphere->area();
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

glm::vec3 sample_light_view(const Scene& scene, const RenderParams& params, const LightView& view, const SurfacePoint& sp,
                            const glm::vec3& origin, const glm::vec2& u, const Media& media, RayStats& stats, float* pdf_out,
                            float* cos_out) {
    if (pdf_out) *pdf_out = 0.0f;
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
    Ray ray;
    float dist;
    if (!light_shadow_ray(origin, s, cos_l, ray, dist)) return glm::vec3(0.0f);
    const glm::vec3 t = shadow_transmittance(scene, params, ray, dist, media, stats);
    return t * view.light.radiance * (cos_s / pdf);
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

// The area lights' share of direct_light(), added to sum (the point lights'),
// in the order direct_light() adds it.
glm::vec3 add_area_lights(glm::vec3 sum, const Scene& scene, const RenderParams& params, const SurfacePoint& sp,
                          const glm::vec3& origin, PathKey key, const Media& media, RayStats& stats) {
    if (scene.area_lights.empty()) return sum;
    const LightGrid grid(std::uint32_t(std::max(1, params.light_samples)), std::uint32_t(std::max(1, params.spp)), params.sampler);
    for (std::size_t i = 0; i < scene.area_lights.size(); ++i) {
        const AreaLight& light = scene.area_lights[i];
        // A one-sided rectangle seen from behind gives nothing: no samples.
        if (light.type == LightType::Rect && !light.two_sided && !(glm::dot(sp.p - light.rect->corner, light.rect->normal) > 0.0f))
            continue;
        const std::uint64_t pattern = hash(key.stream, 0x6c69676874ull + i);  // "light"
        const LightView view(light, sp.p, params.light_strategy);
        glm::vec3 e(0.0f);
        for (std::uint32_t j = 0; j < grid.n; ++j)
            e += sample_light_view(scene, params, view, sp, origin, light_sample(grid, j, key.sample, pattern), media, stats);
        sum += e / (std::numbers::pi_v<float> * float(grid.n));
    }
    return sum;
}

// A point light's shadow ray from origin (a surface at p, normal n), and
// the factor of its colour that the light gives if nothing blocks it
// (intensity cos / (pi d^2)); false when the light lies behind the surface
// (or on it): no shadow ray, exactly 0.
bool point_light_ray(const PointLight& light, const glm::vec3& p, const glm::vec3& n, const glm::vec3& origin, Ray& ray,
                     float& dist, float& scale) {
    const glm::vec3 to = light.position - p;
    const float d2 = glm::dot(to, to);
    if (!(d2 > 0.0f)) return false;  // a light on the surface itself lights nothing
    const glm::vec3 wi = to / std::sqrt(d2);
    const float cos = glm::dot(n, wi);
    if (cos <= 0.0f) return false;  // light behind the surface: Lambert's cosine clamps to 0
    const glm::vec3 to_light = light.position - origin;
    dist = glm::length(to_light);
    ray = {origin, to_light / dist};
    scale = light.intensity * cos / (std::numbers::pi_v<float> * d2);
    return true;
}

}  // namespace

glm::vec3 point_light_term(const Scene& scene, const RenderParams& params, const PointLight& light, const SurfacePoint& sp,
                           const glm::vec3& origin, const Media& media, RayStats& stats) {
    Ray ray;
    float dist;
    float scale;
    if (!point_light_ray(light, sp.p, sp.ns, origin, ray, dist, scale)) return glm::vec3(0.0f);
    const glm::vec3 t = shadow_transmittance(scene, params, ray, dist, media, stats);
    if (t == glm::vec3(0.0f)) return glm::vec3(0.0f);
    return t * light.color * scale;
}

glm::vec3 direct_light(const Scene& scene, const RenderParams& params, const SurfacePoint& sp, PathKey key,
                       const Media& media, RayStats& stats) {
    glm::vec3 sum(0.0f);
    const glm::vec3 origin = offset_origin(sp.p, sp.n, sp.err);
    for (const PointLight& light : scene.lights) sum += point_light_term(scene, params, light, sp, origin, media, stats);
    return add_area_lights(sum, scene, params, sp, origin, key, media, stats);
}

void direct_light4(const Scene& scene, const RenderParams& params, const SurfacePoint* sp, const PathKey* keys,
                   unsigned lanes, glm::vec3* out, RayStats& stats) {
    if (params.transmissive_shadows) {  // shadow rays that pass glass go one by one
        for (unsigned m = lanes; m; m &= m - 1) {
            const int k = std::countr_zero(m);
            out[k] = direct_light(scene, params, sp[k], keys[k], Media{}, stats);
        }
        return;
    }
    glm::vec3 sum[4], origin[4];
    const int first = std::countr_zero(lanes);
    for (int k = 0; k < 4; ++k) {  // lanes not used copy one that is: never read, never garbage
        sum[k] = glm::vec3(0.0f);
        origin[k] = offset_origin(sp[(lanes >> k) & 1u ? k : first].p, sp[(lanes >> k) & 1u ? k : first].n, sp[(lanes >> k) & 1u ? k : first].err);
    }
#if RT_SSE
    __m128 P[3], N[3], O[3];  // the lanes' points, normals and shadow-ray origins by component
    for (int a = 0; a < 3; ++a) {
        const SurfacePoint* q[4];
        for (int k = 0; k < 4; ++k) q[k] = &sp[(lanes >> k) & 1u ? k : first];
        P[a] = _mm_setr_ps(q[0]->p[a], q[1]->p[a], q[2]->p[a], q[3]->p[a]);
        N[a] = _mm_setr_ps(q[0]->ns[a], q[1]->ns[a], q[2]->ns[a], q[3]->ns[a]);
        O[a] = _mm_setr_ps(origin[0][a], origin[1][a], origin[2][a], origin[3][a]);
    }
#endif
    for (const PointLight& light : scene.lights) {
        Ray rays[4];
        float dist[4] = {0.0f, 0.0f, 0.0f, 0.0f}, scale[4];
        unsigned cast = 0;
#if RT_SSE
        // point_light_ray() on the four lanes at once: the same operations
        // in the same order (sqrt and division are exactly rounded in SSE).
        const __m128 lx = _mm_set1_ps(light.position.x), ly = _mm_set1_ps(light.position.y), lz = _mm_set1_ps(light.position.z);
        const __m128 tx = _mm_sub_ps(lx, P[0]), ty = _mm_sub_ps(ly, P[1]), tz = _mm_sub_ps(lz, P[2]);
        const __m128 d2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(tx, tx), _mm_mul_ps(ty, ty)), _mm_mul_ps(tz, tz));
        const __m128 len = _mm_sqrt_ps(d2);
        const __m128 cos = _mm_add_ps(_mm_add_ps(_mm_mul_ps(N[0], _mm_div_ps(tx, len)), _mm_mul_ps(N[1], _mm_div_ps(ty, len))),
                                      _mm_mul_ps(N[2], _mm_div_ps(tz, len)));
        const __m128 ux = _mm_sub_ps(lx, O[0]), uy = _mm_sub_ps(ly, O[1]), uz = _mm_sub_ps(lz, O[2]);
        const __m128 dist4 = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(ux, ux), _mm_mul_ps(uy, uy)), _mm_mul_ps(uz, uz)));
        const __m128 scale4 = _mm_div_ps(_mm_mul_ps(_mm_set1_ps(light.intensity), cos),
                                         _mm_mul_ps(_mm_set1_ps(std::numbers::pi_v<float>), d2));
        cast = lanes & unsigned(_mm_movemask_ps(_mm_and_ps(_mm_cmpgt_ps(d2, _mm_setzero_ps()), _mm_cmpgt_ps(cos, _mm_setzero_ps()))));
        alignas(16) float dx[4], dy[4], dz[4];
        _mm_store_ps(dx, _mm_div_ps(ux, dist4));
        _mm_store_ps(dy, _mm_div_ps(uy, dist4));
        _mm_store_ps(dz, _mm_div_ps(uz, dist4));
        _mm_storeu_ps(dist, dist4);
        _mm_storeu_ps(scale, scale4);
        for (int k = 0; k < 4; ++k) rays[k] = {origin[k], {dx[k], dy[k], dz[k]}};
#else
        for (unsigned m = lanes; m; m &= m - 1) {
            const int k = std::countr_zero(m);
            if (point_light_ray(light, sp[k].p, sp[k].ns, origin[k], rays[k], dist[k], scale[k])) cast |= 1u << k;
        }
#endif
        if (cast == 0) continue;
        RT_COUNT(stats, shadow, lane_count(cast));
        const unsigned blocked = scene.occluded4(rays, dist, cast, stats);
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
