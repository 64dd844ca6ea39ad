// The BVH itself: tree shape, depth bound, builders on extreme boxes,
// threaded builds, the traversal stack and its float operands. Queries
// through the scene's aggregate are tests/scene/test_aggregate.cpp.
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "bvh/wide.h"
#include "geometry/sphere.h"
#include "helpers.h"
#include "sphere_scenes.h"

using namespace rt;

using test::make_scene;
using test::random_rays;
using test::Sph;
using test::test_scenes;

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
        float got = INFINITY;
        bvh.traverse<false, k>(
            r, got,
            [&](std::uint32_t i, float& tmax) {
                float t;
                const Sph& s = spheres[bvh.prims()[i]];
                if (!intersect_sphere(s.c, s.r, r, tmax, t)) return false;
                tmax = t;
                return true;
            },
            st);
        ASSERT_EQ(got, best);
        float bound = INFINITY;
        const bool blocked = bvh.traverse<true, k>(
            r, bound,
            [&](std::uint32_t i, float&) {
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
            float tmax = INFINITY, bound = 30.0f;
            bvh.traverse<false>(
                r, tmax, [](std::uint32_t, float&) { return false; }, st);
            sum += tmax;
            sum += float(bvh.traverse<true>(
                r, bound, [](std::uint32_t i, float&) { return i % 7 == 0; }, st));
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

// The wide tree (bvh/wide.h) at 4 and 8 children finds what the binary tree
// it was collapsed from finds, closest and any hit, on the scenes that break
// naive traversals, every builder and leaf size: the same primitive at the
// same distance (ties by index), the same blocked or not.
template <int W>
void wide_equals_binary() {
    const auto rays = random_rays(600, 29);
    long checked = 0;
    for (const auto& spheres : test_scenes())
        for (BvhBuilder b : {BvhBuilder::Median, BvhBuilder::Sah})
            for (int leaf : {1, 4}) {
                std::vector<Aabb> boxes;
                for (const Sph& s : spheres) boxes.push_back(Aabb{s.c - glm::vec3(s.r), s.c + glm::vec3(s.r)}.padded());
                BvhSettings config;
                config.builder = b;
                config.max_leaf = leaf;
                const Bvh bvh(boxes, config);
                const WideBvh<W> wide(bvh);
                EXPECT_EQ(wide.empty(), bvh.empty());
                for (const Ray& ray : rays) {
                    RayStats st;
                    auto closest = [&](auto&& traverse) {
                        float tmax = INFINITY;
                        std::uint32_t best = UINT32_MAX;
                        traverse(tmax, [&](std::uint32_t i, float& t) {
                            const Sph& s = spheres[bvh.prims()[i]];
                            float hit;
                            if (!intersect_sphere(s.c, s.r, ray, t * 1.0000001f, hit) || hit > t) return false;
                            if (hit < t || (hit == t && bvh.prims()[i] < best)) {
                                t = hit;
                                best = bvh.prims()[i];
                                return true;
                            }
                            return false;
                        });
                        return std::pair{tmax, best};
                    };
                    const auto want = closest([&](float& t, auto&& f) { bvh.traverse<false>(ray, t, f, st); });
                    const auto got = closest([&](float& t, auto&& f) { wide.template traverse<false>(ray, t, f, st); });
                    ASSERT_EQ(got.second, want.second) << W << " wide";
                    ASSERT_EQ(std::memcmp(&got.first, &want.first, sizeof(float)), 0);
                    const float len = std::isfinite(want.first) ? want.first * 0.999f : 30.0f;
                    auto blocked = [&](std::uint32_t i, float&) {
                        const Sph& s = spheres[bvh.prims()[i]];
                        float hit;
                        return intersect_sphere(s.c, s.r, ray, len, hit);
                    };
                    float t1 = len, t2 = len;
                    ASSERT_EQ(wide.template traverse<true>(ray, t1, blocked, st),
                              bvh.traverse<true>(ray, t2, blocked, st));
                    ++checked;
                }
            }
    EXPECT_GT(checked, 8000);
}

TEST(WideBvh, FourWideFindsWhatTheBinaryTreeFinds) { wide_equals_binary<4>(); }
TEST(WideBvh, EightWideFindsWhatTheBinaryTreeFinds) { wide_equals_binary<8>(); }
