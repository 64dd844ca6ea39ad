// The scene's aggregate against brute force: closest hits on random rays
// over random and degenerate scenes, packets against single rays, any-hit
// against closest-hit, the mix rule, far rays, NaN rays, and identical
// images in every structure and builder.
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "geometry/plane.h"
#include "helpers.h"
#include "sphere_scenes.h"

using namespace rt;
using test::make_scene;
using test::random_rays;
using test::Sph;
using test::test_scenes;

// Every mode and builder returns the brute-force closest hit (same object,
// same distance bit for bit) and the same occlusion, on 100,000+ rays.
TEST(Aggregate, ClosestHitEqualsBruteForce) {
    const auto scenes = test_scenes();
    const auto rays = random_rays(2600, 5);
    long checked = 0;
    for (const auto& spheres : scenes) {
        for (bool plane : {false, true}) {
            const Scene brute = make_scene(spheres, Structure::None, BvhBuilder::Median, 1, plane);
            for (Structure mode : {Structure::Bvh, Structure::Mix})
                for (BvhBuilder b : {BvhBuilder::Median, BvhBuilder::Sah})
                    for (int leaf : {1, 4}) {
                        const Scene s = make_scene(spheres, mode, b, leaf, plane);
                        for (const Ray& r : rays) {
                            RayStats st;
                            Hit ref, got;
                            const bool a = brute.intersect(r, ref, st), c = s.intersect(r, got, st);
                            ASSERT_EQ(a, c)
                                << spheres.size() << " spheres, mode " << int(mode) << " builder " << int(b);
                            ASSERT_EQ(ref.object, got.object);
                            ASSERT_EQ(std::memcmp(&ref.t, &got.t, sizeof(float)), 0);
                            for (float tmax : {got.t * 0.5f, got.t * 1.001f, INFINITY}) {
                                const bool expected = a && got.t < tmax;
                                ASSERT_EQ(s.occluded(r, tmax, st), expected) << "any-hit disagrees with closest-hit";
                                ASSERT_EQ(brute.occluded(r, tmax, st), expected);
                            }
                            ++checked;
                        }
                    }
        }
    }
    EXPECT_GE(checked, 100000);
}

// Packets (Scene::intersect_packet, occluded_packet, over
// Bvh::traverse_packet and the direct objects' packet test) answer lane by
// lane, bit for bit, what one ray at a time answers: the same object,
// primitive and distance, the same occlusion, whatever lanes are active;
// lanes not active are left alone. Coherent packets (nearby rays, as a
// pixel's samples) and incoherent ones (unrelated rays), on the scenes
// above, every mode and builder, at this copy's packet width (4, or 8 in
// rt_tests_avx2).
TEST(Aggregate, PacketsEqualSingleRays) {
    constexpr int P = packet_width;
    const auto scenes = test_scenes();
    const auto rays = random_rays(1200, 17);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> jitter(-0.01f, 0.01f);
    long checked = 0;
    for (const auto& spheres : scenes)
        for (bool plane : {false, true})
            for (Structure mode : {Structure::None, Structure::Bvh, Structure::Mix})
                for (BvhBuilder b : {BvhBuilder::Median, BvhBuilder::Sah}) {
                    const Scene s = make_scene(spheres, mode, b, 4, plane);
                    for (std::size_t i = 0; i + P <= rays.size(); i += P) {
                        Ray packet[P];
                        for (int k = 0; k < P; ++k) {
                            packet[k] = rays[i + std::size_t(k)];
                            if (i % (2 * P) == 0 && k > 0) {  // coherent: lane 0's ray, jittered
                                packet[k].origin = packet[0].origin + glm::vec3(jitter(rng), jitter(rng), jitter(rng));
                                packet[k].dir =
                                    glm::normalize(packet[0].dir + glm::vec3(jitter(rng), jitter(rng), jitter(rng)));
                            }
                        }
                        const unsigned active =
                            1u + unsigned(i / P) % ((1u << P) - 1u);  // every non-empty mask in turn
                        RayStats st;
                        Hit got[P], want[P];
                        got[3].t = want[3].t = 50.0f;  // a bound already lowered
                        const unsigned found = s.intersect_packet(packet, got, active, st);
                        float tmax[P];
                        for (int k = 0; k < P; ++k) {
                            const bool on = (active >> k) & 1u;
                            const bool a = on && s.intersect(packet[k], want[k], st);
                            ASSERT_EQ(bool((found >> k) & 1u), a)
                                << spheres.size() << " spheres, mode " << int(mode) << " lane " << k;
                            ASSERT_EQ(got[k].object, want[k].object);
                            ASSERT_EQ(got[k].prim, want[k].prim);
                            ASSERT_EQ(std::memcmp(&got[k].t, &want[k].t, sizeof(float)), 0);
                            tmax[k] = a ? want[k].t * (k % 2 ? 0.5f : 1.001f) : INFINITY;
                        }
                        const unsigned blocked = s.occluded_packet(packet, tmax, active, st);
                        for (int k = 0; k < P; ++k) {
                            const bool on = (active >> k) & 1u;
                            ASSERT_EQ(bool((blocked >> k) & 1u), on && s.occluded(packet[k], tmax[k], st))
                                << "lane " << k;
                        }
                        ++checked;
                    }
                }
    EXPECT_GE(checked, 100000 / P);
}

TEST(Aggregate, SahTreeIsCheaperThanMedian) {
    std::vector<Sph> spheres;
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> u(0, 1000);
    for (int i = 0; i < 2000; ++i) spheres.push_back({{u(rng), u(rng) * 0.1f, u(rng)}, 5});
    const Scene med = make_scene(spheres, Structure::Bvh, BvhBuilder::Median, 1);
    const Scene sah = make_scene(spheres, Structure::Bvh, BvhBuilder::Sah, 1);
    EXPECT_LT(sah.aggregate().bvh().sah_cost(), med.aggregate().bvh().sah_cost());
}

// The mix rule on the original scene: the five walls (radius 1e5) are wider
// than a quarter of the extent of all bounded objects; the mirrors and random
// spheres are not. Planes never enter a tree.
TEST(Aggregate, MixKeepsHugeAndUnboundedObjectsOutOfTheTree) {
    test::Loaded s = load_scene(test::source_path("scenes/original.toml"));
    SceneSettings rs = s.render;  // what this test renders: the scene keeps its own
    s.random_spheres[0].count = 50;
    rs.structure = Structure::Mix;
    s.prepare(rs);
    EXPECT_EQ(s.aggregate().direct_count(), 5u);
    EXPECT_EQ(s.aggregate().bvh().prims().size(), 53u);
    rs.structure = Structure::Bvh;
    s.prepare(rs);
    EXPECT_EQ(s.aggregate().direct_count(), 0u);
    rs.structure = Structure::None;
    s.prepare(rs);
    EXPECT_EQ(s.aggregate().direct_count(), 58u);
    EXPECT_TRUE(s.aggregate().bvh().empty());
    const Scene p = make_scene({{{0, 0, 0}, 1}, {{5, 0, 0}, 1}}, Structure::Bvh, BvhBuilder::Sah, 1, true);
    EXPECT_EQ(p.aggregate().direct_count(), 1u);  // the plane
}

TEST(Aggregate, AllModesAndBuildersRenderTheSameImage) {
    test::Loaded s = load_scene(test::source_path("scenes/original.toml"));
    SceneSettings rs = test::sized(s.render, 64, 64, 2);
    rs.structure = Structure::None;
    s.prepare(rs);
    const RenderResult ref = render(s, rs);
    for (Structure mode : {Structure::Bvh, Structure::Mix})
        for (BvhBuilder b : {BvhBuilder::Median, BvhBuilder::Sah}) {
            rs.structure = mode;
            rs.bvh.builder = b;
            s.prepare(rs);
            const RenderResult r = render(s, rs);
            EXPECT_EQ(std::memcmp(ref.image.pixels.data(), r.image.pixels.data(),
                                  ref.image.pixels.size() * sizeof(glm::vec3)),
                      0)
                << "mode " << int(mode) << " builder " << int(b);
            EXPECT_EQ(r.stats.rays(), ref.stats.rays());
            if (RT_STATS) {
                EXPECT_GT(r.stats.box_tests, 0u);
                EXPECT_LT(r.stats.object_tests * 10, ref.stats.object_tests);
            }
        }
}

// The same extremes through a whole scene: each mode agrees with brute force.
TEST(Aggregate, ScenesAtTheFloatLimitMatchBruteForce) {
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> u(-1, 1);
    for (float scale : {3e38f, 1e-37f}) {
        std::vector<Sph> spheres;
        for (int i = 0; i < 100; ++i)
            spheres.push_back({{u(rng) * scale, u(rng) * scale, u(rng) * scale}, scale * 0.01f});
        const Scene brute = make_scene(spheres, Structure::None, BvhBuilder::Median, 1);
        for (Structure mode : {Structure::Bvh, Structure::Mix})
            for (BvhBuilder b : {BvhBuilder::Median, BvhBuilder::Sah}) {
                const Scene s = make_scene(spheres, mode, b, 4);
                for (int i = 0; i < 500; ++i) {
                    // From near one sphere's centre toward another's, so rays hit.
                    const glm::vec3 from = spheres[std::size_t(i) % 100].c * 0.5f,
                                    to = spheres[std::size_t(i * 7 + 3) % 100].c;
                    const glm::vec3 d = to * 0.5f - from * 0.5f;  // halves: no overflow near the limit
                    const float len = std::max(std::abs(d.x), std::max(std::abs(d.y), std::abs(d.z)));
                    if (!(len > 0.0f)) continue;
                    const Ray r{from, glm::normalize(d / len)};
                    RayStats st;
                    Hit a, c;
                    ASSERT_EQ(brute.intersect(r, a, st), s.intersect(r, c, st)) << scale;
                    ASSERT_EQ(a.object, c.object) << scale;
                }
            }
    }
}

// Rays from far away (10^3 to 10^7 units) at a small scene: each slab
// distance is off by up to ~0.3 units at 10^7, so the three slabs' intervals
// of a box the ray passes through may fail to overlap. Before the far slabs
// were widened by box_widen, these rays (found by search) missed the box of
// the sphere they hit.
TEST(Aggregate, FarRaysMatchBruteForce) {
    struct Case {
        Sph a, b;
        glm::vec3 o, d;
    } found[] = {
        {{{-0.932600021f, 1.95660996f, -1.33297372f}, 0.697187185f},
         {{-0.71871388f, 0.373023748f, -0.784964561f}, 0.695387363f},
         {6970344.5f, -5090919.5f, -535504.938f},
         {-0.805995584f, 0.58867377f, 0.0619213916f}},
        {{{-0.548318863f, -1.89591956f, 1.15905333f}, 0.741629601f},
         {{1.15411067f, -1.33507681f, 0.756020546f}, 0.856289029f},
         {-6483699.5f, 2987502.0f, 3882561.25f},
         {0.797859788f, -0.367630988f, -0.477773339f}},
        {{{1.99864221f, -0.756921291f, -1.83130336f}, 0.772440791f},
         {{-0.905303121f, -1.87907267f, 0.6571455f}, 0.691217422f},
         {-5238524.0f, -5902425.0f, -4118109.0f},
         {0.58848834f, 0.663069904f, 0.462622732f}},
        {{{0.734832764f, 1.37091279f, -1.84048283f}, 1.07992959f},
         {{1.20579863f, -1.70056081f, 0.0137991905f}, 0.630212069f},
         {-3675555.75f, 1513100.0f, 6261917.5f},
         {0.495563388f, -0.204006538f, -0.844273806f}},
    };
    auto agree = [](const std::vector<Sph>& spheres, const Ray& r) {
        const Scene brute = make_scene(spheres, Structure::None, BvhBuilder::Median, 1);
        const Scene s = make_scene(spheres, Structure::Bvh, BvhBuilder::Sah, 1);
        RayStats st;
        Hit a, b;
        const bool ha = brute.intersect(r, a, st), hb = s.intersect(r, b, st);
        return ha == hb && a.object == b.object && std::memcmp(&a.t, &b.t, sizeof(float)) == 0 &&
               s.occluded(r, INFINITY, st) == ha;
    };
    for (const Case& c : found) {
        EXPECT_TRUE(agree({c.a, c.b}, {c.o, c.d})) << c.o.x;
        // And the scalar slab test alone, as intersect_children uses it off x86.
        const Aabb box = Aabb{c.a.c - c.a.r, c.a.c + c.a.r}.padded(),
                   box2 = Aabb{c.b.c - c.b.r, c.b.c + c.b.r}.padded();
        Aabb both = box;
        both.expand(box2);
        EXPECT_LT(box_entry(both, c.o, 1.0f / c.d, INFINITY), INFINITY) << c.o.x;
    }
    // A wider search of the same kind: two spheres, rays aimed at a surface point from 10^3..10^7 away.
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-1, 1);
    for (int trial = 0; trial < 3000; ++trial) {
        const float far = std::pow(10.0f, 3 + 4 * std::abs(u(rng)));
        const std::vector<Sph> spheres{{glm::vec3(u(rng), u(rng), u(rng)) * 2.0f, 0.5f + std::abs(u(rng))},
                                       {glm::vec3(u(rng), u(rng), u(rng)) * 2.0f, 0.5f + std::abs(u(rng))}};
        const Scene brute = make_scene(spheres, Structure::None, BvhBuilder::Median, 1);
        const Scene s = make_scene(spheres, Structure::Bvh, BvhBuilder::Sah, 1);
        for (int k = 0; k < 20; ++k) {
            const glm::vec3 d = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
            const Sph& aim = spheres[std::size_t(k % 2)];
            const Ray r{aim.c + aim.r * glm::normalize(glm::vec3(u(rng), u(rng), u(rng))) - d * far, d};
            RayStats st;
            Hit a, b;
            ASSERT_EQ(brute.intersect(r, a, st), s.intersect(r, b, st)) << "trial " << trial;
            ASSERT_EQ(a.object, b.object) << "trial " << trial;
        }
    }
}

// A NaN or infinite ray (origin or direction), or a zero direction, never
// hangs or crashes a traversal and never reports a hit: every test scene
// (empty, one sphere, equal centroids, huge spheres, a plane), every
// structure and builder, single rays and packets. The slab test turns NaN
// into "miss" (math/aabb.h), and the shapes' range tests admit no NaN distance.
// Planes are tested a block of packet_width at a time, not through
// Plane::intersect: the hits are the ones testing each plane in turn finds,
// bit for bit, with blocks partly filled (1 to 19 planes) and rays that start
// on a plane (where the distance is recomputed in double).
TEST(Aggregate, PlaneBlocksFindWhatEachPlaneFinds) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1, 1);
    long checked = 0, near = 0;
    for (int planes : {1, 3, 8, 9, 19}) {
        Scene s;
        s.materials.push_back({});
        std::vector<Plane> each;
        for (int i = 0; i < planes; ++i) {
            const glm::vec3 p(u(rng) * 20, u(rng) * 20, u(rng) * 20), n(u(rng), u(rng), u(rng) + 0.01f);
            s.add(std::make_unique<Plane>(p, n));
            each.emplace_back(p, n);
        }
        if (planes == 19) s.add(std::make_unique<Plane>(each[4].point, each[4].normal));  // a tie, to the lower index
        s.prepare(StructureSettings{});
        const std::size_t count = s.objects().size();
        for (int i = 0; i < 4000; ++i) {
            Ray r{{u(rng) * 40, u(rng) * 40, u(rng) * 40}, glm::normalize(glm::vec3(u(rng), u(rng), u(rng) + 0.01f))};
            if (i % 4 == 0) {  // from a point on one of them, a few ulps off it either way
                const Plane& p = each[std::size_t(i / 4) % each.size()];
                const glm::vec3 a = glm::normalize(glm::cross(p.normal, glm::vec3(0.3f, 0.5f, 0.7f)));
                r.origin = p.point + a * (u(rng) * 30.0f);
                ++near;
            }
            Hit want;
            for (std::uint32_t k = 0; k < count; ++k) {  // what the aggregate did before the blocks
                Hit h;
                h.t = tie_bound(want.t);
                if (s.objects()[k]->intersect(r, h) && (h.t < want.t || (h.t == want.t && k < want.object)))
                    want = {h.t, k, h.prim, h.u, h.v};
            }
            RayStats st;
            Hit got;
            ASSERT_EQ(s.intersect(r, got, st), want.found()) << planes << " planes, ray " << i;
            ASSERT_EQ(got.object, want.object) << planes << " planes, ray " << i;
            ASSERT_EQ(std::bit_cast<std::uint32_t>(got.t), std::bit_cast<std::uint32_t>(want.t));
            for (const float tmax : {1.0f, 10.0f, INFINITY}) {
                bool any = false;
                for (std::uint32_t k = 0; k < count; ++k) any = any || s.objects()[k]->occluded(r, tmax);
                ASSERT_EQ(s.occluded(r, tmax, st), any) << planes << " planes, ray " << i << ", tmax " << tmax;
            }
            ++checked;
        }
    }
    EXPECT_EQ(checked, 20000);
    EXPECT_EQ(near, 5000);
}

TEST(Aggregate, NaNAndInfiniteRaysMissAndReturn) {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    const Ray bad[] = {
        {{nan, 0, 0}, {0, 0, 1}},  {{0, 0, -50}, {nan, nan, nan}},    {{0, 0, -50}, {0, nan, 1}},
        {{inf, 0, 0}, {-1, 0, 0}}, {{-inf, inf, 0}, {0, 0, 1}},       {{0, 0, -50}, {inf, 0, 0}},
        {{0, 0, -50}, {0, 0, 0}},  {{1, 2, 3}, {-0.0f, 0.0f, -0.0f}},
    };
    int scenes = 0;
    for (const auto& spheres : test_scenes()) {
        for (bool plane : {false, true}) {
            for (Structure mode : {Structure::None, Structure::Bvh, Structure::Mix}) {
                for (BvhBuilder b : {BvhBuilder::Median, BvhBuilder::Sah}) {
                    const Scene s = make_scene(spheres, mode, b, 2, plane);
                    ++scenes;
                    RayStats st;
                    for (const Ray& r : bad) {
                        Hit h;
                        EXPECT_FALSE(s.intersect(r, h, st));
                        EXPECT_FALSE(h.found());
                        EXPECT_FALSE(s.occluded(r, INFINITY, st));
                        EXPECT_FALSE(s.occluded(r, 10.0f, st));
                    }
                    for (std::size_t i = 0; i + 4 <= std::size(bad); i += 4) {
                        Hit hits[packet_width];
                        float tmax[packet_width] = {INFINITY, 1.0f, INFINITY, 1e30f};
                        Ray four[packet_width];
                        for (int k = 0; k < packet_width; ++k) {
                            four[k] = bad[i + std::size_t(k % 4)];
                            tmax[k] = tmax[k % 4];
                        }
                        const unsigned all = (1u << packet_width) - 1u;
                        EXPECT_EQ(s.intersect_packet(four, hits, all, st), 0u);
                        EXPECT_EQ(s.occluded_packet(four, tmax, all, st), 0u);
                    }
                }
            }
        }
    }
    EXPECT_GT(scenes, 20);
}
