#pragma once
// Watertight ray/triangle intersection: Woop, Benthin and Wald, "Watertight
// Ray/Triangle Intersection", JCGT 2(1), 2013. The triangle is moved into a
// frame where the ray runs along +z from the origin (a translation, a
// permutation of the axes and a shear, all per ray), and the 2-D edge
// functions U, V, W of the origin against the triangle's edges decide the
// hit. An edge shared by two triangles gives both the same edge function
// (computed from the same two vertices the same way) with opposite signs, so
// no ray passes between them; an edge function of exactly zero is recomputed
// in double, where the products are exact. No epsilon: nothing is lost on
// small models, and nothing is added.
//
// The distance is then held to be conservatively positive (pbrt-v4's
// bound): t must exceed the rounding error of t itself, so a ray leaving
// the triangle from a point just off it (offset.h) does not hit it again.
// Where float cannot tell, the test is redone in double.
#include <cmath>
#include <cstdint>

#include <glm/vec3.hpp>

#include "base/platform.h"
#include "math/ray.h"
#include "math/simd.h"

// The float test is inlined into the mesh's traversal loop; its double
// retest, rare, stays out of line so it does not bloat that loop.

namespace rt {

// What every triangle test of one ray shares: computed once per ray.
struct TriangleRay {
    glm::vec3 origin;
    int kx = 0, ky = 1, kz = 2;    // the axes: kz where |dir| is largest, kx and ky keeping the winding
    float sx = 0, sy = 0, sz = 1;  // the shear taking dir to +z

    explicit TriangleRay(const Ray& ray) : origin(ray.origin) {
        const float ax = std::fabs(ray.dir.x), ay = std::fabs(ray.dir.y), az = std::fabs(ray.dir.z);
        kz = ax > ay ? (ax > az ? 0 : 2) : (ay > az ? 1 : 2);
        kx = kz == 2 ? 0 : kz + 1;
        ky = kx == 2 ? 0 : kx + 1;
        if (ray.dir[kz] < 0.0f) {
            const int k = kx;
            kx = ky;
            ky = k;
        }
        sx = ray.dir[kx] / ray.dir[kz];
        sy = ray.dir[ky] / ray.dir[kz];
        sz = 1.0f / ray.dir[kz];
    }
};

// The largest of three floats, inline (std::fmax is a library call here).
inline float max_of(float a, float b, float c) {
    const float ab = a > b ? a : b;
    return ab > c ? ab : c;
}

// gamma(n) of Higham's error analysis for float: n u / (1 - n u), u = 2^-24.
constexpr float float_gamma(int n) { return float(n) * 0x1p-24f / (1.0f - float(n) * 0x1p-24f); }

namespace detail {

// The same test in double, for the hits float cannot vouch for: t within its
// own error bound of 0 (a ray leaving the triangle, or a hit at a grazing
// angle, where the edge functions' rounding is as large as the determinant:
// 19 of 200,000 hits on the bunny were lost to the float bound). In double
// the differences and products are exact or nearly, and the bound is 1e-16
// of the magnitudes: a ray that truly leaves the plane still gets no hit.
RT_NOINLINE inline bool intersect_triangle_double(const TriangleRay& r, const glm::vec3& p0, const glm::vec3& p1,
                                                  const glm::vec3& p2, float tmax, float& t, float& u, float& v) {
    const double o[3] = {r.origin.x, r.origin.y, r.origin.z};
    const double sx = double(r.sx), sy = double(r.sy), sz = double(r.sz);
    double x[3], y[3], z[3], zu[3];
    const glm::vec3* p[3] = {&p0, &p1, &p2};
    for (int i = 0; i < 3; ++i) {
        const double ax = double((*p[i])[r.kx]) - o[r.kx], ay = double((*p[i])[r.ky]) - o[r.ky],
                     az = double((*p[i])[r.kz]) - o[r.kz];
        x[i] = ax - sx * az;
        y[i] = ay - sy * az;
        z[i] = sz * az;
        zu[i] = std::fabs(az);
    }
    const double e0 = x[2] * y[1] - y[2] * x[1], e1 = x[0] * y[2] - y[0] * x[2], e2 = x[1] * y[0] - y[1] * x[0];
    if ((e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0)) return false;
    const double det = e0 + e1 + e2;
    if (!(det != 0.0)) return false;
    const double tt = (e0 * z[0] + e1 * z[1] + e2 * z[2]) / det;
    // pbrt-v4's bound with double's unit roundoff (gamma(n) = n u / (1 - n u), u = 2^-53).
    auto g = [](int n) { return double(n) * 0x1p-53 / (1.0 - double(n) * 0x1p-53); };
    auto mx = [](const double* a) { return std::fmax(std::fabs(a[0]), std::fmax(std::fabs(a[1]), std::fabs(a[2]))); };
    const double max_z = mx(z), max_zu = std::fmax(zu[0], std::fmax(zu[1], zu[2])), max_x = mx(x), max_y = mx(y);
    const double max_e = std::fmax(std::fabs(e0), std::fmax(std::fabs(e1), std::fabs(e2)));
    const double dz = g(3) * max_z, dx = g(5) * (max_x + max_zu), dy = g(5) * (max_y + max_zu);
    const double de = 2.0 * (g(2) * max_x * max_y + dy * max_x + dx * max_y);
    const double dt = 3.0 * (g(3) * max_e * max_z + de * max_z + dz * max_e) / std::fabs(det);
    if (!(tt > dt) || !(tt < double(tmax))) return false;
    t = float(tt);
    if (!(t > 0.0f) || !(t < tmax)) return false;
    u = float(e1 / det);
    v = float(e2 / det);
    return true;
}

}  // namespace detail

// The hit of triangle (p0, p1, p2) at a distance in (0, tmax): t, and the
// barycentric coordinates of p1 (u) and p2 (v). Rays of any direction length
// (t is in units of it); a zero, NaN or infinite direction never hits.
RT_ALWAYS_INLINE bool intersect_triangle(const TriangleRay& r, const glm::vec3& p0, const glm::vec3& p1,
                                         const glm::vec3& p2, float tmax, float& t, float& u, float& v) {
    const glm::vec3 a = p0 - r.origin, b = p1 - r.origin, c = p2 - r.origin;
    const float ax = a[r.kx] - r.sx * a[r.kz], ay = a[r.ky] - r.sy * a[r.kz];
    const float bx = b[r.kx] - r.sx * b[r.kz], by = b[r.ky] - r.sy * b[r.kz];
    const float cx = c[r.kx] - r.sx * c[r.kz], cy = c[r.ky] - r.sy * c[r.kz];
    float e0 = cx * by - cy * bx;  // weight of p0
    float e1 = ax * cy - ay * cx;  // of p1
    float e2 = bx * ay - by * ax;  // of p2
    if (e0 == 0.0f || e1 == 0.0f || e2 == 0.0f) {
        e0 = float(double(cx) * double(by) - double(cy) * double(bx));
        e1 = float(double(ax) * double(cy) - double(ay) * double(cx));
        e2 = float(double(bx) * double(ay) - double(by) * double(ax));
    }
    // The edge functions' rounding (pbrt-v4's bound; z as it entered the shear of
    // x and y, |sx|, |sy| <= 1): a sign within it is not certain.
    const float max_zu = max_of(std::fabs(a[r.kz]), std::fabs(b[r.kz]), std::fabs(c[r.kz]));
    const float max_x = max_of(std::fabs(ax), std::fabs(bx), std::fabs(cx));
    const float max_y = max_of(std::fabs(ay), std::fabs(by), std::fabs(cy));
    const float dx = float_gamma(5) * (max_x + max_zu), dy = float_gamma(5) * (max_y + max_zu);
    const float de = 2.0f * (float_gamma(2) * max_x * max_y + dy * max_x + dx * max_y);
    if ((e0 < 0.0f || e1 < 0.0f || e2 < 0.0f) && (e0 > 0.0f || e1 > 0.0f || e2 > 0.0f)) {
        // A miss when every sign is certain; else double decides, as it will for the
        // neighbour across that edge (float alone lost grazing rays between the two).
        if (max_of(-std::fabs(e0), -std::fabs(e1), -std::fabs(e2)) < -de) return false;
        return detail::intersect_triangle_double(r, p0, p1, p2, tmax, t, u, v);
    }
    const float det = e0 + e1 + e2;
    if (!(det != 0.0f)) return false;  // also NaN
    const float az = r.sz * a[r.kz], bz = r.sz * b[r.kz], cz = r.sz * c[r.kz];
    const float scaled = e0 * az + e1 * bz + e2 * cz;  // t * det
    if (det < 0.0f ? (scaled >= 0.0f || scaled < tmax * det) : (scaled <= 0.0f || scaled > tmax * det)) return false;
    const float inv = 1.0f / det;
    const float tt = scaled * inv;
    // t's own rounding error (pbrt-v4, Triangle::Intersect): hits closer than it are not trusted.
    const float max_z = max_of(std::fabs(az), std::fabs(bz), std::fabs(cz));
    const float max_e = max_of(std::fabs(e0), std::fabs(e1), std::fabs(e2));
    const float dz = float_gamma(3) * max_z;
    const float dt = 3.0f * (float_gamma(3) * max_e * max_z + de * max_z + dz * max_e) * std::fabs(inv);
    if (!(tt < tmax)) return false;
    if (!(tt > dt)) return detail::intersect_triangle_double(r, p0, p1, p2, tmax, t, u, v);
    t = tt;
    u = e1 * inv;
    v = e2 * inv;
    return true;
}

// W triangles side by side, one ray: intersect_triangle's float test, lane by
// lane in the same operations and order (the build contracts nothing:
// -ffp-contract=off), so a lane it decides gets the same answer bit for bit
// (Embree's Triangle4/8 leaves; tested in TriangleLanes.*). The lanes it
// cannot decide are those intersect_triangle sends to double (an edge
// function of zero, a sign within its rounding, t within its own error of
// 0): they come back as slow, and the caller runs intersect_triangle on each.
// p: vertex, axis, lane (mesh.h's TriangleBlock).
template <int W>
struct TriangleLanes {
    unsigned hit = 0, slow = 0;          // lanes hit in (0, tmax); lanes left to intersect_triangle
    alignas(32) float t[W], u[W], v[W];  // of the hit lanes, as intersect_triangle's
};

template <int W>
RT_ALWAYS_INLINE void intersect_triangles(const TriangleRay& r, const float (&p)[3][3][W], float tmax,
                                          TriangleLanes<W>& out) {
    using F = Float<W>;
    using M = Mask<W>;
    const F zero(0.0f), sx(r.sx), sy(r.sy), sz(r.sz), bound(tmax);
    const F ox(r.origin[r.kx]), oy(r.origin[r.ky]), oz(r.origin[r.kz]);
    auto at = [&](int vertex, int axis) { return F::load(p[vertex][axis]); };
    auto max3 = [](F a, F b, F c) { return max(max(a, b), c); };  // max_of's order
    const F a_z = at(0, r.kz) - oz, b_z = at(1, r.kz) - oz, c_z = at(2, r.kz) - oz;
    const F ax = (at(0, r.kx) - ox) - sx * a_z, ay = (at(0, r.ky) - oy) - sy * a_z;
    const F bx = (at(1, r.kx) - ox) - sx * b_z, by = (at(1, r.ky) - oy) - sy * b_z;
    const F cx = (at(2, r.kx) - ox) - sx * c_z, cy = (at(2, r.ky) - oy) - sy * c_z;
    const F e0 = cx * by - cy * bx, e1 = ax * cy - ay * cx, e2 = bx * ay - by * ax;
    auto is_zero = [&](F e) { return (e <= zero) & (e >= zero); };
    M slow = is_zero(e0) | is_zero(e1) | is_zero(e2);
    const F max_zu = max3(abs(a_z), abs(b_z), abs(c_z));
    const F max_x = max3(abs(ax), abs(bx), abs(cx)), max_y = max3(abs(ay), abs(by), abs(cy));
    const F dx = F(float_gamma(5)) * (max_x + max_zu), dy = F(float_gamma(5)) * (max_y + max_zu);
    const F de = F(2.0f) * (F(float_gamma(2)) * max_x * max_y + dy * max_x + dx * max_y);
    // Mixed signs: a miss when every sign is certain, else slow. (0 - x is
    // -x up to the sign of a zero, which no comparison below sees.)
    const M mixed = ((e0 < zero) | (e1 < zero) | (e2 < zero)) & ((e0 > zero) | (e1 > zero) | (e2 > zero));
    slow = slow | (mixed & ~(max3(zero - abs(e0), zero - abs(e1), zero - abs(e2)) < zero - de));
    const F det = e0 + e1 + e2;
    M live = ~slow & ~mixed & ((det < zero) | (det > zero));  // det != 0, not NaN
    const F az = sz * a_z, bz = sz * b_z, cz = sz * c_z;
    const F scaled = e0 * az + e1 * bz + e2 * cz;
    const F reach = bound * det;
    const M negative = det < zero;
    live = live &
           ~((negative & ((scaled >= zero) | (scaled < reach))) | (~negative & ((scaled <= zero) | (scaled > reach))));
    const F inv = F(1.0f) / det;
    const F tt = scaled * inv;
    const F max_z = max3(abs(az), abs(bz), abs(cz)), max_e = max3(abs(e0), abs(e1), abs(e2));
    const F dz = F(float_gamma(3)) * max_z;
    const F dt = F(3.0f) * (F(float_gamma(3)) * max_e * max_z + de * max_z + dz * max_e) * abs(inv);
    live = live & (tt < bound);
    const M trusted = tt > dt;
    out.hit = (live & trusted).bits();
    out.slow = (slow | (live & ~trusted)).bits();
    tt.store(out.t);
    (e1 * inv).store(out.u);
    (e2 * inv).store(out.v);
}

}  // namespace rt
