#include "geometry/sphere.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "math/frame.h"
#include "math/offset.h"

namespace rt {

SurfacePoint sphere_surface(const glm::vec3& center, float radius, const Ray& ray, const Hit& hit,
                            std::uint32_t material) {
    // The ray's point projected onto the sphere in double (as pbrt-v4 does):
    // the float point is then within its own rounding of the surface, whatever
    // the error of t. The normal too comes from the centre in double: for a
    // huge sphere (p - center) in float would carry the centre's rounding.
    const glm::dvec3 c(center);
    const glm::vec3 q = ray.at(hit.t);
    const glm::dvec3 d = glm::dvec3(q) - c;
    const double len = glm::length(d);
    if (!(len > 0.0) || !(len < INFINITY)) {  // cannot happen for a hit of a sphere of positive radius; stay finite
        return oriented_surface(q, point_error(q, 0.0), glm::vec3(0.0f, 0.0f, 1.0f), ray.dir, material);
    }
    const glm::dvec3 n = d / len;
    const glm::vec3 p(c + double(radius) * n);
    return oriented_surface(p, point_error(p, 8.0 * DBL_EPSILON * (max_abs(c) + radius)), glm::vec3(n), ray.dir,
                            material);
}

glm::vec2 sphere_uv(const glm::vec3& center, float radius, const glm::vec3& p) {
    const glm::dvec3 d = (glm::dvec3(p) - glm::dvec3(center)) / double(radius);
    double phi = std::atan2(d.z, d.x);
    if (phi < 0.0) phi += 2.0 * std::numbers::pi;
    const double theta = std::acos(std::clamp(d.y, -1.0, 1.0));
    const float u = float(phi / (2.0 * std::numbers::pi));  // rounds to 1 just below 2 pi: that is 0
    return {u < 1.0f ? u : 0.0f, float(theta / std::numbers::pi)};
}

SurfacePoint Sphere::surface(const Ray& ray, const Hit& hit) const {
    return sphere_surface(center, radius, ray, hit, material);
}

}  // namespace rt

namespace rt {

float Sphere::area() const { return 4.0f * std::numbers::pi_v<float> * radius * radius; }

ShapeSample Sphere::sample_area(const glm::vec2& u) const {
    const float z = 1.0f - 2.0f * u.x;
    const float r = std::sqrt(std::fmax(0.0f, 1.0f - z * z));
    const float phi = 2.0f * std::numbers::pi_v<float> * u.y;
    const glm::vec3 n(r * std::cos(phi), r * std::sin(phi), z);
    const glm::vec3 p(glm::dvec3(center) + double(radius) * glm::normalize(glm::dvec3(n)));
    return {p, n, 1.0f / area(), point_error(p, 8.0 * DBL_EPSILON * (max_abs(glm::dvec3(center)) + radius))};
}

// sin^2 theta_max = r^2 / dc^2; below sin^2(1.5 degrees) 1 - cos theta_max
// cancels, and sin^2 / 2 (its series) takes over, as in pbrt-v4.
SphereCone Sphere::cone(const glm::vec3& ref) const {
    SphereCone c;
    const glm::dvec3 d = glm::dvec3(center) - glm::dvec3(ref);
    const double dc2 = glm::dot(d, d), r2 = double(radius) * radius;
    if (!(dc2 > r2)) return c;
    c.outside = true;
    c.ref = glm::dvec3(ref);
    c.axis = d / std::sqrt(dc2);
    orthonormal_basis(c.axis, c.x, c.y);
    c.sin2_max = r2 / dc2;
    c.sin_max = std::sqrt(c.sin2_max);
    c.cos_max = std::sqrt(std::max(0.0, 1.0 - c.sin2_max));
    c.one_minus_cos_max = c.sin2_max < 0.00068523 ? c.sin2_max / 2.0 : 1.0 - c.cos_max;
    c.inv_sin_max = 1.0 / c.sin_max;
    c.inv_sin2_max = 1.0 / c.sin2_max;
    c.pdf = float(1.0 / (2.0 * std::numbers::pi * c.one_minus_cos_max));
    return c;
}

ShapeSample Sphere::sample_solid_angle(const SphereCone& c, const glm::vec2& u) const {
    if (!c.outside) return {};
    // A direction in the cone, as the angle theta from its axis...
    double cos_t = (c.cos_max - 1.0) * double(u.x) + 1.0;
    double sin2_t = 1.0 - cos_t * cos_t;
    if (c.sin2_max < 0.00068523) {
        sin2_t = c.sin2_max * double(u.x);
        cos_t = std::sqrt(1.0 - sin2_t);
    }
    // ...then the point it meets, as the angle alpha at the centre.
    const double cos_a = sin2_t * c.inv_sin_max + cos_t * std::sqrt(std::max(0.0, 1.0 - sin2_t * c.inv_sin2_max));
    const double sin_a = std::sqrt(std::max(0.0, 1.0 - cos_a * cos_a));
    // The angle around the axis in float: its rounding (1e-7 radians) moves
    // the point a negligible distance, and float sine and cosine cost a third.
    const float phi = 2.0f * std::numbers::pi_v<float> * u.y;
    const double cos_phi = std::cos(phi), sin_phi = std::sin(phi);
    const glm::dvec3 n = -(sin_a * cos_phi * c.x + sin_a * sin_phi * c.y + cos_a * c.axis);
    const glm::vec3 p(glm::dvec3(center) + double(radius) * n);
    return {p, glm::vec3(n), c.pdf, point_error(p, 8.0 * DBL_EPSILON * (max_abs(glm::dvec3(center)) + radius))};
}

}  // namespace rt
