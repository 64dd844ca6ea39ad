#pragma once
#include <glm/ext/vector_double3.hpp>
#include <glm/geometric.hpp>

#include "object.h"

namespace rt {

// Distance along ray to the plane through point with unit normal. A ray
// parallel to the plane (a zero denominator, or one so small that t
// overflows) gets NaN or infinity, which no range test (t > 0, t < tmax)
// admits: it never hits the plane, even lying in it (seen edge-on).
// The numerator (the origin's distance from the plane) is computed in double,
// where the difference and products are exact: a ray leaving the plane from a
// point a few ulps off it (offset.h) gets the sign right and does not hit the
// plane again. In float its rounding, an ulp of |point - origin|, can be the
// larger when the plane's point lies far from the hit.
inline float plane_distance(const glm::vec3& point, const glm::vec3& normal, const Ray& ray) {
    const glm::dvec3 q = glm::dvec3(point) - glm::dvec3(ray.origin);
    return float(glm::dot(q, glm::dvec3(normal)) / double(glm::dot(normal, ray.dir)));
}

// The surface point where ray meets that plane: the crossing in double,
// projected onto the plane, rounded, with its error bound (offset.h).
SurfacePoint plane_surface(const glm::vec3& point, const glm::vec3& normal, const Ray& ray, float t, std::uint32_t material);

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
