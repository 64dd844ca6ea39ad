#include "plane.h"

#include <glm/geometric.hpp>

#include "unit_vector.h"

namespace rt {

Plane::Plane(const glm::vec3& point, const glm::vec3& normal) : point(point), normal(unit_vector(normal)) {}

bool Plane::intersect(const Ray& ray, Hit& hit) const {
    const float t = plane_distance(point, normal, ray);
    if (!(t > 0.0f) || !(t < hit.t)) return false;  // also NaN (0 / 0) and infinity (0 denominator)
    hit.t = t;
    hit.prim = 0;
    return true;
}

SurfacePoint Plane::surface(const Ray& ray, const Hit& hit) const {
    return oriented_surface(ray.at(hit.t), normal, ray.dir, material);
}

}  // namespace rt
