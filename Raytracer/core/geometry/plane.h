#pragma once
#include <cmath>

#include <glm/ext/vector_double3.hpp>
#include <glm/geometric.hpp>

#include "geometry/object.h"

namespace rt {

// Distance along ray to the plane through point with unit normal. A ray
// parallel to the plane (a zero denominator, or one so small that t
// overflows) gets NaN or infinity, which no range test (t > 0, t < tmax)
// admits: it never hits the plane, even lying in it (seen edge-on).
// The numerator (the origin's distance from the plane) decides the side: a
// ray leaving the plane from a point a few ulps off it (offset.h) must not
// hit it again. Its float rounding is at most gamma(3) of
// |point - origin| . |normal|, an ulp of the difference, which can exceed
// the offset when the plane's point lies far from the hit; within that
// bound the numerator is recomputed in double, where the differences and
// products are exact. Rays far from the plane (most) stay in float.
inline float plane_distance(const glm::vec3& point, const glm::vec3& normal, const Ray& ray) {
    const glm::vec3 q = point - ray.origin;
    const float num = glm::dot(q, normal);
    const float bound = 4e-7f * (std::fabs(q.x * normal.x) + std::fabs(q.y * normal.y) + std::fabs(q.z * normal.z));
    const float den = glm::dot(normal, ray.dir);
    if (std::fabs(num) > bound) return num / den;
    const glm::dvec3 qd = glm::dvec3(point) - glm::dvec3(ray.origin);
    return float(glm::dot(qd, glm::dvec3(normal)) / double(den));
}

// The surface point where ray meets that plane: the crossing in double,
// projected onto the plane, rounded, with its error bound (offset.h).
SurfacePoint plane_surface(const glm::vec3& point, const glm::vec3& normal, const Ray& ray, float t,
                           std::uint32_t material);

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
