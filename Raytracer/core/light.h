#pragma once
#include <glm/vec3.hpp>

namespace rt {

// An isotropic point light. Its radiant intensity is intensity * color (W/sr
// per channel); the irradiance it gives a surface at distance d is
// intensity * color * max(0, cos) / d^2.
struct PointLight {
    glm::vec3 position{0.0f};
    float intensity = 100.0f;  // scalar strength, >= 0; 100 lights a white surface 10 units away to 1/pi (about 0.6 on the PNG)
    glm::vec3 color{1.0f};     // RGB colour, each >= 0
};

}  // namespace rt
