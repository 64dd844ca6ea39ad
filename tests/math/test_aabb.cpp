// The slab test (math/aabb.h): axis-parallel rays, face planes, signed
// zeros and flat boxes, where the plain test on the exact box fails and the
// padded, widened one the BVH uses does not.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "bvh/bvh.h"
#include "math/aabb.h"

using namespace rt;

TEST(Aabb, AxisParallelRays) {
    const Aabb b{{-1, -1, -1}, {1, 1, 1}};
    auto test = [&](glm::vec3 o, glm::vec3 d) { return intersect_aabb(b, o, 1.0f / d, INFINITY); };
    EXPECT_FLOAT_EQ(test({0, 0, -5}, {0, 0, 1}), 4.0f);
    EXPECT_TRUE(std::isinf(test({2, 0, -5}, {0, 0, 1})));  // parallel to x slabs, outside them
    // Along a face of the object's box: the naive box says "undecided" (0 * inf);
    // the padded box that structures store contains the face, so the ray that
    // grazes geometry on that face enters the box.
    const Aabb p = b.padded();
    EXPECT_NEAR(intersect_aabb(p, {1, 0, -5}, 1.0f / glm::vec3(0, 0, 1), INFINITY), 4.0f, 1e-5f);
    EXPECT_NEAR(intersect_aabb(p, {-1, 1, -5}, 1.0f / glm::vec3(0, 0, 1), INFINITY), 4.0f, 1e-5f);
    // The naive (unpadded) box: a ray in its face plane meets 0 * inf = NaN
    // in that slab; min and max let the other operand through (math/simd.h),
    // so that slab constrains nothing and the ray enters where the others say.
    EXPECT_FLOAT_EQ(test({1, 0, -5}, {0, 0, 1}), 4.0f);
    EXPECT_FLOAT_EQ(test({-1, 1, -5}, {0, 0, 1}), 4.0f);
    EXPECT_FLOAT_EQ(test({0, 0, 0}, {0, 1, 0}), 0.0f);    // inside
    EXPECT_TRUE(std::isinf(test({0, 0, 5}, {0, 0, 1})));  // behind
}

// The slab test where it divides by zero or the box is flat, about each axis
// in turn: rays in a face plane, with -0 or +0 direction components, and rays
// in the plane of a zero-thickness box (a floor rectangle's) all touch the
// box. The plain test on the exact box misses the ray along an edge with a
// -0 component on every axis (there both of a slab's distances are NaN or
// -inf); the padded box with widened far distances (what the BVH stores and
// uses) never misses one.
TEST(Aabb, FacePlanesSignedZerosAndFlatBoxes) {
    int plain_misses = 0, ours_misses = 0, rays = 0;
    for (int axis = 0; axis < 3; ++axis) {
        auto turn = [axis](glm::vec3 v) { return glm::vec3(v[axis], v[(axis + 1) % 3], v[(axis + 2) % 3]); };
        const Aabb cube{glm::vec3(-1.0f), glm::vec3(1.0f)};
        const Aabb flat{turn({-1.0f, 0.0f, -1.0f}), turn({1.0f, 0.0f, 1.0f})};
        struct Case {
            const Aabb* box;
            glm::vec3 o, d;
        };
        const Case cases[] = {
            {&cube, turn({1.0f, 0.3f, -5.0f}), turn({0.0f, 0.0f, 1.0f})},     // in the face plane x = 1
            {&cube, turn({-1.0f, -1.0f, 5.0f}), turn({-0.0f, 0.0f, -1.0f})},  // along an edge, a -0 component
            {&cube, turn({1.0f, 1.0f, -5.0f}), turn({-0.0f, -0.0f, 1.0f})},   // along an edge, two -0 components
            {&flat, turn({-3.0f, 0.0f, 0.2f}), turn({1.0f, 0.0f, 0.0f})},     // in the plane of a flat box
            {&flat, turn({-3.0f, 0.0f, -3.0f}), turn(glm::normalize(glm::vec3(1.0f, -0.0f, 1.0f)))},
        };
        for (const Case& c : cases) {
            const Aabb box{turn(c.box->lo), turn(c.box->hi)};
            const Aabb& b = c.box == &flat ? *c.box : box;
            const glm::vec3 o = c.box == &flat ? c.o : turn(c.o), d = c.box == &flat ? c.d : turn(c.d);
            ++rays;
            plain_misses += intersect_aabb(b, o, 1.0f / d, INFINITY) == INFINITY;
            const bool ours_hit = intersect_aabb(b.padded(), o, 1.0f / d, INFINITY, box_widen) < INFINITY;
            ours_misses += !ours_hit;
            EXPECT_TRUE(ours_hit) << "axis " << axis << " origin " << o.x << " " << o.y << " " << o.z;
        }
    }
    std::printf("rays touching a box: the plain slab test misses %d of %d, ours %d\n", plain_misses, rays, ours_misses);
    EXPECT_GE(plain_misses, 3);
}
