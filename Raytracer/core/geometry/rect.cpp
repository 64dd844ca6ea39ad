#include "geometry/rect.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "geometry/plane.h"
#include "math/offset.h"

namespace rt {

Rect::Rect(const glm::vec3& corner, const glm::vec3& edge1, const glm::vec3& edge2)
    : corner(corner), edge1(edge1), edge2(edge2) {
    const glm::dvec3 c = glm::cross(glm::dvec3(edge1), glm::dvec3(edge2));
    const double a = glm::length(c);
    normal = glm::vec3(c / a);
    area_ = float(a);
    s_axis_ = glm::vec3(glm::dvec3(edge1) / glm::dot(glm::dvec3(edge1), glm::dvec3(edge1)));
    t_axis_ = glm::vec3(glm::dvec3(edge2) / glm::dot(glm::dvec3(edge2), glm::dvec3(edge2)));
    // One bound for every point of the rectangle: the rounding of its largest
    // coordinates (its corners'), plus how far the normal's rounding lets a
    // point on the edges lie off the plane of (corner, normal), plus the
    // double steps' rounding.
    glm::vec3 far(0.0f);
    for (const glm::vec3& c : {corner, corner + edge1, corner + edge2, corner + edge1 + edge2})
        for (int a = 0; a < 3; ++a) far[a] = std::max(far[a], std::fabs(c[a]));
    const double off_plane = 4.0 * FLT_EPSILON * (glm::length(glm::dvec3(edge1)) + glm::length(glm::dvec3(edge2)));
    point_err_ =
        point_error(far * (1.0f + 4.0f * FLT_EPSILON), off_plane + 16.0 * DBL_EPSILON * max_abs(glm::dvec3(far)));
}

bool Rect::intersect(const Ray& ray, Hit& hit) const {
    // The plane first (parallel rays miss, as for Plane), then the edges.
    const float t = plane_distance(corner, normal, ray);
    if (!(t > 0.0f) || !(t < hit.t)) return false;
    const glm::vec3 q = ray.at(t) - corner;
    const float s = glm::dot(q, s_axis_), u = glm::dot(q, t_axis_);
    if (!(s >= 0.0f && s <= 1.0f && u >= 0.0f && u <= 1.0f)) return false;
    hit.t = t;
    hit.prim = 0;
    hit.u = s;
    hit.v = u;
    return true;
}

Aabb Rect::bounds() const {
    Aabb b;
    b.expand(corner);
    b.expand(corner + edge1);
    b.expand(corner + edge2);
    b.expand(corner + edge1 + edge2);
    return b;  // flat along one axis when the rectangle is axis-aligned: the BVH pads its boxes
}

SurfacePoint Rect::surface(const Ray& ray, const Hit& hit) const {
    return plane_surface(corner, normal, ray, hit.t, material);
}

ShapeSample Rect::sample_area(const glm::vec2& u) const {
    const glm::dvec3 c(corner), e1(edge1), e2(edge2);
    const glm::vec3 p(c + double(u.x) * e1 + double(u.y) * e2);
    // Off the plane of (corner, normal) by the normal's rounding across the edges at most.
    return {p, normal, 1.0f / area_, point_err_};
}

SphericalRect Rect::spherical(const glm::vec3& ref) const {
    const Rect& r = *this;
    SphericalRect q;
    const glm::dvec3 e1(r.edge1), e2(r.edge2);
    const double l1 = glm::length(e1), l2 = glm::length(e2);
    q.o = glm::dvec3(ref);
    q.x = e1 / l1;
    q.y = e2 / l2;
    q.z = glm::cross(q.x, q.y);
    const glm::dvec3 d = glm::dvec3(r.corner) - q.o;
    q.z0 = glm::dot(d, q.z);
    if (q.z0 > 0.0) {
        q.z = -q.z;
        q.z0 = -q.z0;
    }
    q.x0 = glm::dot(d, q.x);
    q.y0 = glm::dot(d, q.y);
    q.x1 = q.x0 + l1;
    q.y1 = q.y0 + l2;
    if (!(q.z0 < 0.0)) {  // ref in the rectangle's plane: it sees the rectangle edge-on
        q.solid_angle = 0.0;
        return q;
    }
    const glm::dvec3 v00(q.x0, q.y0, q.z0), v01(q.x0, q.y1, q.z0), v10(q.x1, q.y0, q.z0), v11(q.x1, q.y1, q.z0);
    const glm::dvec3 n0 = glm::normalize(glm::cross(v00, v10)), n1 = glm::normalize(glm::cross(v10, v11));
    const glm::dvec3 n2 = glm::normalize(glm::cross(v11, v01)), n3 = glm::normalize(glm::cross(v01, v00));
    auto angle = [](const glm::dvec3& a, const glm::dvec3& b) {
        return std::acos(std::clamp(-glm::dot(a, b), -1.0, 1.0));
    };
    const double g0 = angle(n0, n1), g1 = angle(n1, n2), g2 = angle(n2, n3), g3 = angle(n3, n0);
    q.b0 = n0.z;
    q.b1 = n2.z;
    q.k = 2.0 * std::numbers::pi - g2 - g3;
    q.solid_angle = std::max(0.0, g0 + g1 - q.k);
    // A sample is q.o + x q.x + y q.y + z0 q.z in double: its rounding is a few ulps of those magnitudes.
    q.err = point_err_ + glm::vec3(float(32.0 * DBL_EPSILON * (max_abs(q.o) + glm::length(d) + l1 + l2)));
    return q;
}

ShapeSample Rect::sample_solid_angle(const SphericalRect& q, const glm::vec2& u) const {
    if (!(q.solid_angle > 0.0)) return {};
    // x from u.x: the area of the sub-rectangle [x0, xu] is u.x of the whole.
    const double au = double(u.x) * q.solid_angle + q.k;
    const double fu = (std::cos(au) * q.b0 - q.b1) / std::sin(au);
    double cu = std::copysign(1.0, fu) / std::sqrt(fu * fu + q.b0 * q.b0);
    cu = std::clamp(cu, -1.0, 1.0);
    double xu = -(cu * q.z0) / std::sqrt(std::max(1e-300, 1.0 - cu * cu));
    xu = std::isfinite(xu) ? std::clamp(xu, q.x0, q.x1) : (u.x < 0.5f ? q.x0 : q.x1);
    // y from u.y, uniform in the height h = y / sqrt(x^2 + y^2 + z^2) along that column.
    const double d = std::sqrt(xu * xu + q.z0 * q.z0);
    const double h0 = q.y0 / std::sqrt(d * d + q.y0 * q.y0), h1 = q.y1 / std::sqrt(d * d + q.y1 * q.y1);
    const double hv = h0 + double(u.y) * (h1 - h0), hv2 = hv * hv;
    const double yv = hv2 < 1.0 - 1e-12 ? std::clamp(hv * d / std::sqrt(1.0 - hv2), q.y0, q.y1) : q.y1;
    const glm::dvec3 p = q.o + xu * q.x + yv * q.y + q.z0 * q.z;
    return {glm::vec3(p), normal, float(1.0 / q.solid_angle), q.err};
}

}  // namespace rt
