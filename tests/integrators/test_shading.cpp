// Radiance against analytic values: Lambert under a point light, clamped
// cosines, shadows (huge blockers included), mirrors and the depth limit.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "helpers.h"
#include "integrators/direct_light.h"

using namespace rt;
using rt::test::radiance;
using rt::test::scene_from;

namespace {

constexpr float pi_f = std::numbers::pi_v<float>;

const char* one_sphere = R"(
[materials]
grey = { type = "diffuse", albedo = [0.5, 0.25, 1.0] }
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "grey"
[[light]]
position = [3, 0, -4]
intensity = 100
color = [1, 0.5, 2]
)";

}  // namespace

// L = albedo * I * color * cos(theta) / (pi * d^2) at the point (0, 0, -1).
TEST(Shading, LambertUnderAPointLightMatchesTheFormula) {
    const test::Loaded s = scene_from(one_sphere);
    const glm::vec3 L = radiance(s, {{0, 0, -5}, {0, 0, 1}});
    const glm::vec3 to(3, 0, -3);
    const float d2 = glm::dot(to, to), cos = glm::dot(glm::vec3(0, 0, -1), glm::normalize(to));
    const glm::vec3 expected = glm::vec3(0.5f, 0.25f, 1.0f) * 100.0f * glm::vec3(1, 0.5f, 2) * cos / (pi_f * d2);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(L[c], expected[c], 1e-6f * expected[c]) << c;
}

// The cosine clamp, tested where nothing can shadow: a surface point given by
// hand in a scene with lights and no objects. Lights behind the surface add
// exactly 0 (without the clamp they add negative light), and no shadow ray is
// cast toward them; a light in front adds the formula's value.
TEST(Shading, LightBehindTheSurfaceGivesExactlyZero) {
    test::Loaded s = scene_from(
        "[[light]]\nposition = [0, -3, 0]\nintensity = 10\n[[light]]\nposition = [2, -0.001, 0]\nintensity = 10\n");
    SurfacePoint sp;
    sp.p = {0, 0, 0};
    sp.n = {0, 1, 0};
    sp.ns = sp.n;
    RayStats st;
    EXPECT_EQ(direct_light(s, s.render, sp, PathKey{}, Media{}, st), glm::vec3(0.0f));  // both lights below the surface
    if (RT_STATS) {
        EXPECT_EQ(st.shadow, 0u);
    }
    // The same lights above the surface: the formula, cos = 1 and cos = 0.0005.
    sp.n = {0, -1, 0};
    sp.ns = sp.n;
    const glm::vec3 L = direct_light(s, s.render, sp, PathKey{}, Media{}, st);
    const float d2 = 4.0f + 1e-6f, cos = 0.001f / std::sqrt(d2);
    EXPECT_NEAR(L.x, 10.0f / (pi_f * 9.0f) + 10.0f * cos / (pi_f * d2), 1e-6f);
}

TEST(Shading, ShadowBlockedAndUnblocked) {
    const std::string base = std::string(one_sphere) + R"(
[[sphere]]
center = [1.5, 0, -2.5]
radius = 0.3
material = "grey"
)";
    const test::Loaded s = scene_from(base);  // blocker on the segment from (0,0,-1) to the light
    RayStats st;
    EXPECT_EQ(radiance(s, {{0, 0, -5}, {0, 0, 1}}, &st), glm::vec3(0.0f));
    if (RT_STATS) {
        EXPECT_EQ(st.shadow, 1u);
    }
    // The same blocker off the segment: the analytic value again.
    test::Loaded s2 = scene_from(std::string(one_sphere) + R"(
[[sphere]]
center = [1.5, 2, -2.5]
radius = 0.3
material = "grey"
)");
    EXPECT_GT(radiance(s2, {{0, 0, -5}, {0, 0, 1}}).x, 0.0f);
    EXPECT_EQ(radiance(s2, {{0, 0, -5}, {0, 0, 1}}), radiance(scene_from(one_sphere), {{0, 0, -5}, {0, 0, 1}}));
}

// A floor under the inner wall of a huge sphere (radius 1e5, as the original's
// borders): a light beyond that wall is blocked; the wall sees every shadow ray.
TEST(Shading, ShadowBlockedByAHugeSphere) {
    auto scene_with_light_at = [](const char* position) {
        return scene_from(std::string(R"(
[materials]
grey = { type = "diffuse", albedo = [0.5, 0.5, 0.5] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "grey"
[[sphere]]
center = [0, 100005, 0]
radius = 100000
material = "grey"
[[light]]
intensity = 100
position = )") + position +
                          "\n");
    };
    EXPECT_EQ(radiance(scene_with_light_at("[0, 10, 0]"), {{0.5f, 2, 0}, {0, -1, 0}}), glm::vec3(0.0f));
    // The light below the wall: lit, by the formula.
    const glm::vec3 L = radiance(scene_with_light_at("[0.5, 4, 0]"), {{0.5f, 2, 0}, {0, -1, 0}});
    EXPECT_NEAR(L.x, 0.5f * 100.0f / (pi_f * 16.0f), 1e-6f);
}

// A grey mirror at the origin reflects the camera ray back to a lit diffuse
// wall behind the camera: L = tint * L_wall. With max_depth 0 the mirror is black.
TEST(Shading, MirrorReflectsTheWallBehindTheCamera) {
    const std::string text = R"(
[render]
max_depth = 1
[materials]
mirror = { type = "reflective", tint = [0.5, 0.5, 0.5] }
wall = { type = "diffuse", albedo = [0.8, 0.8, 0.8] }
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "mirror"
[[plane]]
point = [0, 0, -10]
normal = [0, 0, 1]
material = "wall"
[[light]]
position = [0, 3, -6]
intensity = 50
)";
    test::Loaded s = scene_from(text);
    SceneSettings rs = s.render;  // what this test renders: the scene keeps its own
    RayStats st;
    const glm::vec3 L = radiance(s, rs, {{0, 0, -5}, {0, 0, 1}}, &st);
    const glm::vec3 to(0, 3, 4);  // wall point (0, 0, -10) to the light
    const float wall = 0.8f * 50.0f * (4.0f / 5.0f) / (pi_f * 25.0f);
    EXPECT_NEAR(L.x, 0.5f * wall, 1e-5f);
    if (RT_STATS) {
        EXPECT_EQ(st.reflection, 1u);
    }
    rs.max_depth = 0;
    EXPECT_EQ(radiance(s, rs, {{0, 0, -5}, {0, 0, 1}}), glm::vec3(0.0f));
}

// Two facing mirrors: the ray bounces exactly max_depth times, then stops.
TEST(Shading, DepthLimitBoundsTheRecursion) {
    test::Loaded s = scene_from(R"(
[render]
background = [1, 1, 1]
[materials]
mirror = { type = "reflective", tint = [1, 1, 1] }
[[plane]]
point = [0, 0, 0]
normal = [0, 0, 1]
material = "mirror"
[[plane]]
point = [0, 0, 10]
normal = [0, 0, -1]
material = "mirror"
)");
    SceneSettings rs = s.render;  // what this test renders: the scene keeps its own
    for (int depth : {0, 1, 3, 7}) {
        rs.max_depth = depth;
        RayStats st;
        const glm::vec3 L = radiance(s, rs, {{0, 0, 5}, glm::normalize(glm::vec3(0.1f, 0, 1))}, &st);
        if (RT_STATS) {
            EXPECT_EQ(st.reflection, std::uint64_t(depth));
        }
        EXPECT_EQ(L, glm::vec3(0.0f));  // the path never escapes to the white background
    }
    // Counted without the counters: a mirror tint of 1/2 halves the radiance
    // per bounce, and the far mirror replaced by an opening to the white
    // background ends the path after one bounce at any depth >= 1.
    test::Loaded open = scene_from(R"(
[render]
background = [1, 1, 1]
[materials]
half = { type = "reflective", tint = [0.5, 0.5, 0.5] }
[[plane]]
point = [0, 0, 0]
normal = [0, 0, 1]
material = "half"
)");
    SceneSettings params = open.render;
    for (int depth : {0, 1, 3}) {
        params.max_depth = depth;
        const glm::vec3 L = radiance(open, params, {{0, 0, 5}, glm::normalize(glm::vec3(0.1f, 0, -1))});
        EXPECT_EQ(L.x, depth == 0 ? 0.0f : 0.5f) << depth;
    }
}

TEST(Shading, MissesSeeTheBackground) {
    test::Loaded s = scene_from(std::string(one_sphere) + "[render]\nbackground = [0.1, 0.2, 0.3]\n");
    EXPECT_EQ(radiance(s, {{0, 0, -5}, {0, 1, 0}}), glm::vec3(0.1f, 0.2f, 0.3f));
}
