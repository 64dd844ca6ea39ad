#pragma once
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <glm/ext/vector_double3.hpp>
#include <glm/vec2.hpp>

#include "base/platform.h"
#include "geometry/object.h"
#include "geometry/shape_sample.h"
#include "math/rays.h"
#include "math/simd.h"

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
// it only rejects lines that miss in exact arithmetic too. The aggregate's
// brute-force loop runs a line test of its own over arrays first, as a
// coarser filter before the exact test.
// Beyond the line test, for an origin clearly outside the sphere it also
// rejects "wholly behind" (centre behind) and "wholly beyond tmax" (the near
// root is at least c / (-b + r)), with the same margin: most tests of the huge
// walls end here, in float. NaN and infinity (squares overflow for |o| ~ 1e19)
// reject nothing and leave the decision to the double-precision test.
// Written once over N rays (math/simd.h): the lanes that may hit.
template <int N>
inline Mask<N> sphere_candidates(const glm::vec3& center, float radius, const Rays<N>& r, const Float<N>& tmax) {
    const Vec3<N> f = r.o - Vec3<N>(center);
    const Float<N> b = dot(f, r.d);  // the closest approach is at t = -b
    const float r2s = radius * radius;
    const Float<N> r2 = r2s, ff = dot(f, f);
    const Float<N> scale = r.oo + Float<N>(glm::dot(center, center)) + r2;
    const Float<N> rel = 1e-5f, margin = rel * scale;
    Mask<N> reject = r2 - (ff - b * b) + margin < Float<N>(0.0f);
    if (all(reject)) return ~reject;
    const Float<N> c = ff - r2;
    const Mask<N> outside = c > margin;
    if (any(outside)) {
        const Float<N> eb = rel * sqrt(scale);  // bound on the error of b
        const Float<N> reach = tmax * (eb - b + Float<N>(radius)) * Float<N>(1.0001f);
        reject = reject | (outside & ((b > eb) | (c - margin > reach)));
    }
    return ~reject;
}
// One ray: sphere_candidates<1>.
inline bool sphere_candidate(const glm::vec3& center, float radius, const Ray& ray, float tmax) {
    return sphere_candidates<1>(center, radius, Rays<1>(ray), tmax).m;
}

// The start of the exact test, in double, for N lanes (math/simd.h): the
// origin relative to the centre, f . d (b of the quadratic is its negation)
// and c. "Leaving" is outside with the centre behind, both roots behind:
// the cheapest rejection, and the one case the float test cannot decide (a
// shadow ray leaving the surface it starts on).
template <int N>
struct SphereStart {
    Double<N> fx, fy, fz, fd, r2, c;  // origin - centre; f . d; radius^2; c > 0: the origin is outside
    SphereStart(const glm::vec3& center, float radius, const Double<N>& ox, const Double<N>& oy, const Double<N>& oz,
                const Double<N>& dx, const Double<N>& dy, const Double<N>& dz) {
        auto all = [](double x) { return Double<N>::from([&](int) { return x; }); };
        fx = ox - all(center.x);
        fy = oy - all(center.y);
        fz = oz - all(center.z);
        fd = fx * dx + fy * dy + fz * dz;
        r2 = all(double(radius) * radius);
        c = fx * fx + fy * fy + fz * fz - r2;
    }
    // b = -(f . d) <= 0 is f . d >= 0 (NaN: false either way).
    unsigned leaving() const {
        const Double<N> zero = Double<N>::from([](int) { return 0.0; });
        return greater_bits(c, zero) & greater_equal_bits(fd, zero);
    }
};
// The lanes of r (set in lanes) that leave the sphere: SphereStart's test,
// two lanes per double operation.
template <int N>
RT_ALWAYS_INLINE unsigned sphere_leaving(const glm::vec3& center, float radius, const Rays<N>& r, unsigned lanes) {
    unsigned out = 0;
    for (int half = 0; half < N / 2; ++half) {
        if (((lanes >> (2 * half)) & 3u) == 0) continue;
        const SphereStart<2> s(center, radius, widen_half(r.o.x, half), widen_half(r.o.y, half),
                               widen_half(r.o.z, half), widen_half(r.d.x, half), widen_half(r.d.y, half),
                               widen_half(r.d.z, half));
        out |= s.leaving() << (2 * half);
    }
    return out & lanes;
}

inline bool intersect_sphere_exact(const glm::vec3& center, float radius, const Ray& ray, float tmax, float& t_out) {
    const double dx = ray.dir.x, dy = ray.dir.y, dz = ray.dir.z;
    const SphereStart<1> s(center, radius, {{double(ray.origin.x)}}, {{double(ray.origin.y)}}, {{double(ray.origin.z)}},
                           {{dx}}, {{dy}}, {{dz}});
    if (s.leaving()) return false;
    const double fx = s.fx.v[0], fy = s.fy.v[0], fz = s.fz.v[0], b = -s.fd.v[0], r2 = s.r2.v[0], c = s.c.v[0];
    const double a = dx * dx + dy * dy + dz * dz;
    const double inv_a = 2.0 - a;  // 1/a to within (a - 1)^2: directions are unit to float rounding
    const double k = b * inv_a;
    const double lx = fx + k * dx, ly = fy + k * dy, lz = fz + k * dz;
    const double disc = r2 - (lx * lx + ly * ly + lz * lz);
    if (disc < 0.0) return false;
    // Outside: the near root c / q >= c / (b + r) since q <= b + r (a ~ 1), so
    // a sphere wholly beyond tmax needs no square root.
    if (c > 0.0 && c >= double(tmax) * (b + 1.000001 * radius)) return false;
    const double q = b + std::copysign(std::sqrt(a * disc), b);
    double t;
    if (c > 0.0) {
        // Outside, ahead: the near root c / q, q > 0.
        if (c >= double(tmax) * q) return false;
        t = c / q;
    } else if (q > 0.0) {
        t = q * inv_a;  // inside: the far root
    } else {
        if (q == 0.0) return false;  // on the surface at a tangent point
        t = c / q;                   // inside: the far root
    }
    // The contract is a float distance in (0, tmax): float(t) can round to 0
    // (t ~ 1e-46) or overflow to infinity (t > 3.4e38, near the float limit).
    t_out = float(t);
    return t_out > 0.0f && t_out < tmax;
}

inline bool intersect_sphere(const glm::vec3& center, float radius, const Ray& ray, float tmax, float& t_out) {
    return sphere_candidate(center, radius, ray, tmax) && intersect_sphere_exact(center, radius, ray, tmax, t_out);
}

// The cone of directions from a reference point that meet a sphere:
// computed once per shading point, then sampled many times.
struct SphereCone {
    glm::dvec3 ref{0.0}, axis{0.0}, x{0.0}, y{0.0};  // axis: unit, toward the centre; x, y complete the frame
    double sin2_max = 0, sin_max = 0, cos_max = 0, one_minus_cos_max = 0;  // of the half-angle theta_max
    double inv_sin_max = 0, inv_sin2_max = 0;  // their reciprocals, once per point instead of per sample
    float pdf = 0;                             // 1 / solid angle
    bool outside = false;                      // false: ref inside the sphere (no cone)
};

// Surface data at a hit on the sphere of this centre (Sphere and SphereSet).
SurfacePoint sphere_surface(const glm::vec3& center, float radius, const Ray& ray, const Hit& hit,
                            std::uint32_t material);
// A sphere's (u, v) at p, the direction d = (p - center) / radius in
// spherical angles: u = phi / 2 pi, phi = atan2(d.z, d.x) taken in [0, 2 pi)
// (u = 0 toward +x, 0.25 toward +z; the seam where u wraps from 1 to 0 is the
// half circle toward +x); v = theta / pi, theta = acos(d.y) (v = 0 at the +y
// pole, 1 at the -y pole).
glm::vec2 sphere_uv(const glm::vec3& center, float radius, const glm::vec3& p);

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
    SphereList spheres() const override { return {true, &center, 1, radius}; }
    SurfacePoint surface(const Ray& ray, const Hit& hit) const override;
    glm::vec2 uv(const Hit&, const SurfacePoint& sp) const override { return sphere_uv(center, radius, sp.p); }

    float area() const;
    // Uniform over the whole surface (half of it faces away from any outside
    // point); pdf per area.
    ShapeSample sample_area(const glm::vec2& u) const;
    // Uniform over the cone of directions from ref that meet the sphere
    // (pbrt-v4's Sphere::Sample, with its small-angle form), in double: the
    // point on the visible cap; pdf per steradian. pdf = 0 when ref lies
    // inside (the outward emitter is not seen from there).
    // In two steps: the cone once per reference point, then each sample.
    SphereCone cone(const glm::vec3& ref) const;
    ShapeSample sample_solid_angle(const SphereCone& c, const glm::vec2& u) const;

    glm::vec3 center;
    float radius;  // > 0
};

}  // namespace rt
