#pragma once
// A parallelogram with perpendicular edges (a rectangle): corner + s edge1 +
// t edge2 for s, t in [0, 1]. Its outside is the side edge1 x edge2 points to.
// Rectangular area lights are Rects; they sample themselves for shadow rays.
#include <glm/ext/vector_double3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "geometry/object.h"
#include "geometry/shape_sample.h"

namespace rt {

// The rectangle as seen from a reference point (Urena et al.'s setup, in
// the rectangle's frame: x, y along the edges, z toward the point's side so
// z0 < 0; the frame is the Rect's, z times z_sign): computed once per
// shading point, then sampled many times.
struct SphericalRect {
    glm::dvec3 o;       // the reference point
    double z_sign = 1;  // -1 where the Rect's z is turned toward the point
    double z0 = 0, x0 = 0, y0 = 0, x1 = 0, y1 = 0, b0 = 0, b1 = 0;
    double cos_k = 1, sin_k = 0;  // the start angle of the sampling's x (Urena et al.'s k)
    double b0_sq_minus_1 = 0;     // b0^2 - 1, without its cancellation
    double solid_angle = 0;       // 0 when the point lies in the rectangle's plane
    float pdf = 0;                // float(1 / solid_angle) when solid_angle > 0
    glm::vec3 err{0.0f};  // bound on a sample point's error (offset.h): the rectangle's, plus the frame's rounding
};

class Rect final : public Object {
public:
    // edge1, edge2: non-zero, perpendicular (the loader checks, within 1e-6 relative).
    Rect(const glm::vec3& corner, const glm::vec3& edge1, const glm::vec3& edge2);

    bool intersect(const Ray& ray, Hit& hit) const override;
    Aabb bounds() const override;
    SurfacePoint surface(const Ray& ray, const Hit& hit) const override;

    float area() const { return area_; }
    // (s, t) of the point corner + s edge1 + t edge2 nearest p: a hit's (hit.u, hit.v), a texture's (u, v).
    glm::vec2 uv_at(const glm::vec3& p) const {
        const glm::vec3 d = p - corner;
        return {d.x * s_axis_.x + d.y * s_axis_.y + d.z * s_axis_.z,
                d.x * t_axis_.x + d.y * t_axis_.y + d.z * t_axis_.z};
    }
    // Uniform over the area: u in [0, 1)^2 maps to corner + u.x edge1 + u.y edge2; pdf per area.
    ShapeSample sample_area(const glm::vec2& u) const;
    // Uniform over the solid angle the rectangle subtends from ref (Urena,
    // Fajardo and King, "An Area-Preserving Parametrization for Spherical
    // Rectangles", EGSR 2013), in double; pdf per steradian, 1 / solid angle.
    // u keeps its stratification: the map preserves area. pdf = 0 when ref
    // lies in the rectangle's plane.
    // In two steps: the setup once per reference point, then each sample.
    SphericalRect spherical(const glm::vec3& ref) const;
    // p lies behind the rectangle's plane (against its normal) by more than
    // float rounding can move a point sampled on it: from p every such point
    // is seen from its back (one-sided lights give p nothing).
    bool behind(const glm::vec3& p) const;
    ShapeSample sample_solid_angle(const SphericalRect& q, const glm::vec2& u) const;

    glm::vec3 corner, edge1, edge2;
    glm::vec3 normal;  // unit edge1 x edge2

private:
    float area_;
    glm::vec3 s_axis_, t_axis_;  // edge / |edge|^2: s = dot(p - corner, s_axis_)
    glm::vec3 point_err_;        // a bound on the error of any sample point (offset.h), from the corners
    // spherical()'s frame, the same for every reference point: the unit
    // edges and their cross product (before its turn toward the point), the edges' lengths.
    glm::dvec3 frame_x_, frame_y_, frame_z_;
    double length1_, length2_;
};

}  // namespace rt
