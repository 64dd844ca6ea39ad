#pragma once
// Axis-aligned bounding box. An empty box has lo > hi; an unbounded object
// (a plane) reports infinite extents, which is how the structures recognise it.
#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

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
        return std::isfinite(lo.x) && std::isfinite(lo.y) && std::isfinite(lo.z) &&
               std::isfinite(hi.x) && std::isfinite(hi.y) && std::isfinite(hi.z);
    }
    void expand(const glm::vec3& p) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
    void expand(const Aabb& b) { lo = glm::min(lo, b.lo); hi = glm::max(hi, b.hi); }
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
// running exactly in a face plane (0 * inf = NaN) is undecided: it reports a
// miss, never NaN; padded() boxes make that case harmless. far_widen (> 1)
// multiplies each slab's far distance to absorb rounding (see bvh.h's
// box_widen); 1 is the plain test. Returns the entry distance or +inf.
inline float intersect_aabb(const Aabb& b, const glm::vec3& origin, const glm::vec3& inv_dir, float tmax, float far_widen = 1.0f) {
    const float tx0 = (b.lo.x - origin.x) * inv_dir.x, tx1 = (b.hi.x - origin.x) * inv_dir.x;
    const float ty0 = (b.lo.y - origin.y) * inv_dir.y, ty1 = (b.hi.y - origin.y) * inv_dir.y;
    const float tz0 = (b.lo.z - origin.z) * inv_dir.z, tz1 = (b.hi.z - origin.z) * inv_dir.z;
    const float t0 = std::max(std::max(std::min(tx0, tx1), std::min(ty0, ty1)), std::max(std::min(tz0, tz1), 0.0f));
    const float t1 = std::min(std::min(std::min(std::max(tx0, tx1), std::max(ty0, ty1)), std::max(tz0, tz1)) * far_widen, tmax);
    return t0 <= t1 ? t0 : std::numeric_limits<float>::infinity();
}

}  // namespace rt
