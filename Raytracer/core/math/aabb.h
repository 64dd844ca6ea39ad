#pragma once
// Axis-aligned bounding box. An empty box has lo > hi; an unbounded object
// (a plane) reports infinite extents, which is how the structures recognise it.
#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include "math/simd.h"

namespace rt {

struct Aabb {
    glm::vec3 lo{std::numeric_limits<float>::infinity()};
    glm::vec3 hi{-std::numeric_limits<float>::infinity()};

    static Aabb infinite() {
        constexpr float inf = std::numeric_limits<float>::infinity();
        return {glm::vec3(-inf), glm::vec3(inf)};
    }
    bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
    bool bounded() const {
        return std::isfinite(lo.x) && std::isfinite(lo.y) && std::isfinite(lo.z) && std::isfinite(hi.x) &&
               std::isfinite(hi.y) && std::isfinite(hi.z);
    }
    void expand(const glm::vec3& p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    void expand(const Aabb& b) {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
    glm::vec3 extent() const { return hi - lo; }
    // Halves first: lo + hi overflows for boxes near the float limit. (The
    // result equals 0.5f * (lo + hi) bit for bit wherever that does not overflow.)
    glm::vec3 centroid() const { return 0.5f * lo + 0.5f * hi; }
    float area() const {
        const glm::vec3 e = extent();
        return 2.0f * (e.x * e.y + e.y * e.z + e.z * e.x);
    }
    // In double: finite for every finite box (the float area overflows beyond ~1e19).
    double area_double() const {
        const double x = double(hi.x) - lo.x, y = double(hi.y) - lo.y, z = double(hi.z) - lo.z;
        return 2.0 * (x * y + y * z + z * x);
    }
    // Grown outward by about 8 float ulps of its largest coordinate. Structures
    // store padded boxes, so no geometry lies on a stored face: a ray running
    // exactly along a face (where the slab test meets 0 * inf) can then only
    // miss geometry it would miss anyway.
    Aabb padded() const {
        Aabb b = *this;
        for (int a = 0; a < 3; ++a) {
            const float d = std::max(std::abs(lo[a]), std::abs(hi[a])) * 0x1p-20f + std::numeric_limits<float>::min();
            b.lo[a] -= d;
            b.hi[a] += d;
        }
        return b;
    }
    int longest_axis() const {
        const glm::vec3 e = extent();
        return e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
    }
};

// Slab test against [0, tmax]. inv_dir = 1 / dir per component, infinite for
// axis-parallel rays, which then hit or miss each slab exactly. Only a ray
// running exactly in a face plane (0 * inf = NaN) is undecided: it may
// report a hit or a miss, never NaN; padded() boxes make either harmless. far_widen (> 1)
// multiplies each slab's far distance to absorb rounding (see bvh.h's
// box_widen); 1 is the plain test. Returns the entry distance or +inf.
// Written once over N rays (math/simd.h) sharing one box: the lanes that
// hit, with their entry distances in t_entry. min and max take the layer's
// NaN rule, so a NaN slab distance gives way to the other operand.
// Lane k: box (lo, hi) lane k against ray lane k; one box for N rays
// (a packet) and one ray for N boxes (a wide node, bvh/wide.h) both run it.
template <int N>
inline Mask<N> slab_test(const Vec3<N>& lo, const Vec3<N>& hi, const Vec3<N>& origin, const Vec3<N>& inv_dir,
                         const Float<N>& tmax, const Float<N>& far_widen, Float<N>& t_entry) {
    const Float<N> tx0 = (lo.x - origin.x) * inv_dir.x, tx1 = (hi.x - origin.x) * inv_dir.x;
    const Float<N> ty0 = (lo.y - origin.y) * inv_dir.y, ty1 = (hi.y - origin.y) * inv_dir.y;
    const Float<N> tz0 = (lo.z - origin.z) * inv_dir.z, tz1 = (hi.z - origin.z) * inv_dir.z;
    t_entry = max(max(min(tx0, tx1), min(ty0, ty1)), max(min(tz0, tz1), Float<N>(0.0f)));
    const Float<N> t1 = min(min(min(max(tx0, tx1), max(ty0, ty1)), max(tz0, tz1)) * far_widen, tmax);
    return t_entry <= t1;
}
template <int N>
inline Mask<N> slab_test(const Aabb& b, const Vec3<N>& origin, const Vec3<N>& inv_dir, const Float<N>& tmax,
                         const Float<N>& far_widen, Float<N>& t_entry) {
    return slab_test<N>(Vec3<N>(b.lo), Vec3<N>(b.hi), origin, inv_dir, tmax, far_widen, t_entry);
}
inline float intersect_aabb(const Aabb& b, const glm::vec3& origin, const glm::vec3& inv_dir, float tmax,
                            float far_widen = 1.0f) {
    Float<1> t;
    return slab_test<1>(b, Vec3<1>(origin), Vec3<1>(inv_dir), tmax, Float<1>(far_widen), t).m
               ? t.v
               : std::numeric_limits<float>::infinity();
}

}  // namespace rt
