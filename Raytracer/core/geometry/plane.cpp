#include "geometry/plane.h"

#include <cfloat>

#include <glm/geometric.hpp>

#include <glm/ext/vector_double3.hpp>

#include "math/frame.h"
#include "math/offset.h"
#include "math/unit_vector.h"

namespace rt {

Plane::Plane(const glm::vec3& point, const glm::vec3& normal) : point(point), normal(unit_vector(normal)) {}

bool Plane::intersect(const Ray& ray, Hit& hit) const {
    const float t = plane_distance(point, normal, ray);
    if (!(t > 0.0f) || !(t < hit.t)) return false;  // also NaN (0 / 0) and infinity (0 denominator)
    hit.t = t;
    hit.prim = 0;
    return true;
}

SurfacePoint plane_surface(const glm::vec3& point, const glm::vec3& normal, const Ray& ray, float t,
                           std::uint32_t material) {
    const glm::dvec3 q(point), n(normal), o(ray.origin), d(ray.dir);
    const double td = glm::dot(q - o, n) / glm::dot(n, d);
    glm::dvec3 x = o + td * d;
    x -= n * (glm::dot(x - q, n) / glm::dot(n, n));
    if (!(max_abs(x) <
          3e38)) {  // a crossing the float test found but double places beyond float's range: keep the float one
        const glm::vec3 p = ray.at(t);
        return oriented_surface(p, point_error(p, 0.0), normal, ray.dir, material);
    }
    // The double steps' rounding: a few ulps of the largest magnitude involved.
    const double e = 16.0 * DBL_EPSILON * (max_abs(x) + max_abs(q) + max_abs(o));
    const glm::vec3 p(x);
    return oriented_surface(p, point_error(p, e), normal, ray.dir, material);
}

glm::vec2 Plane::uv(const Hit&, const SurfacePoint& sp) const {
    glm::vec3 t, s;
    orthonormal_basis(normal, t, s);
    const glm::dvec3 d = glm::dvec3(sp.p) - glm::dvec3(point);
    return {float(glm::dot(d, glm::dvec3(t))), float(glm::dot(d, glm::dvec3(s)))};
}

SurfacePoint Plane::surface(const Ray& ray, const Hit& hit) const {
    return plane_surface(point, normal, ray, hit.t, material);
}

}  // namespace rt
