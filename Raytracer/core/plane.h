#pragma once
#include <glm/geometric.hpp>

#include "object.h"

namespace rt {

// Distance along ray to the plane through point with unit normal. A ray
// parallel to the plane (a zero denominator, or one so small that t
// overflows) gets NaN or infinity, which no range test (t > 0, t < tmax)
// admits: it never hits the plane, even lying in it (seen edge-on).
inline float plane_distance(const glm::vec3& point, const glm::vec3& normal, const Ray& ray) {
    return glm::dot(point - ray.origin, normal) / glm::dot(normal, ray.dir);
}

// An infinite, two-sided plane through `point` with unit `normal`. Unbounded:
// its bounds are infinite, so structures keep it outside their trees.
class Plane final : public Object {
public:
    Plane(const glm::vec3& point, const glm::vec3& normal);  // normal: finite, non-zero; normalised without overflow

    bool intersect(const Ray& ray, Hit& hit) const override;
    Aabb bounds() const override { return Aabb::infinite(); }
    SurfacePoint surface(const Ray& ray, const Hit& hit) const override;

    glm::vec3 point;
    glm::vec3 normal;
};

}  // namespace rt
