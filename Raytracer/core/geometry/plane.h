#pragma once
#include <cmath>

#include <glm/ext/vector_double3.hpp>
#include <glm/geometric.hpp>

#include "geometry/object.h"
#include "math/simd.h"

namespace rt {

// Distance along ray to the plane through point with unit normal. A ray
// parallel to the plane (a zero denominator, or one so small that t
// overflows) gets NaN or infinity, which no range test (t > 0, t < tmax)
// admits: it never hits the plane, even lying in it (seen edge-on).
// The numerator (the origin's distance from the plane) decides the side: a
// ray leaving the plane from a point a few ulps off it (offset.h) must not
// hit it again. Its float rounding is at most gamma(3) of
// |point - origin| . |normal|, an ulp of the difference, which can exceed
// the offset when the plane's point lies far from the hit; within that
// bound the numerator is recomputed in double, where the differences and
// products are exact. Rays far from the plane (most) stay in float.
// The same for N planes at once (lane k: plane k; math/simd.h), lane by
// lane the bits of the one-plane form, which is this at N = 1.
template <int N>
inline Float<N> plane_distance(const Vec3<N>& point, const Vec3<N>& normal, const Ray& ray) {
    const Vec3<N> q = point - Vec3<N>(ray.origin);
    const Float<N> num = dot(q, normal);
    const Float<N> bound = Float<N>(4e-7f) * (abs(q.x * normal.x) + abs(q.y * normal.y) + abs(q.z * normal.z));
    const Float<N> den = dot(normal, Vec3<N>(ray.dir));
    Float<N> t = num / den;
    // Lanes near their plane (or NaN): the numerator in double.
    if (const unsigned near = (~(abs(num) > bound)).bits() & ((1u << N) - 1u); near != 0) [[unlikely]] {
        float out[N];
        t.store(out);
        for (int k = 0; k < N; ++k)
            if ((near >> k) & 1u) {
                const glm::dvec3 p(point.x.lane(k), point.y.lane(k), point.z.lane(k));
                const glm::dvec3 n(normal.x.lane(k), normal.y.lane(k), normal.z.lane(k));
                out[k] = float(glm::dot(p - glm::dvec3(ray.origin), n) / double(den.lane(k)));
            }
        t = Float<N>::load(out);
    }
    return t;
}
inline float plane_distance(const glm::vec3& point, const glm::vec3& normal, const Ray& ray) {
    return plane_distance<1>(Vec3<1>(point), Vec3<1>(normal), ray).lane(0);
}

// The surface point where ray meets that plane: the crossing in double,
// projected onto the plane, rounded, with its error bound (offset.h).
SurfacePoint plane_surface(const glm::vec3& point, const glm::vec3& normal, const Ray& ray, float t,
                           std::uint32_t material);

// An infinite, two-sided plane through `point` with unit `normal`. Unbounded:
// its bounds are infinite, so structures keep it outside their trees.
class Plane final : public Object {
public:
    Plane(const glm::vec3& point, const glm::vec3& normal);  // normal: finite, non-zero; normalised without overflow

    bool intersect(const Ray& ray, Hit& hit) const override;
    Aabb bounds() const override { return Aabb::infinite(); }
    SurfacePoint surface(const Ray& ray, const Hit& hit) const override;
    // World units from point along the first two axes of the normal's frame
    // (orthonormal_basis, math/frame.h): for normal +y, u along +x and v
    // along -z. No seam; a texture repeats.
    glm::vec2 uv(const Hit& hit, const SurfacePoint& sp) const override;

    glm::vec3 point;
    glm::vec3 normal;
};

}  // namespace rt
