#pragma once
#include <cstdint>
#include <variant>

#include <glm/vec3.hpp>

namespace rt {

// The kinds a scene file's [[light]] names (its type key).
enum class LightType : std::uint8_t {
    Point,   // PointLight
    Rect,    // AreaLight over a Rect
    Sphere,  // AreaLight over a Sphere
};

// An isotropic point light. Its radiant intensity is intensity * color (W/sr
// per channel); the irradiance it gives a surface at distance d is
// intensity * color * max(0, cos) / d^2.
struct PointLight {
    glm::vec3 position{0.0f};
    float intensity =
        100.0f;  // scalar strength, >= 0; 100 lights a white surface 10 units away to 1/pi (about 0.6 on the PNG)
    glm::vec3 color{1.0f};  // RGB colour, each >= 0
};

class Rect;
class Sphere;

// A surface that emits radiance uniformly: a Rect (from the side its normal
// edge1 x edge2 points to, or both) or a Sphere (outward). Its surface is an
// object of the scene, so rays see it and it blocks other lights' shadow rays.
struct AreaLight {
    std::variant<const Rect*, const Sphere*> shape;  // its surface, one of the scene's objects
    glm::vec3 radiance{1.0f};   // emitted radiance per channel (the file's radiance x color), each >= 0
    std::int32_t texture = -1;  // radiance times Scene::textures[texture] at the surface's (u, v); -1 = uniform
    bool two_sided = false;     // Rect: emits from both sides
    std::uint32_t object = 0;   // its surface's index in Scene::objects()

    // The shape, when it is of that kind; else nullptr.
    const Rect* rect() const { return shape.index() == 0 ? std::get<0>(shape) : nullptr; }
    const Sphere* sphere() const { return shape.index() == 1 ? std::get<1>(shape) : nullptr; }
};

}  // namespace rt
