#include "integrators/whitted.h"

#include <algorithm>

#include <glm/geometric.hpp>

#include "base/check.h"
#include "integrators/direct_light.h"
#include "integrators/ggx.h"
#include "integrators/vertex.h"
#include "math/offset.h"

namespace rt {

glm::vec3 Whitted::trace_from(const Ray& ray_in, int depth, float weight, const Media& media_in, PathKey key,
                              RayStats& stats, const Hit* first) const {
    const Scene& scene = scene_;
    const RenderSettings& params = params_;
    Ray ray = ray_in;
    Media media = media_in;
    glm::vec3 through(1.0f);  // absorption of the media passed so far
    int passes = 0;
    Vertex v;
    const SurfacePoint& sp = v.sp;
    switch (next_vertex(scene, ray, media, through, &weight, passes, stats, v, first)) {
        case Vertex::Kind::Miss:
            return through * scene.sky(ray.dir);
        case Vertex::Kind::Lost:
            return glm::vec3(0.0f);
        case Vertex::Kind::Emitter: {  // emits from its front (both sides when two-sided)
            const AreaLight& l = scene.area_lights[v.light];
            return sp.front || l.two_sided ? through * scene.emitted(l, sp.p) : glm::vec3(0.0f);
        }
        case Vertex::Kind::Surface:
            break;
    }
    const Material& m = scene.materials[sp.material];
    const glm::vec3 color = m.kind == MaterialKind::Dielectric ? m.color : scene.color(m, v.hit, sp);
    switch (m.kind) {
        case MaterialKind::Diffuse:
            return through * color * direct_light(scene, params, sp, key, media, stats);
        case MaterialKind::Reflective: {
            if (m.roughness > 0.0f)
                return through * rough_reflection(ray, sp, m.roughness, color, depth, weight, media, key, stats);
            if (depth >= params.max_depth || cancelled()) return glm::vec3(0.0f);
            const float w = weight * std::max(color.x, std::max(color.y, color.z));
            if (w < params.min_weight) return glm::vec3(0.0f);
            RT_COUNT(stats, reflection, 1);
            const Ray r{offset_origin(sp.p, sp.n, sp.err), glm::reflect(ray.dir, sp.ns)};
            return through * color * trace(r, depth + 1, w, media, key.branch(1), stats);
        }
        case MaterialKind::Dielectric: {
            if (m.roughness > 0.0f)
                return through * rough_glass(ray, sp, m.roughness, v.crossing, depth, weight, media, key, stats);
            if (depth >= params.max_depth || cancelled()) return glm::vec3(0.0f);
            // Whitted's split: both rays, weighted by R and 1 - R; no random choice.
            const Crossing& c = v.crossing;
            const float cos_i = -glm::dot(ray.dir, sp.ns);
            const float eta = c.n1 / c.n2;
            const float R = fresnel_dielectric(cos_i, eta);
            glm::vec3 sum(0.0f);
            if (weight * R >= params.min_weight) {
                RT_COUNT(stats, reflection, 1);
                const Ray r{offset_origin(sp.p, sp.n, sp.err), glm::reflect(ray.dir, sp.ns)};
                sum += R * trace(r, depth + 1, weight * R, media, key.branch(1), stats);
            }
            glm::vec3 dir;
            if (R < 1.0f && weight * (1.0f - R) >= params.min_weight && refract(ray.dir, sp.ns, eta, dir)) {
                RT_COUNT(stats, refraction, 1);
                const Ray t{offset_origin(sp.p, -sp.n, sp.err), dir};
                sum += (1.0f - R) * trace(t, depth + 1, weight * (1.0f - R), c.after, key.branch(2), stats);
            }
            return through * sum;
        }
    }
    return glm::vec3(0.0f);
}

glm::vec3 Whitted::rough_reflection(const Ray& ray, const SurfacePoint& sp, float roughness, const glm::vec3& tint,
                                    int depth, float weight, const Media& media, PathKey key, RayStats& stats) const {
    const Scene& scene = scene_;
    const RenderSettings& params = params_;
    const ggx::Local frame(sp.ns);
    const glm::vec3 wo = frame.to(-ray.dir);
    if (!(wo.z > 0.0f)) return glm::vec3(0.0f);  // a smooth mesh's shading normal facing away
    const float alpha = ggx::alpha_of(roughness);
    const glm::vec3 origin = offset_origin(sp.p, sp.n, sp.err);
    // Point lights, which no sampled ray can hit, by their shadow rays:
    // intensity x cos / d^2 (point_light_term's pi d^2 undone) x the BRDF.
    glm::vec3 sum(0.0f);
    for (const PointLight& l : scene.point_lights) {
        const glm::vec3 term = point_light_term(scene, params, l, sp, origin, media, stats);
        if (term != glm::vec3(0.0f))
            sum += term * ggx::pi * ggx::conductor_f(wo, frame.to(glm::normalize(l.position - sp.p)), alpha, tint);
    }
    if (depth >= params.max_depth || cancelled()) return sum;
    // Everything else along one direction drawn from the visible normals,
    // stratified over the pixel's camera samples (Cook et al. 1984).
    const LightGrid one(1, std::uint32_t(std::max(1, params.spp)), params.sampler);
    ggx::Sampled b;
    if (!ggx::conductor_sample(wo, alpha, tint,
                               light_sample(one, 0, key.sample, hash(key.stream, 0x726f756768ull)),  // "rough"
                               b))
        return sum;
    const glm::vec3 wi = frame.from(b.wi);
    const float w = weight * std::max(b.weight.x, std::max(b.weight.y, b.weight.z));
    if (!(glm::dot(wi, sp.n) > 0.0f) || w < params.min_weight) return sum;
    RT_COUNT(stats, reflection, 1);
    return sum + b.weight * trace(Ray{origin, wi}, depth + 1, w, media, key.branch(1), stats);
}

glm::vec3 Whitted::rough_glass(const Ray& ray, const SurfacePoint& sp, float roughness, const Crossing& c, int depth,
                               float weight, const Media& media, PathKey key, RayStats& stats) const {
    const Scene& scene = scene_;
    const RenderSettings& params = params_;
    const ggx::Local frame(sp.ns);
    const glm::vec3 wo = frame.to(-ray.dir);
    if (!(wo.z > 0.0f)) return glm::vec3(0.0f);
    const float alpha = ggx::alpha_of(roughness), eta = c.n1 / c.n2;
    const glm::vec3 origin = offset_origin(sp.p, sp.n, sp.err);
    glm::vec3 sum(0.0f);  // the point lights on the ray's side, as at a rough conductor
    for (const PointLight& l : scene.point_lights) {
        const glm::vec3 term = point_light_term(scene, params, l, sp, origin, media, stats);
        if (term != glm::vec3(0.0f))
            sum += term * ggx::pi * ggx::dielectric_f(wo, frame.to(glm::normalize(l.position - sp.p)), alpha, eta);
    }
    if (depth >= params.max_depth || cancelled()) return sum;
    // One reflected or refracted ray, the choice and the facet from the
    // pixel's patterns: Whitted's split becomes one branch per camera sample.
    const LightGrid one(1, std::uint32_t(std::max(1, params.spp)), params.sampler);
    const glm::vec2 u = light_sample(one, 0, key.sample, hash(key.stream, 0x726f756768ull));       // "rough"
    const float choice = light_sample(one, 0, key.sample, hash(key.stream, 0x63686f696365ull)).x;  // "choice"
    ggx::DielectricSampled b;
    if (!ggx::dielectric_sample(wo, alpha, eta, u, choice, b)) return sum;
    const glm::vec3 wi = frame.from(b.wi);
    const float w = weight * b.weight;
    if (b.reflected != (glm::dot(wi, sp.n) > 0.0f) || w < params.min_weight) return sum;
    if (b.reflected) {
        RT_COUNT(stats, reflection, 1);
        return sum + b.weight * trace(Ray{origin, wi}, depth + 1, w, media, key.branch(1), stats);
    }
    RT_COUNT(stats, refraction, 1);
    return sum +
           b.weight * trace(Ray{offset_origin(sp.p, -sp.n, sp.err), wi}, depth + 1, w, c.after, key.branch(2), stats);
}

void Whitted::radiance(const Ray* rays, const PathKey* keys, int count, glm::vec3* radiance, RayStats& stats) const {
    const Scene& scene = scene_;
    const RenderSettings& params = params_;
    constexpr int P = packet_width;
    RT_CHECK(count >= 1 && count <= P);
    const unsigned lanes = (1u << count) - 1u;
    Hit hits[P];
    const unsigned found = scene.intersect_packet(rays, hits, lanes, stats);
    // Diffuse first hits take their point lights' shadow rays as packets;
    // every other lane continues alone from its hit, as trace() would.
    SurfacePoint sp[P];
    unsigned diffuse = 0;
    for (int k = 0; k < count; ++k) {
        if ((found >> k) & 1u && emitter(scene, hits[k]) == Object::no_light) {
            sp[k] = scene.surface(rays[k], hits[k]);
            if (scene.materials[sp[k].material].kind == MaterialKind::Diffuse) {
                diffuse |= 1u << k;
                continue;
            }
        }
        radiance[k] = trace_from(rays[k], 0, 1.0f, Media{}, keys[k], stats, &hits[k]);
    }
    if (diffuse == 0) return;
    glm::vec3 light[P];
    direct_light_packet(scene, params, sp, keys, diffuse, light, stats);
    // trace() returns through * color * light with through = 1: the same bits.
    for (int k = 0; k < count; ++k)
        if ((diffuse >> k) & 1u)
            radiance[k] = glm::vec3(1.0f) * scene.color(scene.materials[sp[k].material], hits[k], sp[k]) * light[k];
}

}  // namespace rt
