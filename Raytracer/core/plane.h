#pragma once
#include "object.h"

namespace rt {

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
