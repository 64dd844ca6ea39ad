#pragma once
// Origins of secondary rays, from per-hit error bounds (pbrt-v4, "Physically
// Based Rendering", 4th ed., section 6.8.6): a shape computes its hit point
// in double and rounds it, so it knows how far at most the float point lies
// from the exact surface in each coordinate (SurfacePoint::err). The new
// ray's origin moves along the normal just past that error box, plus one ulp
// in each coordinate the normal moves, for the rounding of the move. The
// step is a few ulps of the point's own coordinates at every scale: no acne,
// and a gap of 1e-3 of a scene's size is kept from 1e-4 to 1e6 units and far
// from the origin (bench/stability.sh charts it), where a fixed step (Ray
// Tracing Gems ch. 6: 256 ulps, or 1.5e-5 absolute near the origin) jumps
// such gaps in small scenes.
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>

#include <glm/ext/vector_double3.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace rt {

// The next float above and below v (pbrt's NextFloatUp / NextFloatDown), in
// integer arithmetic: std::nextafter is a library call, and these run a few
// times per hit point and light sample. Infinities stay; -0 counts as 0.
inline float next_float_up(float v) {
    if (v == INFINITY) return v;
    if (v == 0.0f) v = 0.0f;
    const std::uint32_t bits = std::bit_cast<std::uint32_t>(v);
    return std::bit_cast<float>(v >= 0.0f ? bits + 1u : bits - 1u);
}
inline float next_float_down(float v) {
    if (v == -INFINITY) return v;
    if (v == 0.0f) v = -0.0f;
    const std::uint32_t bits = std::bit_cast<std::uint32_t>(v);
    return std::bit_cast<float>(v <= 0.0f ? bits + 1u : bits - 1u);
}

// The error bound of p, a double point `exact` rounded to float, when
// `exact` is itself within exact_err of the true point in each coordinate.
// One ulp of each coordinate (twice the rounding), and never below 2^-100, so
// an offset is never a denormal that flush-to-zero would erase.
inline glm::vec3 point_error(const glm::vec3& p, double exact_err) {
    const float e = float(exact_err) * (1.0f + FLT_EPSILON);
    glm::vec3 err;
    for (int a = 0; a < 3; ++a) {
        const float m = std::fabs(p[a]);
        const float bound = (next_float_up(m) - m) + e;
        err[a] = bound > 0x1p-100f ? bound : 0x1p-100f;  // also NaN: the floor
    }
    return err;
}

// The largest magnitude of a double vector's coordinates (error bounds scale with it).
inline double max_abs(const glm::dvec3& v) {
    const double x = std::fabs(v.x), y = std::fabs(v.y), z = std::fabs(v.z);
    const double xy = x > y ? x : y;
    return xy > z ? xy : z;
}

// n: unit normal on the side the new ray leaves toward; err: the point's bound.
inline glm::vec3 offset_origin(const glm::vec3& p, const glm::vec3& n, const glm::vec3& err) {
    const float d = std::fabs(n.x) * err.x + std::fabs(n.y) * err.y + std::fabs(n.z) * err.z;
    glm::vec3 out;
    for (int a = 0; a < 3; ++a) {
        if (n[a] == 0.0f) {
            out[a] = p[a];
        } else {
            const float moved = p[a] + d * n[a];
            out[a] = n[a] > 0.0f ? next_float_up(moved) : next_float_down(moved);
        }
    }
    return out;
}

}  // namespace rt
