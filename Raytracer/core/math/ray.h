#pragma once
// A ray: origin and unit direction. Every intersection routine takes the
// closest-so-far distance separately, so one Ray serves closest-hit and any-hit.
#include <glm/vec3.hpp>

namespace rt {

struct Ray {
    glm::vec3 origin{0.0f};
    glm::vec3 dir{0.0f, 0.0f, 1.0f};  // unit length (callers normalise)

    glm::vec3 at(float t) const { return origin + t * dir; }
};

}  // namespace rt
