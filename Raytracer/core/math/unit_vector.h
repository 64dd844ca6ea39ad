#pragma once
// The unit vector along any finite non-zero v. glm::normalize squares the
// components, which overflows beyond |v| ~ 1.8e19 and underflows below
// ~1e-19 (both give NaN or zero); dividing by the largest component first
// keeps every square in [0, 3].
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace rt {

// Zero for the zero vector (and for NaN input): callers reject those first.
inline glm::vec3 unit_vector(const glm::vec3& v) {
    const float m = std::max(std::abs(v.x), std::max(std::abs(v.y), std::abs(v.z)));
    if (!(m > 0.0f) || !std::isfinite(m)) return glm::vec3(0.0f);
    return glm::normalize(v / m);
}

}  // namespace rt
