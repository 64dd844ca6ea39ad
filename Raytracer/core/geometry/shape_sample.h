#pragma once
#include <glm/vec3.hpp>

namespace rt {

// A point chosen on a light's surface, with the density it was chosen by:
// per unit area (area sampling) or per steradian seen from the reference
// point (solid-angle sampling), as the function returning it says.
struct ShapeSample {
    glm::vec3 p{0.0f};    // the point
    glm::vec3 n{0.0f};    // the shape's outward unit normal there
    float pdf = 0.0f;     // density; 0: no sample (nothing to see from the reference point)
    glm::vec3 err{0.0f};  // bound on |p - the exact surface point| per coordinate (offset.h)
};

}  // namespace rt
