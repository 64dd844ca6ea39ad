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
    const glm::dvec3 e1(edge1), e2(edge2);
    const glm::dvec3 c = glm::cross(e1, e2);
    const double a = glm::length(c);
    normal = glm::vec3(c / a);
    area_ = float(a);
    s_axis_ = glm::vec3(e1 / glm::dot(e1, e1));
    t_axis_ = glm::vec3(e2 / glm::dot(e2, e2));
    length1_ = glm::length(e1);
    length2_ = glm::length(e2);
    frame_x_ = e1 / length1_;
    frame_y_ = e2 / length2_;
    frame_z_ = glm::cross(frame_x_, frame_y_);
    // One bound for every point of the rectangle: the rounding of its largest
    // coordinates (its corners'), plus how far the normal's rounding lets a
    // point on the edges lie off the plane of (corner, normal), plus the
    // double steps' rounding.
    glm::vec3 far(0.0f);
    for (const glm::vec3& c : {corner, corner + edge1, corner + edge2, corner + edge1 + edge2})
        for (int a = 0; a < 3; ++a) far[a] = std::max(far[a], std::fabs(c[a]));
    const double off_plane = 4.0 * FLT_EPSILON * (length1_ + length2_);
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

bool Rect::behind(const glm::vec3& p) const {
    const glm::dvec3 pd(p), c(corner);
    const double d = glm::dot(pd - c, glm::dvec3(normal));
    // The sample's and the direction's float rounding: a few ulps of the largest magnitudes.
    const double margin = 64.0 * FLT_EPSILON * (max_abs(pd) + max_abs(c) + length1_ + length2_);
    return d < -margin;
}

SphericalRect Rect::spherical(const glm::vec3& ref) const {
    const Rect& r = *this;
    SphericalRect q;
    const double l1 = r.length1_, l2 = r.length2_;
    q.o = glm::dvec3(ref);
    const glm::dvec3 d = glm::dvec3(r.corner) - q.o;
    q.z0 = glm::dot(d, r.frame_z_);
    if (q.z0 > 0.0) {  // the frame's z turned toward the point
        q.z_sign = -1.0;
        q.z0 = -q.z0;
    }
    q.x0 = glm::dot(d, r.frame_x_);
    q.y0 = glm::dot(d, r.frame_y_);
    q.x1 = q.x0 + l1;
    q.y1 = q.y0 + l2;
    if (!(q.z0 < 0.0)) {  // ref in the rectangle's plane: it sees the rectangle edge-on
        q.solid_angle = 0.0;
        return q;
    }
    // The solid angle, as two triangles (v00, v10, v11) and (v00, v11, v01),
    // each by Van Oosterom and Strackee's formula (IEEE Trans. Biomed. Eng.
    // 30(2), 1983): tan(omega / 2) = |a . (b x c)| / (|a||b||c| + (a . b)|c|
    // + (a . c)|b| + (b . c)|a|). Both triple products are |z0| l1 l2. The
    // halves add as the angle of a complex product, in [0, pi): one atan2,
    // with no cancellation against 2 pi (acos of the four corner angles lost
    // the digits of a far light's solid angle to it).
    const double z2 = q.z0 * q.z0, az = -q.z0;
    const double x0 = q.x0, x1 = q.x1, y0 = q.y0, y1 = q.y1;
    const double d00 = std::sqrt(x0 * x0 + y0 * y0 + z2), d10 = std::sqrt(x1 * x1 + y0 * y0 + z2);
    const double d11 = std::sqrt(x1 * x1 + y1 * y1 + z2), d01 = std::sqrt(x0 * x0 + y1 * y1 + z2);
    const double a00_11 = x0 * x1 + y0 * y1 + z2;
    const double den1 =
        d00 * d10 * d11 + (x0 * x1 + y0 * y0 + z2) * d11 + a00_11 * d10 + (x1 * x1 + y0 * y1 + z2) * d00;
    const double den2 =
        d00 * d11 * d01 + a00_11 * d01 + (x0 * x0 + y0 * y1 + z2) * d11 + (x0 * x1 + y1 * y1 + z2) * d00;
    const double num = az * l1 * l2;
    double half = std::atan2(num * (den1 + den2), den1 * den2 - num * num);
    if (half < 0.0) half = half < -0.5 * std::numbers::pi ? half + 2.0 * std::numbers::pi : 0.0;  // rounding at 0 or pi
    q.solid_angle = 2.0 * half;
    // The sampling's start angle k = 2 pi - g2 - g3 (g2, g3 the interior
    // angles at (x0, y1) and (x0, y0)), kept as its cosine and sine: the
    // edges' great circles have normals (0, -z0, y1) / |.|, (z0, 0, -x0) / |.|
    // and (0, z0, -y0) / |.|, so cos g2 = x0 y1 / (.), sin g2 = |z0| |v01| / (.),
    // cos g3 = -x0 y0 / (.), sin g3 = |z0| |v00| / (.), over positive factors
    // that the complex product's modulus divides out.
    const double c2 = x0 * y1, s2 = az * d01, c3 = -x0 * y0, s3 = az * d00;
    const double c23 = c2 * c3 - s2 * s3, s23 = s2 * c3 + c2 * s3;
    const double m23 = std::sqrt(c23 * c23 + s23 * s23);  // no overflow: float coordinates to the 4th power
    q.cos_k = c23 / m23;                                  // cos(2 pi - g) = cos g, sin(2 pi - g) = -sin g
    q.sin_k = -s23 / m23;
    q.pdf = float(1.0 / q.solid_angle);
    q.b0 = -y0 / std::sqrt(z2 + y0 * y0);  // the z of the unit normals of the edges y = y0 and y = y1
    q.b0_sq_minus_1 = -z2 / (z2 + y0 * y0);
    q.b1 = y1 / std::sqrt(z2 + y1 * y1);
    // A sample is q.o + x q.x + y q.y + z0 q.z in double: its rounding is a few ulps of those magnitudes.
    q.err = point_err_ + glm::vec3(float(32.0 * DBL_EPSILON * (max_abs(q.o) + glm::length(d) + l1 + l2)));
    return q;
}

ShapeSample Rect::sample_solid_angle(const SphericalRect& q, const glm::vec2& u) const {
    if (!(q.solid_angle > 0.0)) return {};
    // x from u.x: the area of the sub-rectangle [x0, xu] is u.x of the whole.
    // au = k + u.x solid_angle, by its cosine and sine.
    const double a = double(u.x) * q.solid_angle, ca = std::cos(a), sa = std::sin(a);
    const double cos_au = q.cos_k * ca - q.sin_k * sa, sin_au = q.sin_k * ca + q.cos_k * sa;
    const double fu = (cos_au * q.b0 - q.b1) / sin_au;
    // Urena et al.'s cu = sign(fu) / sqrt(fu^2 + b0^2) and xu = -cu z0 /
    // sqrt(1 - cu^2) in one step: xu = -sign(fu) z0 / sqrt(fu^2 + b0^2 - 1),
    // b0^2 - 1 = -z0^2 / (z0^2 + y0^2) from the setup. A sum at or below 0
    // (rounding where xu runs off to infinity) takes the edge fu's sign points to.
    const double f2 = fu * fu + q.b0_sq_minus_1;
    double xu = std::copysign(q.z0, fu) / std::sqrt(f2);  // z0 < 0: -sign(fu) z0 = copysign(|z0|, fu)
    if (std::isnan(fu))
        xu = u.x < 0.5f ? q.x0 : q.x1;
    else
        xu = f2 > 0.0 ? std::clamp(xu, q.x0, q.x1) : (fu > 0.0 ? q.x1 : q.x0);
    // y from u.y, uniform in the height h = y / sqrt(x^2 + y^2 + z^2) along that column.
    const double d2 = xu * xu + q.z0 * q.z0, d = std::sqrt(d2);
    const double h0 = q.y0 / std::sqrt(d2 + q.y0 * q.y0), h1 = q.y1 / std::sqrt(d2 + q.y1 * q.y1);
    const double hv = h0 + double(u.y) * (h1 - h0), hv2 = hv * hv;
    const double yv = hv2 < 1.0 - 1e-12 ? std::clamp(hv * d / std::sqrt(1.0 - hv2), q.y0, q.y1) : q.y1;
    // z0 (z_sign frame_z_) as (z0 z_sign) frame_z_: the same bits (a sign is exact).
    const glm::dvec3 p = q.o + xu * frame_x_ + yv * frame_y_ + (q.z0 * q.z_sign) * frame_z_;
    return {glm::vec3(p), normal, q.pdf, q.err};
}

}  // namespace rt
