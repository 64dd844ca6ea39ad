// The triangle test W lanes wide (intersect_triangles, geometry/triangle.h)
// against the one-at-a-time test it must equal: every lane it decides gets
// intersect_triangle's answer bit for bit, and the lanes it leaves to
// intersect_triangle are the hard cases (a ray through an edge or a vertex,
// a ray leaving the triangle, a grazing ray), on random triangles and on
// those cases built on purpose.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "geometry/triangle.h"
#include "math/simd.h"

using namespace rt;

namespace {

struct Case {
    glm::vec3 p0, p1, p2;
};

bool bits_equal(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

// Tests the cases W at a time against intersect_triangle on each; returns
// the lanes left slow. Every lane it decides must agree in hit, t, u and v.
template <int W>
int check(const Ray& ray, const std::vector<Case>& cases, float tmax, int& hits) {
    const TriangleRay tr(ray);
    int slow = 0;
    for (std::size_t first = 0; first < cases.size(); first += W) {
        float p[3][3][W] = {};
        for (int k = 0; k < W && first + std::size_t(k) < cases.size(); ++k) {
            const Case& c = cases[first + std::size_t(k)];
            for (int a = 0; a < 3; ++a) {
                p[0][a][k] = c.p0[a];
                p[1][a][k] = c.p1[a];
                p[2][a][k] = c.p2[a];
            }
        }
        TriangleLanes<W> lanes;
        intersect_triangles<W>(tr, p, tmax, lanes);
        for (int k = 0; k < W && first + std::size_t(k) < cases.size(); ++k) {
            const Case& c = cases[first + std::size_t(k)];
            float t = 0, u = 0, v = 0;
            const bool hit = intersect_triangle(tr, c.p0, c.p1, c.p2, tmax, t, u, v);
            hits += hit;
            if ((lanes.slow >> k) & 1u) {
                ++slow;
                continue;
            }
            const bool lane_hit = (lanes.hit >> k) & 1u;
            EXPECT_EQ(lane_hit, hit) << "case " << first + std::size_t(k);
            if (!hit || !lane_hit) continue;
            EXPECT_TRUE(bits_equal(lanes.t[k], t)) << lanes.t[k] << " against " << t;
            EXPECT_TRUE(bits_equal(lanes.u[k], u)) << lanes.u[k] << " against " << u;
            EXPECT_TRUE(bits_equal(lanes.v[k], v)) << lanes.v[k] << " against " << v;
        }
    }
    return slow;
}

template <int W>
void random_triangles_agree() {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    int slow = 0, hits = 0, tested = 0;
    for (int r = 0; r < 400; ++r) {
        const float scale = std::ldexp(1.0f, int(r % 9) * 4 - 16);  // 2^-16 to 2^16
        const glm::vec3 from = glm::vec3(u(rng), u(rng), u(rng)) * 3.0f * scale;
        std::vector<Case> cases;
        for (int i = 0; i < 64; ++i) {
            const glm::vec3 c = glm::vec3(u(rng), u(rng), u(rng)) * scale * 0.5f;
            cases.push_back({c + glm::vec3(u(rng), u(rng), u(rng)) * scale * 0.4f,
                             c + glm::vec3(u(rng), u(rng), u(rng)) * scale * 0.4f,
                             c + glm::vec3(u(rng), u(rng), u(rng)) * scale * 0.4f});
        }
        // Aimed at one triangle's centroid, so about half the lanes hit.
        const Case& aim = cases[std::size_t(r) % cases.size()];
        const Ray ray{from, glm::normalize((aim.p0 + aim.p1 + aim.p2) / 3.0f - from)};
        const float tmax = r % 3 == 0 ? 2.0f * scale : std::numeric_limits<float>::infinity();
        slow += check<W>(ray, cases, tmax, hits);
        tested += int(cases.size());
    }
    EXPECT_GT(hits, tested / 50);
    // The hard cases are rare on random input: a lane left slow costs a second test.
    EXPECT_LT(slow, tested / 1000) << slow << " of " << tested;
}

// The cases the float test cannot decide alone, built on purpose: a ray
// through a shared edge and a shared vertex (an edge function of 0), one
// leaving the triangle it starts on, one in the triangle's plane; and
// NaN and infinite vertices, and t at exactly tmax.
template <int W>
void hard_cases_agree() {
    const glm::vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0), d(1, 1, 0);
    std::vector<Case> cases = {{a, b, c}, {b, d, c}, {a, c, b}, {d, b, c}};
    int hits = 0;
    // Through the shared edge b-c (x + y = 1) and through the vertex c.
    for (const glm::vec3 at : {glm::vec3(0.5f, 0.5f, 0.0f), glm::vec3(0.25f, 0.75f, 0.0f), c, b}) {
        const Ray ray{at + glm::vec3(0.0f, 0.0f, 2.0f), glm::vec3(0.0f, 0.0f, -1.0f)};
        const int slow = check<W>(ray, cases, std::numeric_limits<float>::infinity(), hits);
        EXPECT_GT(slow, 0) << "an edge function of 0 is left to intersect_triangle";
    }
    // Leaving the triangle from a point on it, and in its plane.
    check<W>(Ray{glm::vec3(0.2f, 0.2f, 0.0f), glm::normalize(glm::vec3(0.1f, 0.2f, 1.0f))}, cases, 10.0f, hits);
    check<W>(Ray{glm::vec3(-1.0f, 0.3f, 0.0f), glm::vec3(1.0f, 0.0f, 0.0f)}, cases, 10.0f, hits);
    // t exactly at tmax is a miss for both; just inside, a hit for both.
    const Ray down{glm::vec3(0.25f, 0.25f, 2.0f), glm::vec3(0.0f, 0.0f, -1.0f)};
    check<W>(down, cases, 2.0f, hits);
    check<W>(down, cases, std::nextafter(2.0f, 3.0f), hits);
    // Vertices that are NaN or infinite never hit, in either test.
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    const std::vector<Case> bad = {
        {glm::vec3(nan, 0, 0), b, c}, {a, glm::vec3(inf, 0, 0), c}, {a, b, glm::vec3(0, -inf, 0)}, {a, a, a}};
    int bad_hits = 0;
    check<W>(down, bad, inf, bad_hits);
    EXPECT_EQ(bad_hits, 0);
    EXPECT_GT(hits, 0);
}

}  // namespace

TEST(TriangleLanes, RandomTrianglesAgreeWithTheScalarTestBitForBit) {
    random_triangles_agree<4>();
    random_triangles_agree<packet_width>();
}

TEST(TriangleLanes, HardCasesAreLeftToTheScalarTestOrAgree) {
    hard_cases_agree<4>();
    hard_cases_agree<packet_width>();
}
