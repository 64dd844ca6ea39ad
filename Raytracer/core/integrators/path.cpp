#include "integrators/path.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <new>
#include <numbers>
#include <optional>
#include <type_traits>
#include <vector>

#include <glm/geometric.hpp>

#include "integrators/dielectric.h"
#include "integrators/direct_light.h"
#include "integrators/ggx.h"
#include "integrators/light_picker.h"
#include "integrators/testing.h"  // PathDebug
#include "integrators/vertex.h"
#include "math/offset.h"

namespace rt {

namespace {

constexpr float pi = std::numbers::pi_v<float>;

// Veach's power heuristic, a^2 / (a^2 + b^2), for a sample of density a
// against one of density b, by their ratio: the squares overflow for the
// densities of a light seen edge-on (1e19 per steradian from area sampling
// met at grazing angles in scenes/glass.toml: inf / inf made a NaN pixel).
float power_heuristic(float a, float b) {
    if (!(a > 0.0f)) return 0.0f;
    if (!(b > 0.0f)) return 1.0f;
    if (a >= b) {
        const float r = b / a;
        return 1.0f / (1.0f + r * r);
    }
    const float r = a / b;
    return r * r / (1.0f + r * r);
}

// A cosine-weighted direction about unit n (Malley's method) on a branchless
// orthonormal basis (Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 2017).
glm::vec3 cosine_direction(const glm::vec3& n, const glm::vec2& u) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float b = n.x * n.y * a;
    const glm::vec3 t(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    const glm::vec3 s(b, sign + n.y * n.y * a, -n.y);
    const float r = std::sqrt(u.x), phi = 2.0f * pi * u.y;
    return glm::normalize(r * std::cos(phi) * t + r * std::sin(phi) * s + std::sqrt(std::max(0.0f, 1.0f - u.x)) * n);
}

// Sample dimensions of a vertex: one pattern per (path, bounce, use).
enum Use { dim_light, dim_bounce, dim_choice, dim_env };
constexpr std::uint64_t use_key[4] = {0x6c6967687400ull, 0x626f756e6300ull, 0x63686f696300ull,
                                      0x656e76000000ull};  // "light", "bounc", "choic", "env"
// The inner half of hash(stream, use_key + bounce), the same for every path,
// tabulated for the bounces most paths reach.
constexpr int tabulated_bounces = 64;
constexpr auto dim_table = [] {
    std::array<std::array<std::uint64_t, tabulated_bounces>, 4> t{};
    for (int u = 0; u < 4; ++u)
        for (int b = 0; b < tabulated_bounces; ++b) t[u][b] = hash_inner(use_key[u] + std::uint64_t(b));
    return t;
}();
glm::vec2 vertex_sample(const LightGrid& g, std::uint32_t j, PathKey key, Use use, int bounce) {
    const std::uint64_t inner = bounce < tabulated_bounces ? dim_table[use][std::size_t(bounce)]
                                                           : hash_inner(use_key[use] + std::uint64_t(bounce));
    return light_sample(g, j, key.sample, mix64(key.stream ^ inner));  // hash(key.stream, use_key + bounce)
}

// What light_samples weighs a light sample arriving along wi by. The cosine
// lobe of a diffuse vertex: the sample's irradiance as it is (the caller
// scales the sum by albedo / pi), against the cosine-weighted bounce.
struct CosineLobe {
    static constexpr bool needs_wi = false;
    glm::vec3 point(const glm::vec3& term, const glm::vec3& /*light*/) const { return term; }
    glm::vec3 area(const glm::vec3& e, const glm::vec3& /*wi*/) const { return e; }
    float pdf(const glm::vec3& /*wi*/, float cos) const { return cos / pi; }
};

// A rough conductor's lobe (integrators/ggx.h) about the shading normal:
// the samples' irradiance times the BRDF, against the visible-normal bounce.
struct ConductorLobe {
    static constexpr bool needs_wi = true;
    ggx::Local frame;
    glm::vec3 p, wo;  // the vertex; wo in frame, wo.z > 0
    float alpha;
    glm::vec3 tint;
    // term: the point light's intensity x cos / (pi d^2) (point_light_term),
    // which the caller scales by pi / (the light's choice probability).
    glm::vec3 point(const glm::vec3& term, const glm::vec3& light) const {
        if (term == glm::vec3(0.0f)) return term;
        return term * ggx::conductor_f(wo, frame.to(glm::normalize(light - p)), alpha, tint);
    }
    glm::vec3 area(const glm::vec3& e, const glm::vec3& wi) const {
        return e * ggx::conductor_f(wo, frame.to(wi), alpha, tint);
    }
    float pdf(const glm::vec3& wi, float /*cos*/) const { return ggx::conductor_pdf(wo, frame.to(wi), alpha); }
};

// Rough glass's lobe on the ray's side (integrators/ggx.h): the light
// samples' irradiance times the BSDF, against the bounce's density.
struct DielectricLobe {
    static constexpr bool needs_wi = true;
    ggx::Local frame;
    glm::vec3 p, wo;   // the vertex; wo in frame, wo.z > 0
    float alpha, eta;  // eta = n1 / n2 across the surface from wo's side
    glm::vec3 point(const glm::vec3& term, const glm::vec3& light) const {
        if (term == glm::vec3(0.0f)) return term;
        return term * ggx::dielectric_f(wo, frame.to(glm::normalize(light - p)), alpha, eta);
    }
    glm::vec3 area(const glm::vec3& e, const glm::vec3& wi) const {
        return e * ggx::dielectric_f(wo, frame.to(wi), alpha, eta);
    }
    float pdf(const glm::vec3& wi, float /*cos*/) const { return ggx::dielectric_pdf(wo, frame.to(wi), alpha, eta); }
};

}  // namespace

PathTracer::PathTracer(const Scene& scene, const RenderSettings& params)
    : scene_(scene),
      params_(params),
      lights_(scene),
      light_grid_(std::uint32_t(std::max(1, params.light_samples)), std::uint32_t(std::max(1, params.spp)),
                  params.sampler),
      one_(1, std::uint32_t(std::max(1, params.spp)), params.sampler) {}

void PathTracer::radiance(const Ray* rays, const PathKey* keys, int count, glm::vec3* out, RayStats& stats) const {
    for (int k = 0; k < count; ++k) out[k] = trace(rays[k], keys[k], stats, nullptr);  // incoherent after the first hit
}

glm::vec3 PathTracer::trace(const Ray& camera_ray, PathKey key, RayStats& stats, PathDebug* debug) const {
    const Scene& scene = scene_;
    const RenderSettings& params = params_;
    const LightPicker& lights = lights_;
    const LightGrid& one = one_;
    const PathSampling sampling = debug ? debug->sampling : PathSampling::Mis;
    const auto n = std::uint32_t(std::max(1, params.light_samples));

    glm::vec3 radiance(0.0f), beta(1.0f);
    Ray ray = camera_ray;
    Media media;
    bool delta = true;      // the path's last scattering was a camera or a delta surface: emitters hit count in full
    glm::vec3 from(0.0f);   // else: the diffuse vertex it left
    float from_pdf = 0.0f;  // and the density of its bounce ray (per steradian)
    int bounce = 0;         // bounce rays taken after the camera ray
    // What a vertex adds: after the first bounce, at most params.clamp in
    // its largest channel (scaled down, keeping its colour), when set.
    const float clamp = params.clamp;
    auto add = [&](const glm::vec3& c) {
        const float most = std::max(c.x, std::max(c.y, c.z));
        radiance += clamp > 0.0f && bounce >= 1 && most > clamp ? c * (clamp / most) : c;
    };
    int passes = 0;  // surfaces that were no interface, over the whole path
    // The ray from the vertex at the bounce bound: it scatters no more, but
    // what it sees without scattering again (the background, an emitter
    // after a mirror or glass) still counts, so a path's longest form has
    // max_bounces + 2 segments, as Mitsuba 3's max_depth = max_bounces + 2
    // and pbrt-v4's maxdepth = max_bounces + 1 count it (docs/rendering.md).
    bool final_ray = false;
    Vertex v;
    const SurfacePoint& sp = v.sp;
    for (;;) {
        next_vertex(scene, ray, media, beta, nullptr, passes, stats, v);
        if (v.kind == Vertex::Kind::Miss) {
            if (!scene.environment) {
                add(beta * scene.background);
                break;
            }
            // The environment, weighed against its light samples as an
            // emitter is (bounce_weight), in full after a delta scattering.
            const float w = delta       ? 1.0f
                            : final_ray ? (sampling == PathSampling::BounceOnly ? 1.0f : 0.0f)
                            : sampling == PathSampling::LightOnly
                                ? 0.0f
                                : (sampling == PathSampling::BounceOnly
                                       ? 1.0f
                                       : power_heuristic(from_pdf, float(n) * scene.environment->pdf(ray.dir)));
            if (w > 0.0f) add(beta * scene.environment->radiance(ray.dir) * w);
            break;
        }
        if (v.kind == Vertex::Kind::Lost) break;
        if (v.kind == Vertex::Kind::Emitter) {  // emits from its front (both sides when two-sided); reflects nothing
            const AreaLight& l = scene.area_lights[v.light];
            // From the last diffuse vertex the light samples took full
            // weight, so its bounce ray takes what they left: all of it
            // when they sample no area light (BounceOnly), else nothing.
            const float w = delta       ? 1.0f
                            : final_ray ? (sampling == PathSampling::BounceOnly ? 1.0f : 0.0f)
                                        : bounce_weight(v.light, from, from_pdf, sp.p, sp.n, sampling);
            if ((sp.front || l.two_sided) && w > 0.0f) add(beta * scene.emitted(l, sp.p) * w);
            break;
        }
        if (final_ray) {
            if (debug) debug->cut += beta;
            break;
        }
        const Material& m = scene.materials[sp.material];
        const glm::vec3 color = scene.color(m, v.hit, sp);  // albedo or tint here
        const Crossing* crossing = &v.crossing;             // read for glass only
        const bool last = bounce >= params.max_bounces;     // its ray is the final one
        // Glass's choice (x) and roulette's (y), drawn where the first of them
        // is needed: a diffuse vertex before roulette_from needs neither.
        std::optional<glm::vec2> drawn;
        const auto choice = [&]() -> glm::vec2 {
            if (!drawn) drawn = vertex_sample(one, 0, key, dim_choice, bounce);
            return *drawn;
        };
        // Light samples at a diffuse vertex: at the last vertex in full (no
        // bounce ray to share with).
        const bool lit = !lights.empty() || scene.environment;  // anything for light samples to find
        if (m.kind == MaterialKind::Diffuse && lit) {
            // sum / n: irradiance; the surface's radiance color / pi of it.
            add(beta * color * light_samples(sp, media, key, bounce, last, sampling, stats, CosineLobe{}) /
                (pi * float(n)));
        }
        if (m.kind == MaterialKind::Reflective && m.roughness > 0.0f) {
            // A rough conductor: light samples and one bounce drawn from the
            // visible normals, weighed against each other as at a diffuse vertex.
            const ggx::Local frame(sp.ns);
            const ConductorLobe lobe{frame, sp.p, frame.to(-ray.dir), ggx::alpha_of(m.roughness), color};
            if (!(lobe.wo.z > 0.0f)) break;  // a smooth mesh's shading normal facing away: the path ends
            if (lit) add(beta * light_samples(sp, media, key, bounce, last, sampling, stats, lobe) / float(n));
            ggx::Sampled b;
            if (!ggx::conductor_sample(lobe.wo, lobe.alpha, color, vertex_sample(one, 0, key, dim_bounce, bounce), b))
                break;
            const glm::vec3 wi = lobe.frame.from(b.wi);
            if (!(glm::dot(wi, sp.n) > 0.0f)) break;
            RT_COUNT(stats, reflection, 1);
            beta *= b.weight;
            from = sp.p;
            from_pdf = b.pdf;
            delta = false;
            ray = {offset_origin(sp.p, sp.n, sp.err), wi};
        } else if (m.kind == MaterialKind::Diffuse) {
            const glm::vec3 wi = cosine_direction(sp.ns, vertex_sample(one, 0, key, dim_bounce, bounce));
            const float cos = glm::dot(wi, sp.ns);
            // A smooth mesh's shading normal can send the bounce below the
            // surface itself: that path ends (a small loss, only there).
            if (!(cos > 0.0f) || !(glm::dot(wi, sp.n) > 0.0f)) break;
            RT_COUNT(stats, bounce, 1);
            beta *= color;  // albedo / pi * cos / (cos / pi)
            from = sp.p;
            from_pdf = cos / pi;
            delta = false;
            ray = {offset_origin(sp.p, sp.n, sp.err), wi};
        } else if (m.kind == MaterialKind::Dielectric && m.roughness > 0.0f) {
            // Rough glass: light samples on the ray's side (a shadow ray
            // into the glass is below the horizon), one bounce drawn from the
            // visible normals, reflected or refracted by the facet's Fresnel.
            const ggx::Local frame(sp.ns);
            const DielectricLobe lobe{frame, sp.p, frame.to(-ray.dir), ggx::alpha_of(m.roughness),
                                      crossing->n1 / crossing->n2};
            if (!(lobe.wo.z > 0.0f)) break;
            if (lit) add(beta * light_samples(sp, media, key, bounce, last, sampling, stats, lobe) / float(n));
            ggx::DielectricSampled b;
            if (!ggx::dielectric_sample(lobe.wo, lobe.alpha, lobe.eta, vertex_sample(one, 0, key, dim_bounce, bounce),
                                        choice().x, b))
                break;
            const glm::vec3 wi = lobe.frame.from(b.wi);
            if (b.reflected != (glm::dot(wi, sp.n) > 0.0f)) break;  // a shading normal's wrong side: lost
            beta *= b.weight;
            from = sp.p;
            from_pdf = b.pdf;
            if (b.reflected) {
                RT_COUNT(stats, reflection, 1);
                delta = false;
                ray = {offset_origin(sp.p, sp.n, sp.err), wi};
            } else {
                // No light sample reaches through: what the refracted ray
                // finds counts in full.
                RT_COUNT(stats, refraction, 1);
                delta = true;
                ray = {offset_origin(sp.p, -sp.n, sp.err), wi};
                media = crossing->after;
            }
        } else {
            delta = true;
            if (m.kind == MaterialKind::Reflective) {
                RT_COUNT(stats, reflection, 1);
                beta *= color;
                ray = {offset_origin(sp.p, sp.n, sp.err), glm::reflect(ray.dir, sp.ns)};
            } else {
                // Reflect with probability R, refract with 1 - R: the
                // throughput is unchanged either way (R / R, (1 - R) / (1 - R)).
                const float R = fresnel_dielectric(-glm::dot(ray.dir, sp.ns), crossing->n1 / crossing->n2);
                glm::vec3 dir;
                if (choice().x >= R && refract(ray.dir, sp.ns, crossing->n1 / crossing->n2, dir)) {
                    RT_COUNT(stats, refraction, 1);
                    ray = {offset_origin(sp.p, -sp.n, sp.err), dir};
                    media = crossing->after;
                } else {
                    RT_COUNT(stats, reflection, 1);
                    ray = {offset_origin(sp.p, sp.n, sp.err), glm::reflect(ray.dir, sp.ns)};
                }
            }
        }
        // Russian roulette below throughput 1: survivors carry 1 / q more.
        if (bounce >= params.roulette_from) {
            const float most = std::max(beta.x, std::max(beta.y, beta.z));
            if (most < 1.0f) {
                const float q = std::min(0.95f, most);
                if (!(choice().y < q)) break;
                beta /= q;
            }
        }
        final_ray = last;
        ++bounce;
    }
    return radiance;
}

float PathTracer::bounce_weight(std::uint32_t light, const glm::vec3& from, float from_pdf, const glm::vec3& p,
                                const glm::vec3& n, PathSampling sampling) const {
    if (sampling == PathSampling::LightOnly) return 0.0f;
    if (sampling == PathSampling::BounceOnly) return 1.0f;
    const LightView view(scene_.area_lights[light], from, params_.light_strategy);
    const float light_pdf = lights_.prob(lights_.points() + light) * view.pdf(from, p, n);
    return power_heuristic(from_pdf, float(std::max(1, params_.light_samples)) * light_pdf);
}

template <class Lobe>
glm::vec3 PathTracer::light_samples(const SurfacePoint& sp, const Media& media, PathKey key, int bounce, bool last,
                                    PathSampling sampling, RayStats& stats, const Lobe& lobe) const {
    const Scene& scene = scene_;
    const RenderSettings& params = params_;
    const LightPicker& lights = lights_;
    const auto n = std::uint32_t(std::max(1, params.light_samples));
    const glm::vec3 origin = offset_origin(sp.p, sp.n, sp.err);
    glm::vec3 sum(0.0f);
    // The last area light's view of this point, set up once for the
    // samples that pick it (a spherical rectangle's setup costs about as
    // much as a sample). In raw storage: GCC 12 zeroed a std::optional's
    // 216 bytes on every call (1.5 % of the path tracer's time on cornell).
    alignas(LightView) unsigned char storage[sizeof(LightView)];
    const LightView* view = nullptr;  // in storage once set; trivially destructible
    static_assert(std::is_trivially_destructible_v<LightView>);
    std::size_t viewed = SIZE_MAX;
    // The environment, when set: n samples of its own, each weighed
    // against the lobe's bounce (power heuristic) as an area light's are.
    if (scene.environment && sampling != PathSampling::BounceOnly)
        for (std::uint32_t j = 0; j < n; ++j) {
            float pdf = 0.0f, cos = 0.0f;
            glm::vec3 wi(0.0f);
            const glm::vec3 e =
                sample_environment(scene, params, sp, origin, vertex_sample(light_grid_, j, key, dim_env, bounce),
                                   media, stats, &pdf, &cos, &wi);
            if (!(pdf > 0.0f)) continue;
            const float w =
                last || sampling == PathSampling::LightOnly ? 1.0f : power_heuristic(float(n) * pdf, lobe.pdf(wi, cos));
            sum += lobe.area(e, wi) * w;
        }
    for (std::uint32_t j = 0; j < n && !lights.empty(); ++j) {
        glm::vec2 u = vertex_sample(light_grid_, j, key, dim_light, bounce);
        const std::size_t i = lights.pick(u.x);
        const float p = lights.prob(i);
        if (i < lights.points()) {
            const PointLight& l = scene.point_lights[i];
            sum += lobe.point(point_light_term(scene, params, l, sp, origin, media, stats), l.position) * (pi / p);
            continue;
        }
        if (sampling == PathSampling::BounceOnly) continue;
        if (viewed != i) {
            view = ::new (storage) LightView(scene.area_lights[i - lights.points()], sp.p, params.light_strategy);
            viewed = i;
        }
        float pdf = 0.0f, cos = 0.0f;
        glm::vec3 wi(0.0f);
        const glm::vec3 e = sample_light_view(scene, params, *view, sp, origin, u, media, stats, &pdf, &cos,
                                              Lobe::needs_wi ? &wi : nullptr);
        if (!(pdf > 0.0f)) continue;
        const float w =
            last || sampling == PathSampling::LightOnly ? 1.0f : power_heuristic(float(n) * p * pdf, lobe.pdf(wi, cos));
        sum += lobe.area(e, wi) * (w / p);
    }
    return sum;
}

}  // namespace rt
