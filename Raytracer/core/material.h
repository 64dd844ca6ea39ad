#pragma once
// Materials are plain data; the integrator switches on the kind. A later
// issue adds Refractive (with an index of refraction) beside these.
#include <cstdint>
#include <string>

#include <glm/vec3.hpp>

namespace rt {

enum class MaterialKind : std::uint8_t {
    Diffuse,     // Lambertian: radiance = albedo / pi * irradiance
    Reflective,  // perfect mirror: radiance = tint * radiance along the mirror direction
};

struct Material {
    std::string name;                          // the name scene files refer to
    MaterialKind kind = MaterialKind::Diffuse;
    glm::vec3 color{0.8f};                     // albedo (Diffuse) or tint (Reflective), each in [0, 1]
};

}  // namespace rt
