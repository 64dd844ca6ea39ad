// Ray/object intersection: spheres from every side, the huge-sphere precision
// case against the textbook formula, planes, and ray-origin offsets (the slab
// test: tests/math/test_aabb.cpp).
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "bvh/bvh.h"
#include "geometry/plane.h"
#include "geometry/sphere.h"
#include "math/aabb.h"
#include "math/offset.h"

using namespace rt;

namespace {

float hit_t(const Object& o, const Ray& r, float tmax = INFINITY) {
    Hit h;
    h.t = tmax;
    return o.intersect(r, h) ? h.t : -1.0f;
}

// The textbook quadratic in float, as most small renderers write it (and as
// the original did): the method our tests show failing.
bool naive_sphere(const glm::vec3& c, float r, const Ray& ray, float& t) {
    const glm::vec3 oc = ray.origin - c;
    const float b = glm::dot(oc, ray.dir);
    const float cc = glm::dot(oc, oc) - r * r;
    const float disc = b * b - cc;
    if (disc < 0) return false;
    const float s = std::sqrt(disc);
    t = -b - s > 0 ? -b - s : -b + s;
    return t > 0;
}

// Reference distance in long double from the same float ray.
long double exact_sphere(const glm::vec3& c, float r, const Ray& ray) {
    long double f[3], d[3], b = 0, ff = 0, dd = 0;
    for (int i = 0; i < 3; ++i) {
        f[i] = (long double)ray.origin[i] - c[i];
        d[i] = ray.dir[i];
        b += f[i] * d[i];
        ff += f[i] * f[i];
        dd += d[i] * d[i];
    }
    const long double disc = b * b - dd * (ff - (long double)r * r);
    if (disc < 0) return -1;
    return (-b - std::sqrt(disc)) / dd;
}

}  // namespace

TEST(Sphere, FromOutside) {
    Sphere s({0, 0, 10}, 2);
    EXPECT_FLOAT_EQ(hit_t(s, {{0, 0, 0}, {0, 0, 1}}), 8.0f);
    EXPECT_FLOAT_EQ(hit_t(s, {{0, 0, 20}, {0, 0, -1}}), 8.0f);
    // Beyond tmax: no hit.
    EXPECT_LT(hit_t(s, {{0, 0, 0}, {0, 0, 1}}, 7.9f), 0.0f);
}

TEST(Sphere, FromInsideHitsTheFarSide) {
    Sphere s({0, 0, 0}, 2);
    EXPECT_FLOAT_EQ(hit_t(s, {{0, 0, 0}, {1, 0, 0}}), 2.0f);
    // Inside and behind the centre (the case the original missed).
    EXPECT_FLOAT_EQ(hit_t(s, {{0, 0, -1.5f}, {0, 0, -1}}), 0.5f);
    EXPECT_FLOAT_EQ(hit_t(s, {{0, 0, -1.5f}, {0, 0, 1}}), 3.5f);
    const SurfacePoint sp = s.surface({{0, 0, -1.5f}, {0, 0, 1}}, Hit{3.5f, 0, 0, 0, 0});
    EXPECT_FALSE(sp.front);
    EXPECT_FLOAT_EQ(sp.n.z, -1.0f);  // faces back toward the ray
}

TEST(Sphere, Tangent) {
    Sphere s({0, 0, 10}, 1);
    EXPECT_GT(hit_t(s, {{0.9999f, 0, 0}, {0, 0, 1}}), 9.9f);
    EXPECT_LT(hit_t(s, {{1.0001f, 0, 0}, {0, 0, 1}}), 0.0f);
}

TEST(Sphere, BehindTheRayIsMissed) {
    Sphere s({0, 0, -10}, 1);
    EXPECT_LT(hit_t(s, {{0, 0, 0}, {0, 0, 1}}), 0.0f);
}

TEST(Sphere, OriginOnTheSurface) {
    Sphere s({0, 0, 0}, 1);
    EXPECT_LT(hit_t(s, {{0, 0, -1}, {0, 0, -1}}), 0.0f);          // leaving: nothing
    EXPECT_NEAR(hit_t(s, {{0, 0, -1}, {0, 0, 1}}), 2.0f, 1e-6f);  // entering: far side
}

// Radius 1e5, viewed from 1e3 to 1e5 units away at many angles: our distance
// stays within a few float ulps of the exact one; the textbook float formula
// is off by orders of magnitude more (hundredths of a unit at 1e3).
TEST(Sphere, HugeSphereIsHitAtTheRightPlace) {
    const glm::vec3 c(0, -101000, 500);
    const float r = 100000;
    Sphere s(c, r);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1, 1);
    double worst_ours = 0, worst_naive = 0;
    for (float dist : {1e3f, 3e3f, 1e4f, 3e4f, 1e5f}) {
        for (int i = 0; i < 500; ++i) {
            // Origin `dist` above the surface, direction into the lower hemisphere.
            const glm::vec3 o(u(rng) * 500, -1000 + dist, 500 + u(rng) * 500);
            glm::vec3 d(u(rng), -1.0f - std::abs(u(rng)), u(rng));
            d = glm::normalize(d);
            const Ray ray{o, d};
            const long double exact = exact_sphere(c, r, ray);
            if (exact < 0) continue;  // the ray passes beside the sphere
            const float t = hit_t(s, ray);
            ASSERT_GT(t, 0.0f);
            worst_ours = std::max(worst_ours, double(std::abs(t - exact) / exact));
            float tn;
            if (naive_sphere(c, r, ray, tn)) worst_naive = std::max(worst_naive, double(std::abs(tn - exact) / exact));
            // The hit point lies on the sphere within the rounding of o + t d.
            const glm::vec3 p = ray.at(t);
            const double on = glm::length(glm::dvec3(p) - glm::dvec3(c)) - r;
            const float m = std::max({std::abs(o.x), std::abs(o.y), std::abs(o.z), t});
            EXPECT_LE(std::abs(on), 4.0 * (std::nextafter(m, INFINITY) - m)) << "distance " << dist;
        }
    }
    EXPECT_LT(worst_ours, 1.2e-7);            // 2 ulps of float: the rounding of t itself
    EXPECT_GT(worst_naive, 20 * worst_ours);  // where the textbook formula breaks
    std::printf("worst relative distance error: ours %.2e, textbook float %.2e\n", worst_ours, worst_naive);
    RecordProperty("worst_relative_error_ours", std::to_string(worst_ours));
    RecordProperty("worst_relative_error_textbook", std::to_string(worst_naive));
}

TEST(Plane, Hits) {
    Plane p({0, 1, 0}, {0, 2, 0});  // normal is normalised
    EXPECT_FLOAT_EQ(p.normal.y, 1.0f);
    EXPECT_FLOAT_EQ(hit_t(p, {{0, 5, 0}, {0, -1, 0}}), 4.0f);
    // Two-sided: from below too, normal flipped toward the ray.
    EXPECT_FLOAT_EQ(hit_t(p, {{3, -1, 2}, {0, 1, 0}}), 2.0f);
    const SurfacePoint sp = p.surface({{3, -1, 2}, {0, 1, 0}}, Hit{2.0f, 0, 0, 0, 0});
    EXPECT_FALSE(sp.front);
    EXPECT_FLOAT_EQ(sp.n.y, -1.0f);
}

TEST(Plane, EdgeCases) {
    Plane p({0, 0, 0}, {0, 1, 0});
    EXPECT_LT(hit_t(p, {{0, 1, 0}, {1, 0, 0}}), 0.0f);  // parallel above
    EXPECT_LT(hit_t(p, {{0, 0, 0}, {1, 0, 0}}), 0.0f);  // inside the plane: edge-on, no NaN hit
    EXPECT_LT(hit_t(p, {{0, 1, 0}, {0, 1, 0}}), 0.0f);  // pointing away
    const glm::vec3 grazing = glm::normalize(glm::vec3(1, -1e-6f, 0));
    EXPECT_NEAR(hit_t(p, {{0, 1, 0}, grazing}), 1e6f, 1e2f);  // grazing: far but finite
    EXPECT_FALSE(p.bounds().bounded());
}

// A ray leaving a surface from the offset origin never re-hits that surface,
// on a huge sphere far from the origin as on a small one near it, and on
// spheres from 1e-4 to 1e4 units: leaving outward it misses the sphere, and
// leaving inward (into glass) it meets the far side, never its own point.
// Without the offset the huge sphere shadows itself.
TEST(Offset, NoSelfIntersection) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1, 1);
    for (auto [c, r] : {std::pair{glm::vec3(0, -101000, 500), 1e5f}, std::pair{glm::vec3(0.1f, 0.2f, 0.3f), 0.5f},
                        std::pair{glm::vec3(3e4f, 0, 0), 15.0f}, std::pair{glm::vec3(1e-4f, 2e-4f, 0), 1e-4f},
                        std::pair{glm::vec3(1e4f, 3e3f, -2e3f), 4.0f}, std::pair{glm::vec3(0, 0, 0), 1e4f}}) {
        Sphere s(c, r);
        int self_hits_offset = 0, self_hits_raw = 0, inward_short = 0, inward = 0;
        for (int i = 0; i < 2000; ++i) {
            // A camera-like ray toward a random point of the sphere's near side.
            const glm::vec3 n0 = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
            const glm::vec3 target = c + r * n0;
            const glm::vec3 eye = target + (r * 0.5f + 10.0f * r) * n0 + r * glm::vec3(u(rng), u(rng), u(rng));
            const Ray cam{eye, glm::normalize(target - eye)};
            Hit h;
            if (!s.intersect(cam, h)) continue;
            const SurfacePoint sp = s.surface(cam, h);
            glm::vec3 d = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
            if (glm::dot(d, sp.n) < 0) d = -d;
            if (glm::dot(d, sp.n) < 1e-3f) continue;  // leave the tangent plane
            float t;
            self_hits_offset += intersect_sphere(c, r, {offset_origin(sp.p, sp.n, sp.err), d}, INFINITY, t);
            self_hits_raw += intersect_sphere(c, r, {sp.p, d}, INFINITY, t);
            // Inward: the chord is 2 r cos, so the hit lies at least 2e-3 r away.
            ++inward;
            if (!intersect_sphere(c, r, {offset_origin(sp.p, -sp.n, sp.err), -d}, INFINITY, t) || t < 1e-3f * r)
                ++inward_short;
        }
        EXPECT_EQ(self_hits_offset, 0) << "radius " << r;
        EXPECT_EQ(inward_short, 0) << "radius " << r << " of " << inward;
        if (r == 1e5f) {
            EXPECT_GT(self_hits_raw, 100);  // without an offset, the huge sphere shadows itself
        }
    }
}

// A tilted plane whose point lies far from the hits: rays leaving it from
// the offset origin never hit it again. The origin moves a few ulps of its
// coordinates; the plane test's numerator in float would carry an ulp of
// |point - origin| (3e3 here) and get the side wrong (geometry/plane.h).
TEST(Offset, LeavingATiltedPlaneFarFromItsPoint) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1, 1);
    Plane plane(glm::vec3(3000.0f, 0.0f, -1000.0f), glm::normalize(glm::vec3(1, 2, 3)));  // its point 3e3 from the hits
    int self_hits = 0, float_side_wrong = 0;
    for (int i = 0; i < 20000; ++i) {
        const glm::vec3 eye(u(rng) * 2000.0f, 3000.0f, u(rng) * 2000.0f);
        const glm::vec3 at(u(rng) * 1000.0f, u(rng) * 1000.0f, 0.0f);
        const Ray cam{eye, glm::normalize(at - eye)};
        Hit h;
        if (!plane.intersect(cam, h)) continue;
        const SurfacePoint sp = plane.surface(cam, h);
        glm::vec3 d = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
        if (glm::dot(d, sp.n) < 0) d = -d;
        const Ray out{offset_origin(sp.p, sp.n, sp.err), d};
        self_hits += hit_t(plane, out) > 0.0f;
        // The same question asked in float: is the new origin on the normal's side?
        const float side = glm::dot(out.origin - plane.point, plane.normal) * glm::dot(plane.normal, sp.n);
        const double exact = glm::dot(glm::dvec3(out.origin) - glm::dvec3(plane.point), glm::dvec3(plane.normal)) *
                             double(glm::dot(plane.normal, sp.n));
        float_side_wrong += exact > 0.0 && side <= 0.0f;
    }
    EXPECT_EQ(self_hits, 0);
    EXPECT_GT(float_side_wrong, 100);  // the naive float numerator: this many would hit the plane again
    std::printf("tilted plane: float numerator on the wrong side for %d of 20000 offset origins, ours 0 self-hits\n",
                float_side_wrong);
}

// Thin gaps: an occluder 1e-3 of the scene's size above a surface still
// blocks a shadow ray from the offset origin, from a scene of 1e-4 units at
// the origin to one of 0.25 units 1000 from it (2^12 ulps of the distance);
// a fixed epsilon large enough for the huge spheres (0.1) jumps over them,
// and so did the fixed ulp step this offset replaced (1.5e-5 near the
// origin: 15 % of a 1e-4 scene).
TEST(Offset, DoesNotSkipThinGaps) {
    for (auto [p, gap] :
         {std::pair{glm::vec3(3e-5f, 0.0f, 2e-5f), 1e-7f}, std::pair{glm::vec3(0.3f, 0.0f, 0.2f), 1e-3f},
          std::pair{glm::vec3(400, 1000, 700), 2.5e-4f}}) {
        const glm::vec3 n(0, 1, 0);
        Plane occluder(p + gap * n, n);
        const glm::vec3 d = glm::normalize(glm::vec3(0.2f, 1, 0.1f));
        const glm::vec3 o = offset_origin(p, n, point_error(p, 0.0));
        EXPECT_GT(hit_t(occluder, {o, d}), 0.0f) << "gap " << gap;
        EXPECT_LT(hit_t(occluder, {p + 0.1f * n, d}), 0.0f);  // the fixed epsilon skips it
        EXPECT_GT(o.y, p.y);                                  // moved to the side the ray leaves toward
    }
}
