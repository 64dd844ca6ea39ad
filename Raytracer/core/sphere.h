#pragma once
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "object.h"

namespace rt {

// Ray/sphere distance in (0, tmax), or false: the float rejection test, then
// the exact double-precision test.
//
// Precision: the textbook quadratic loses most of its digits when the sphere is
// large relative to the hit distance (b^2 and c nearly cancel). We follow Ray
// Tracing Gems ch. 7: the discriminant is r^2 - |l|^2 with l the vector from the
// centre to the ray's closest point (no b^2 - c), the near root comes from
// c / q (no b - sqrt(...)), and the arithmetic runs in double, so a sphere of
// radius 1e5 seen from 1e3 to 1e5 units away is hit within float rounding of
// the exact distance. A ray starting inside the sphere returns the far root.
//
// Speed: most tests are misses. The float discriminant r^2 - (|f|^2 - b^2)
// rejects them first, with a margin of 1e-5 of the largest squared magnitude
// involved (|o|^2 + |c|^2 + r^2), some ten times its worst rounding error, so
// it only rejects lines that miss in exact arithmetic too.
inline bool sphere_candidate(const glm::vec3& center, float radius, const Ray& ray) {
    const glm::vec3 f = ray.origin - center;
    const float b = glm::dot(f, ray.dir);
    const float r2 = radius * radius;
    const float margin = 1e-5f * (glm::dot(ray.origin, ray.origin) + glm::dot(center, center) + r2);
    return r2 - (glm::dot(f, f) - b * b) >= -margin;
}

inline bool intersect_sphere_exact(const glm::vec3& center, float radius, const Ray& ray, float tmax, float& t_out) {
    const double fx = double(ray.origin.x) - center.x;
    const double fy = double(ray.origin.y) - center.y;
    const double fz = double(ray.origin.z) - center.z;
    const double dx = ray.dir.x, dy = ray.dir.y, dz = ray.dir.z;
    const double a = dx * dx + dy * dy + dz * dz;
    const double b = -(fx * dx + fy * dy + fz * dz);  // half of -B in a t^2 + B t + C
    const double k = b / a;
    const double lx = fx + k * dx, ly = fy + k * dy, lz = fz + k * dz;
    const double r2 = double(radius) * radius;
    const double disc = r2 - (lx * lx + ly * ly + lz * lz);
    if (disc < 0.0) return false;
    const double q = b + std::copysign(std::sqrt(a * disc), b);
    if (q == 0.0) return false;  // origin exactly on the surface at the tangent point
    const double c = fx * fx + fy * fy + fz * fz - r2;
    double t0 = c / q, t1 = q / a;
    if (t0 > t1) std::swap(t0, t1);
    const double t = t0 > 0.0 ? t0 : t1;
    if (!(t > 0.0) || !(t < tmax)) return false;
    t_out = float(t);
    return t_out > 0.0f;  // float(t) can round to 0 for t ~ 1e-46
}

inline bool intersect_sphere(const glm::vec3& center, float radius, const Ray& ray, float tmax, float& t_out) {
    return sphere_candidate(center, radius, ray) && intersect_sphere_exact(center, radius, ray, tmax, t_out);
}

class Sphere final : public Object {
public:
    Sphere(const glm::vec3& center, float radius) : center(center), radius(radius) {}

    bool intersect(const Ray& ray, Hit& hit) const override {
        float t;
        if (!intersect_sphere(center, radius, ray, hit.t, t)) return false;
        hit.t = t;
        hit.prim = 0;
        return true;
    }
    Aabb bounds() const override { return {center - glm::vec3(radius), center + glm::vec3(radius)}; }
    SurfacePoint surface(const Ray& ray, const Hit& hit) const override;

    glm::vec3 center;
    float radius;  // > 0
};

}  // namespace rt
