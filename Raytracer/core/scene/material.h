#pragma once
// Materials are plain data; the integrator switches on the kind.
#include <cstdint>
#include <string>

#include <glm/vec3.hpp>

namespace rt {

enum class MaterialKind : std::uint8_t {
    Diffuse,     // Lambertian: radiance = albedo / pi * irradiance
    Reflective,  // conductor: a perfect mirror (radiance = tint * radiance along the mirror direction) or,
                 // with roughness, GGX microfacets (integrators/ggx.h)
    Dielectric,  // glass, water: Fresnel-weighted reflection and refraction (Snell), Beer-Lambert absorption inside
};

struct Material {
    std::string name;  // the name scene files refer to
    MaterialKind kind = MaterialKind::Diffuse;
    glm::vec3 color{0.8f};       // albedo (Diffuse) or tint (Reflective), each in [0, 1]
    float roughness = 0.0f;      // Reflective, Dielectric: GGX roughness in [0, 1], alpha = roughness^2; 0 = smooth
    float ior = 1.5f;            // Dielectric: index of refraction of the inside, > 0
    glm::vec3 absorption{0.0f};  // Dielectric: absorption coefficient inside, per world unit, >= 0
    std::int32_t texture = -1;   // Diffuse, Reflective: the albedo or tint from Scene::textures[texture]
                                 // at the hit's (u, v) instead of color; -1 = color
    int priority = 0;            // Dielectric: where media overlap, the higher priority owns the
                                 // overlap (Schmidt and Budge); equal: the medium entered last
};

}  // namespace rt
