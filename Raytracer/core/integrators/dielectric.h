#pragma once
// Glass and water: the Fresnel equations, Snell's law, and the stack of media
// a path is inside (Schmidt and Budge, "Simple Nested Dielectrics in Ray
// Traced Images", JGT 2002), from which the index on each side of a surface
// comes, so a hollow glass sphere is a glass sphere holding a sphere of air,
// and glass overlapping water refracts 1.5 -> 1.33 where the glass ends.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/ext/vector_double3.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "geometry/hit.h"
#include "scene/material.h"

namespace rt {

// Unpolarised Fresnel reflectance, the exact equations (not Schlick's
// approximation): the mean of the s and p reflectances for light arriving at
// cos_i (in [0, 1]) from a medium of index n1 onto one of n2, eta = n1 / n2.
// 1 at and beyond the critical angle (total internal reflection).
inline float fresnel_dielectric(float cos_i, float eta) {
    cos_i = std::fmin(std::fmax(cos_i, 0.0f), 1.0f);
    const float sin2_t = eta * eta * (1.0f - cos_i * cos_i);
    if (sin2_t >= 1.0f) return 1.0f;
    const float cos_t = std::sqrt(1.0f - sin2_t);
    const float rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    const float rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5f * (rs * rs + rp * rp);
}

// Snell's law: the refracted unit direction of unit d through a surface of
// unit normal n facing d's origin side (dot(d, n) < 0), eta = n1 / n2. False
// under total internal reflection. In double: near the critical angle
// 1 - sin^2 cancels, and in float the rounding of the cosine alone decided
// total internal reflection wrongly for a third of the rays within 1e-7
// degrees of it and bent the rays by up to 6e-4 radians there (as Ray
// Tracing in One Weekend's refract() does; bench/stability.sh charts both).
inline bool refract(const glm::vec3& d, const glm::vec3& n, float eta, glm::vec3& out) {
    const glm::dvec3 dd = glm::normalize(glm::dvec3(d)), nd = glm::normalize(glm::dvec3(n));
    const double cos_i = -glm::dot(dd, nd), e = eta;
    const double sin2_t = e * e * std::fmax(0.0, 1.0 - cos_i * cos_i);
    if (sin2_t >= 1.0) return false;
    const double cos_t = std::sqrt(1.0 - sin2_t);
    out = glm::vec3(glm::normalize(e * dd + (e * cos_i - cos_t) * nd));
    return true;
}

// The media (dielectric materials) a path is inside, innermost last. Outside
// every one of them is vacuum (index 1, no absorption). Deeper nesting than
// `capacity` forgets the innermost media beyond it (treated as not entered).
struct Media {
    static constexpr int capacity = 8;
    struct Entry {
        std::uint32_t material;
        int priority;
    };
    std::array<Entry, capacity> entries{};
    int count = 0;

    // The medium the path is in: the highest priority, the latest entered among
    // equals; -1 for vacuum.
    int current() const {
        int best = -1;
        for (int i = 0; i < count; ++i)
            if (best < 0 || entries[std::size_t(i)].priority >= entries[std::size_t(best)].priority) best = i;
        return best < 0 ? -1 : int(entries[std::size_t(best)].material);
    }
    bool contains(std::uint32_t material) const {
        for (int i = 0; i < count; ++i)
            if (entries[std::size_t(i)].material == material) return true;
        return false;
    }
    void enter(std::uint32_t material, int priority) {
        if (count < capacity) entries[std::size_t(count++)] = {material, priority};
    }
    void leave(std::uint32_t material) {  // the latest entry of material; none: nothing
        for (int i = count - 1; i >= 0; --i)
            if (entries[std::size_t(i)].material == material) {
                for (int j = i; j + 1 < count; ++j) entries[std::size_t(j)] = entries[std::size_t(j) + 1];
                --count;
                return;
            }
    }
};

// What a ray meets at a dielectric surface.
struct Crossing {
    bool real = true;  // false: the surface lies inside a medium of higher priority, and the ray passes unbent
    float n1 = 1.0f;   // index on the side the ray comes from
    float n2 = 1.0f;   // index on the side it goes to
    Media after;       // the media once across
};

// The surface sp (of a Dielectric material) crossed from media: entering
// when sp.front, leaving otherwise. Leaving a medium the stack does not hold
// means the path started inside it (a camera inside glass): the near side is
// that medium.
inline Crossing cross(const std::vector<Material>& materials, const Media& media, const SurfacePoint& sp) {
    const Material& m = materials[sp.material];
    Crossing c;
    c.after = media;
    const int before = media.current();
    const bool started_inside = !sp.front && !media.contains(sp.material);
    if (sp.front)
        c.after.enter(sp.material, m.priority);
    else
        c.after.leave(sp.material);
    const int after = c.after.current();
    c.real = before < 0 || m.priority >= materials[std::size_t(before)].priority || started_inside;
    c.n1 = started_inside ? m.ior : before < 0 ? 1.0f : materials[std::size_t(before)].ior;
    c.n2 = after < 0 ? 1.0f : materials[std::size_t(after)].ior;
    return c;
}

// Beer-Lambert: the share of radiance left after distance t in a medium of
// absorption coefficient sigma (per channel; 1 where sigma is 0, also for t = inf).
inline glm::vec3 transmittance(const glm::vec3& sigma, float t) {
    glm::vec3 out(1.0f);
    for (int i = 0; i < 3; ++i)
        if (sigma[i] > 0.0f) out[i] = std::exp(-sigma[i] * t);
    return out;
}

}  // namespace rt
