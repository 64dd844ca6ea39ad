// The BVH against brute force: closest hits on random rays over random and
// degenerate scenes, any-hit against closest-hit, tree shape, depth bound,
// the mix rule, and identical images in every mode.
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "geometry/plane.h"
#include "geometry/sphere.h"
#include "helpers.h"

using namespace rt;

namespace {

struct Sph {
    glm::vec3 c;
    float r;
};

Scene make_scene(const std::vector<Sph>& spheres, Structure mode, BvhBuilder builder, int leaf,
                 bool with_plane = false) {
    Scene s;
    s.materials.push_back({});
    for (const Sph& p : spheres) s.add(std::make_unique<Sphere>(p.c, p.r));
    if (with_plane) s.add(std::make_unique<Plane>(glm::vec3(0, -50, 0), glm::vec3(0.1f, 1, 0)));
    StructureSettings sp;
    sp.structure = mode;
    sp.bvh.builder = builder;
    sp.bvh.max_leaf = leaf;
    s.prepare(sp);
    return s;
}

// Scenes that break naive builders and traversals.
std::vector<std::vector<Sph>> test_scenes() {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<std::vector<Sph>> scenes;
    scenes.push_back({});                                    // no objects
    scenes.push_back({{{0, 0, 0}, 1}});                      // one object
    scenes.push_back(std::vector<Sph>(40, {{1, 2, 3}, 2}));  // all centroids equal (and ties everywhere)
    std::vector<Sph> random, mixed, line, nested;
    for (int i = 0; i < 300; ++i)
        random.push_back({{u(rng) * 40, u(rng) * 40, u(rng) * 40}, 0.5f + 2 * std::abs(u(rng))});
    for (int i = 0; i < 200; ++i)
        mixed.push_back({{u(rng) * 30, u(rng) * 30, u(rng) * 30}, i % 50 == 0 ? 1e5f : 1e-3f + std::abs(u(rng))});
    mixed.push_back({{0, -101000, 0}, 1e5f});
    for (int i = 0; i < 100; ++i) line.push_back({{float(i) * 3, 0, 0}, 1});  // on a line, axis-parallel rays meet them
    for (int i = 0; i < 60; ++i) nested.push_back({{0, 0, 0}, float(i + 1)});  // concentric: rays start inside many
    scenes.push_back(random);
    scenes.push_back(mixed);
    scenes.push_back(line);
    scenes.push_back(nested);
    return scenes;
}

std::vector<Ray> random_rays(int n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<Ray> rays;
    for (int i = 0; i < n; ++i) {
        glm::vec3 o(u(rng) * 60, u(rng) * 60, u(rng) * 60);
        glm::vec3 d(u(rng), u(rng), u(rng));
        if (i % 5 == 0) {  // axis-parallel, some along sphere rows and box faces
            d = glm::vec3(0);
            d[i % 3] = u(rng) < 0 ? -1.0f : 1.0f;
            if (i % 10 == 0) o = glm::vec3(std::round(o.x), i % 20 == 0 ? 1.0f : 0.0f, 0.0f);
        }
        if (glm::length(d) < 1e-3f) d = {0, 0, 1};
        rays.push_back({o, glm::normalize(d)});
    }
    return rays;
}

}  // namespace

// Every mode and builder returns the brute-force closest hit (same object,
// same distance bit for bit) and the same occlusion, on 100,000+ rays.
TEST(Bvh, ClosestHitEqualsBruteForce) {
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

// Packets (Scene::intersect4, occluded4, over Bvh::traverse4 and the direct
// objects' four-ray test) answer lane by lane, bit for bit, what one ray at a
// time answers: the same object, primitive and distance, the same
// occlusion, whatever lanes are active; lanes not active are left alone.
// Coherent packets (four nearby rays, as a pixel's samples) and incoherent
// ones (four unrelated rays), on the scenes above, every mode and builder.
TEST(Bvh, PacketsEqualSingleRays) {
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
                    for (std::size_t i = 0; i + 4 <= rays.size(); i += 4) {
                        Ray packet[4];
                        for (int k = 0; k < 4; ++k) {
                            packet[k] = rays[i + std::size_t(k)];
                            if (i % 8 == 0 && k > 0) {  // coherent: lane 0's ray, jittered
                                packet[k].origin = packet[0].origin + glm::vec3(jitter(rng), jitter(rng), jitter(rng));
                                packet[k].dir =
                                    glm::normalize(packet[0].dir + glm::vec3(jitter(rng), jitter(rng), jitter(rng)));
                            }
                        }
                        const unsigned active = 1u + unsigned(i / 4) % 15u;  // every non-empty mask in turn
                        RayStats st;
                        Hit got[4], want[4];
                        got[3].t = want[3].t = 50.0f;  // a bound already lowered
                        const unsigned found = s.intersect4(packet, got, active, st);
                        float tmax[4];
                        for (int k = 0; k < 4; ++k) {
                            const bool on = (active >> k) & 1u;
                            const bool a = on && s.intersect(packet[k], want[k], st);
                            ASSERT_EQ(bool((found >> k) & 1u), a)
                                << spheres.size() << " spheres, mode " << int(mode) << " lane " << k;
                            ASSERT_EQ(got[k].object, want[k].object);
                            ASSERT_EQ(got[k].prim, want[k].prim);
                            ASSERT_EQ(std::memcmp(&got[k].t, &want[k].t, sizeof(float)), 0);
                            tmax[k] = a ? want[k].t * (k % 2 ? 0.5f : 1.001f) : INFINITY;
                        }
                        const unsigned blocked = s.occluded4(packet, tmax, active, st);
                        for (int k = 0; k < 4; ++k) {
                            const bool on = (active >> k) & 1u;
                            ASSERT_EQ(bool((blocked >> k) & 1u), on && s.occluded(packet[k], tmax[k], st))
                                << "lane " << k;
                        }
                        ++checked;
                    }
                }
    EXPECT_GE(checked, 25000);
}

TEST(Bvh, MedianSplitIsNearlyComplete) {
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> u(0, 100);
    for (int n : {1, 2, 3, 7, 100, 1000, 4097}) {
        std::vector<Aabb> boxes;
        for (int i = 0; i < n; ++i) {
            const glm::vec3 c(u(rng), u(rng), u(rng));
            boxes.push_back({c - 1.0f, c + 1.0f});
        }
        const Bvh bvh(boxes, {BvhBuilder::Median, 1});
        // Leaves only on the last two levels, left-to-right halves: depth = ceil(log2 n) + 1.
        int min_leaf = 1 << 30, max_leaf = 0;
        std::vector<std::pair<std::uint32_t, int>> stack{{0u, 1}};
        std::size_t prims = 0;
        while (!stack.empty()) {
            const auto [i, d] = stack.back();
            stack.pop_back();
            const BvhNode& node = bvh.nodes()[i];
            if (node.leaf()) {
                min_leaf = std::min(min_leaf, d);
                max_leaf = std::max(max_leaf, d);
                EXPECT_EQ(node.count, 1u);
                prims += node.count;
            } else {
                stack.push_back({node.index, d + 1});
                stack.push_back({node.index + 1, d + 1});
            }
        }
        EXPECT_EQ(prims, std::size_t(n));
        EXPECT_LE(max_leaf - min_leaf, 1) << n;
        EXPECT_EQ(bvh.depth(), int(std::ceil(std::log2(double(n)))) + 1) << n;
        EXPECT_EQ(bvh.nodes().size(), std::size_t(2 * n - 1));
    }
}

// Centres spaced geometrically (x = 4^(i/4)) lead binned SAH to peel a few
// objects per level: about the deepest tree it makes within float range. The
// median fallback below config.median_below bounds the depth; traversal of the
// deep tree stays exact.
TEST(Bvh, DepthNeverExceedsTheTraversalStack) {
    std::vector<Aabb> boxes;
    std::vector<Sph> spheres;
    for (int i = 0; i < 240; ++i) {
        const float x = float(std::pow(4.0, i / 4.0)), r = x * 1e-3f;
        boxes.push_back({glm::vec3(x, 0, 0) - r, glm::vec3(x, 0, 0) + r});
        spheres.push_back({{x, 0, 0}, r});
    }
    const Bvh deep(boxes, {BvhBuilder::Sah, 1});
    EXPECT_GE(deep.depth(), 28) << "the input no longer makes a deep tree; the test lost its point";
    EXPECT_LE(deep.depth(), Bvh::max_depth);
    for (int limit : {1, 4, 16}) {
        BvhSettings c{BvhBuilder::Sah, 1};
        c.median_below = limit;
        EXPECT_LE(Bvh(boxes, c).depth(), limit + int(std::ceil(std::log2(240.0))) + 1) << limit;
    }
    const Scene s = make_scene(spheres, Structure::Bvh, BvhBuilder::Sah, 1);
    const Scene brute = make_scene(spheres, Structure::None, BvhBuilder::Sah, 1);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(-1, 1);
    for (int i = 0; i < 5000; ++i) {
        // Rays along the row from random points, so they cross many levels.
        const float x = float(std::pow(4.0, 60.0 * (u(rng) + 1) / 2 / 1.0)) * 0.999f;
        const Ray r{{x, u(rng) * x * 1e-3f, u(rng) * x * 1e-3f},
                    glm::normalize(glm::vec3(u(rng) < 0 ? -1 : 1, u(rng) * 1e-3f, u(rng) * 1e-3f))};
        RayStats st;
        Hit a, b;
        ASSERT_EQ(brute.intersect(r, a, st), s.intersect(r, b, st))
            << r.origin.x << " " << r.origin.y << " " << r.origin.z << " d " << r.dir.x << " " << r.dir.y << " "
            << r.dir.z << " t " << a.t << " " << b.t << " obj " << a.object << " " << b.object;
        ASSERT_EQ(a.object, b.object);
    }
}

TEST(Bvh, SahTreeIsCheaperThanMedian) {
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
TEST(Bvh, MixKeepsHugeAndUnboundedObjectsOutOfTheTree) {
    Scene s = load_scene(test::source_path("scenes/original.toml"));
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

TEST(Bvh, AllModesAndBuildersRenderTheSameImage) {
    Scene s = load_scene(test::source_path("scenes/original.toml"));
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

namespace {

// The tree's invariants: every primitive in exactly one leaf, every node's box
// holding its children's boxes (interior) or its primitives' boxes (leaf).
void expect_valid_tree(const Bvh& bvh, const std::vector<Aabb>& boxes, const char* what) {
    ASSERT_EQ(bvh.prims().size(), boxes.size()) << what;
    std::vector<int> seen(boxes.size(), 0);
    auto contains = [](const Aabb& outer, const Aabb& inner) {
        for (int a = 0; a < 3; ++a)
            if (!(outer.lo[a] <= inner.lo[a] && inner.hi[a] <= outer.hi[a])) return false;
        return true;
    };
    std::vector<std::uint32_t> stack{0};
    while (!stack.empty()) {
        const BvhNode& n = bvh.nodes()[stack.back()];
        stack.pop_back();
        if (n.leaf()) {
            ASSERT_LE(std::size_t(n.index) + n.count, bvh.prims().size()) << what;
            for (std::uint32_t i = n.index; i < n.index + n.count; ++i) {
                const std::uint32_t p = bvh.prims()[i];
                ASSERT_LT(p, boxes.size()) << what;
                ++seen[p];
                EXPECT_TRUE(contains(n.box, boxes[p])) << what << ": leaf box misses primitive " << p;
            }
        } else {
            ASSERT_LT(std::size_t(n.index) + 1, bvh.nodes().size()) << what;
            for (std::uint32_t c : {n.index, n.index + 1}) {
                EXPECT_TRUE(contains(n.box, bvh.nodes()[c].box)) << what;
                stack.push_back(c);
            }
        }
    }
    for (std::size_t p = 0; p < boxes.size(); ++p) EXPECT_EQ(seen[p], 1) << what << ": primitive " << p;
}

}  // namespace

// Any finite boxes build a valid tree. Before: centroids near the float limit
// overflowed to infinity, and centroid spans below ~5e-38 overflowed the bin
// scale; the bin index became NaN, then INT_MIN, and the SAH builder wrote far
// out of bounds (SIGSEGV).
TEST(Bvh, BuildersAreTotalOnExtremeFiniteBoxes) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1, 1);
    constexpr float big = 3e38f, fmax = std::numeric_limits<float>::max();
    std::vector<std::pair<const char*, std::vector<Aabb>>> inputs;
    auto add = [&](const char* what, auto make) {
        std::vector<Aabb> b;
        for (int i = 0; i < 200; ++i) b.push_back(make(i));
        inputs.emplace_back(what, b);
    };
    add("centres spanning -3e38..3e38", [&](int) {
        const glm::vec3 c(u(rng) * big, u(rng) * big, u(rng) * big);
        return Aabb{c - 1.0f, c + 1.0f};
    });
    add("boxes touching the float limit", [&](int i) {
        const float s = i % 2 ? 1.0f : -1.0f;
        return Aabb{glm::vec3(s * fmax * (0.5f + 0.001f * float(i))), glm::vec3(s * fmax)};
    });
    add("one centre at 3e38, the rest near 0", [&](int i) {
        const glm::vec3 c = i == 0 ? glm::vec3(big) : glm::vec3(u(rng), u(rng), u(rng));
        return Aabb{c - 1.0f, c + 1.0f};
    });
    add("centres spanning 1e-38", [&](int) {
        const glm::vec3 c(u(rng) * 1e-38f, u(rng) * 1e-38f, u(rng) * 1e-38f);
        return Aabb{c - 1e-39f, c + 1e-39f};
    });
    add("centres a few denormal steps apart", [&](int i) {
        const glm::vec3 c(float(i % 7) * 1.4e-45f, 0.0f, float(i % 3) * 1.4e-45f);
        return Aabb{c, c};
    });
    add("tiny boxes far out", [&](int i) {
        const glm::vec3 c(1e30f + float(i) * 1e24f, -1e30f, 0.0f);
        return Aabb{c, c};
    });
    for (const auto& [what, boxes] : inputs)
        for (BvhBuilder b : {BvhBuilder::Median, BvhBuilder::Sah})
            for (int leaf : {1, 4}) {
                const Bvh bvh(boxes, {b, leaf});
                expect_valid_tree(bvh, boxes, what);
                EXPECT_LE(bvh.depth(), Bvh::max_depth) << what;
            }
}

// The tree's shape, whatever the layout of its nodes: each node's box, and
// for a leaf its primitives, in depth-first order.
std::vector<float> shape(const Bvh& bvh) {
    std::vector<float> out;
    std::vector<std::uint32_t> stack{0};
    while (!stack.empty() && !bvh.nodes().empty()) {
        const BvhNode& n = bvh.nodes()[stack.back()];
        stack.pop_back();
        for (int a = 0; a < 3; ++a) out.insert(out.end(), {n.box.lo[a], n.box.hi[a]});
        out.push_back(float(n.count));
        if (n.leaf()) {
            for (std::uint32_t i = n.index; i < n.index + n.count; ++i) out.push_back(float(bvh.prims()[i]));
        } else {
            stack.push_back(n.index + 1);
            stack.push_back(n.index);
        }
    }
    return out;
}

// Builds on several threads make the one-thread tree (subtrees are built
// side by side and appended in a fixed order), valid on inputs large enough
// to be shared out, clusters, equal centroids and extremes included; a
// progress callback that throws (as a signal's does) stops the build and
// reaches the caller.
TEST(Bvh, ThreadedBuildsMakeTheSameTree) {
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<std::pair<const char*, std::vector<Aabb>>> inputs;
    auto add = [&](const char* what, int n, auto make) {
        std::vector<Aabb> b;
        for (int i = 0; i < n; ++i) b.push_back(make(i));
        inputs.emplace_back(what, b);
    };
    add("uniform", 40000, [&](int) {
        const glm::vec3 c(u(rng) * 50, u(rng) * 50, u(rng) * 50);
        return Aabb{c - 0.5f, c + 0.5f};
    });
    add("clusters and equal centroids", 30000, [&](int i) {
        const glm::vec3 c =
            i % 3 == 0 ? glm::vec3(7.0f) : glm::vec3(float(i % 5) * 100.0f) + glm::vec3(u(rng), u(rng), u(rng));
        return Aabb{c - 0.25f, c + 0.25f};
    });
    add("centres spanning -3e38..3e38 and 1e-38", 20000, [&](int i) {
        const float s = i % 2 ? 3e38f : 1e-38f;
        const glm::vec3 c(u(rng) * s, u(rng) * s, u(rng) * s);
        return Aabb{c, c};
    });
    for (const auto& [what, boxes] : inputs)
        for (BvhBuilder b : {BvhBuilder::Median, BvhBuilder::Sah}) {
            BvhSettings c{b, 4};
            c.threads = 1;
            const std::vector<float> one = shape(Bvh(boxes, c));
            for (int threads : {2, 3, 5}) {
                c.threads = threads;
                const Bvh bvh(boxes, c);
                expect_valid_tree(bvh, boxes, what);
                const std::vector<float> many = shape(bvh);
                EXPECT_TRUE(one.size() == many.size() &&
                            std::memcmp(one.data(), many.data(), one.size() * sizeof(float)) == 0)
                    << what << ", " << threads << " threads";
            }
        }
    // Throwing at the second report (the top of the tree, on this thread,
    // before any leaf) and at the first after a leaf (while the subtrees
    // build side by side: the first thread reports at least once more).
    std::vector<Aabb> boxes;
    for (int i = 0; i < 300000; ++i) {
        const glm::vec3 p(u(rng) * 50, u(rng) * 50, u(rng) * 50);
        boxes.push_back({p - 0.5f, p + 0.5f});
    }
    BvhSettings c;
    c.threads = 2;
    int reports = 0;
    const Bvh counted(boxes, c, [&](const char*, double) { ++reports; });
    ASSERT_GE(reports, 3);
    int calls = 0;
    EXPECT_THROW(Bvh(boxes, c,
                     [&](const char*, double) {
                         if (++calls == 2) throw std::runtime_error("interrupted");
                     }),
                 std::runtime_error);
    EXPECT_EQ(calls, 2);
    calls = 0;
    EXPECT_THROW(Bvh(boxes, c,
                     [&](const char*, double fraction) {
                         ++calls;
                         if (fraction > 0.0) throw std::runtime_error("interrupted");
                     }),
                 std::runtime_error);
    EXPECT_GT(calls, 2);
}

// The same extremes through a whole scene: each mode agrees with brute force.
TEST(Bvh, ScenesAtTheFloatLimitMatchBruteForce) {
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
TEST(Bvh, FarRaysMatchBruteForce) {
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

// Centres at x = 2^i: binned SAH puts the largest alone in the last bin and
// the rest in the first, so without the median fallback it peels one object
// per level (depth n). The fallback below median_below bounds the depth by
// median_below + ceil(log2 n) + 1, the bound the traversal stack relies on.
TEST(Bvh, PeelingInputHitsTheMedianFallbackBound) {
    const int n = 120;  // 2^119 ~ 6.6e35: within float range
    std::vector<Aabb> boxes;
    for (int i = 0; i < n; ++i) {
        const float x = std::ldexp(1.0f, i), r = x * 1e-3f;
        boxes.push_back({glm::vec3(x, 0, 0) - r, glm::vec3(x, 0, 0) + r});
    }
    const int log2n = int(std::ceil(std::log2(double(n))));
    for (int below : {4, 16, 32}) {
        BvhSettings c{BvhBuilder::Sah, 1};
        c.median_below = below;
        const Bvh bvh(boxes, c);
        EXPECT_GT(bvh.depth(), below) << "SAH should peel down to the fallback";
        EXPECT_LE(bvh.depth(), below + log2n + 1) << below;
        expect_valid_tree(bvh, boxes, "peeling");
    }
}

// A tree whose depth needs every entry of a small traversal stack: 2^k boxes
// under the median builder give depth k + 1 and need k entries. With exactly
// k, every closest and any hit equals brute force (and RT_DCHECK, on in Debug,
// and AddressSanitizer would catch a push past the end).
TEST(Bvh, SmallStackFilledExactly) {
    constexpr int k = 5;
    std::mt19937 rng(12);
    std::uniform_real_distribution<float> u(-10, 10);
    std::vector<Sph> spheres;
    std::vector<Aabb> boxes;
    for (int i = 0; i < (1 << k); ++i) {
        const Sph s{{u(rng), u(rng), u(rng)}, 0.5f + 0.1f * std::abs(u(rng))};
        spheres.push_back(s);
        boxes.push_back(Aabb{s.c - s.r, s.c + s.r}.padded());
    }
    const Bvh bvh(boxes, {BvhBuilder::Median, 1});
    ASSERT_EQ(bvh.depth(), k + 1);
    const auto rays = random_rays(4000, 21);
    int hits = 0;
    for (const Ray& r : rays) {
        // Brute force over the same spheres.
        float best = INFINITY;
        for (const Sph& s : spheres) {
            float t;
            if (intersect_sphere(s.c, s.r, r, best, t)) best = t;
        }
        RayStats st;
        const float got = bvh.closest<k>(
            r, INFINITY,
            [&](std::uint32_t i, float tmax) {
                float t;
                const Sph& s = spheres[bvh.prims()[i]];
                return intersect_sphere(s.c, s.r, r, tmax, t) ? t : tmax;
            },
            st);
        ASSERT_EQ(got, best);
        const bool blocked = bvh.any<k>(
            r, INFINITY,
            [&](std::uint32_t i) {
                float t;
                const Sph& s = spheres[bvh.prims()[i]];
                return intersect_sphere(s.c, s.r, r, INFINITY, t);
            },
            st);
        ASSERT_EQ(blocked, best < INFINITY);
        hits += best < INFINITY;
    }
    EXPECT_GT(hits, 50);
}

#if RT_SSE
// No float lane carries integer bits: the SSE box test once loaded each
// node's child index (an integer below 2^23, a denormal as a float) into a
// lane it then subtracted and multiplied, which CPUs with slow denormals
// handle in microcode at every node. The x86 MXCSR register's DE flag (bit 1)
// records any denormal operand: a traversal over ordinary boxes sets none.
TEST(Bvh, TraversalTakesNoDenormalOperand) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-20.0f, 20.0f);
    std::vector<Aabb> boxes;
    for (int i = 0; i < 3000; ++i) {
        const glm::vec3 c(u(rng), u(rng), u(rng));
        boxes.push_back(Aabb{c - glm::vec3(0.5f), c + glm::vec3(0.5f)}.padded());
    }
    for (BvhBuilder b : {BvhBuilder::Median, BvhBuilder::Sah}) {
        const Bvh bvh(boxes, {b, 1});
        const auto rays = random_rays(2000, 9);
        RayStats st;
        _mm_setcsr(_mm_getcsr() & ~0x3Fu);  // clear the sticky exception flags
        float sum = 0.0f;
        for (const Ray& r : rays) {
            sum += bvh.closest(
                r, INFINITY, [](std::uint32_t, float t) { return t; }, st);
            sum += float(bvh.any(
                r, 30.0f, [](std::uint32_t i) { return i % 7 == 0; }, st));
        }
        const unsigned flags = _mm_getcsr() & 0x3Fu;
        EXPECT_EQ(flags & 0x2u, 0u) << "a denormal operand (MXCSR DE) during traversal, builder " << int(b) << ", sum "
                                    << sum;
        if (RT_STATS) {
            EXPECT_GT(st.box_tests, 10000u);
        }
    }
}
#endif

TEST(Bvh, LaneCountCountsEveryMask) {
    for (unsigned m = 0; m < 16; ++m) EXPECT_EQ(lane_count(m), unsigned(std::popcount(m))) << m;
}

// A NaN or infinite ray (origin or direction), or a zero direction, never
// hangs or crashes a traversal and never reports a hit: every test scene
// (empty, one sphere, equal centroids, huge spheres, a plane), every
// structure and builder, single rays and packets. The slab test turns NaN
// into "miss" (math/aabb.h), and the shapes' range tests admit no NaN distance.
TEST(Bvh, NaNAndInfiniteRaysMissAndReturn) {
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
                        Hit hits[4];
                        const float tmax[4] = {INFINITY, 1.0f, INFINITY, 1e30f};
                        EXPECT_EQ(s.intersect4(&bad[i], hits, 0xFu, st), 0u);
                        EXPECT_EQ(s.occluded4(&bad[i], tmax, 0xFu, st), 0u);
                    }
                }
            }
        }
    }
    EXPECT_GT(scenes, 20);
}
