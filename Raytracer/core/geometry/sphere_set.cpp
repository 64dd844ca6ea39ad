#include "geometry/sphere_set.h"

#include "geometry/sphere.h"

namespace rt {

bool SphereSet::intersect(const Ray& ray, Hit& hit) const {
    bool found = false;
    for (std::size_t i = 0; i < centers.size(); ++i) {
        float t;
        if (intersect_sphere(centers[i], radius, ray, hit.t, t)) {
            hit.t = t;
            hit.prim = std::uint32_t(i);
            found = true;
        }
    }
    return found;
}

Aabb SphereSet::bounds() const {
    Aabb b;
    for (const glm::vec3& c : centers) b.expand(Aabb{c - glm::vec3(radius), c + glm::vec3(radius)});
    return b;
}

SurfacePoint SphereSet::surface(const Ray& ray, const Hit& hit) const {
    return sphere_surface(centers[hit.prim], radius, ray, hit, material);
}

}  // namespace rt
