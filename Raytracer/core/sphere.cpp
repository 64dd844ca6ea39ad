#include "sphere.h"

#include <glm/geometric.hpp>

namespace rt {

SurfacePoint Sphere::surface(const Ray& ray, const Hit& hit) const {
    SurfacePoint s;
    s.p = ray.at(hit.t);
    // Normal from the centre in double: for a huge sphere (p - center) in float
    // would carry the centre's rounding.
    const glm::dvec3 d = glm::dvec3(s.p) - glm::dvec3(center);
    glm::vec3 n = glm::vec3(d / glm::length(d));
    s.front = glm::dot(n, ray.dir) < 0.0f;
    s.n = s.front ? n : -n;
    s.material = material;
    return s;
}

}  // namespace rt
