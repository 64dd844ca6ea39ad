#include "plane.h"

#include <glm/geometric.hpp>

#include "unit_vector.h"

namespace rt {

Plane::Plane(const glm::vec3& point, const glm::vec3& normal) : point(point), normal(unit_vector(normal)) {}

bool Plane::intersect(const Ray& ray, Hit& hit) const {
    const float denom = glm::dot(normal, ray.dir);
    // A ray parallel to the plane (denom 0, or so small that t overflows) never
    // hits it, even when it lies in it: its surface would be seen edge-on.
    const float dist = glm::dot(point - ray.origin, normal);
    const float t = dist / denom;
    if (!(t > 0.0f) || !(t < hit.t)) return false;  // also NaN (0 / 0) and infinity (0 denominator)
    hit.t = t;
    hit.prim = 0;
    return true;
}

SurfacePoint Plane::surface(const Ray& ray, const Hit& hit) const {
    SurfacePoint s;
    s.p = ray.at(hit.t);
    face_forward(s, normal, ray.dir);
    s.material = material;
    return s;
}

}  // namespace rt
