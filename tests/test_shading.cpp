// Radiance against analytic values: Lambert under a point light, clamped
// cosines, shadows (huge blockers included), mirrors and the depth limit.
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "helpers.h"

using namespace rt;
using rt::test::scene_from;

namespace {

constexpr float pi = std::numbers::pi_v<float>;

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

glm::vec3 radiance(const Scene& s, const Ray& r, RayStats* out = nullptr) {
    RayStats st;
    const glm::vec3 L = trace(s, r, 0, st);
    if (out) *out = st;
    return L;
}

}  // namespace

// L = albedo * I * color * cos(theta) / (pi * d^2) at the point (0, 0, -1).
TEST(Shading, LambertUnderAPointLightMatchesTheFormula) {
    const Scene s = scene_from(one_sphere);
    const glm::vec3 L = radiance(s, {{0, 0, -5}, {0, 0, 1}});
    const glm::vec3 to(3, 0, -3);
    const float d2 = glm::dot(to, to), cos = glm::dot(glm::vec3(0, 0, -1), glm::normalize(to));
    const glm::vec3 expected = glm::vec3(0.5f, 0.25f, 1.0f) * 100.0f * glm::vec3(1, 0.5f, 2) * cos / (pi * d2);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(L[c], expected[c], 1e-6f * expected[c]) << c;
}

TEST(Shading, LightBehindTheSurfaceGivesExactlyZero) {
    Scene s = scene_from(one_sphere);
    s.lights[0].position = {0, 0, 10};  // behind the sphere as seen from the hit point
    const glm::vec3 L = radiance(s, {{0, 0, -5}, {0, 0, 1}});
    EXPECT_EQ(L, glm::vec3(0.0f));  // not negative
    // At a grazing point the cosine is ~0 and must stay >= 0.
    s.lights[0].position = {0, 10, -1};
    const glm::vec3 g = radiance(s, {{0.999f, 0, -5}, {0, 0, 1}});
    for (int c = 0; c < 3; ++c) EXPECT_GE(g[c], 0.0f);
}

TEST(Shading, ShadowBlockedAndUnblocked) {
    const std::string base = std::string(one_sphere) + R"(
[[sphere]]
center = [1.5, 0, -2.5]
radius = 0.3
material = "grey"
)";
    const Scene s = scene_from(base);  // blocker on the segment from (0,0,-1) to the light
    RayStats st;
    EXPECT_EQ(radiance(s, {{0, 0, -5}, {0, 0, 1}}, &st), glm::vec3(0.0f));
    EXPECT_EQ(st.shadow, 1u);
    // The same blocker off the segment: the analytic value again.
    Scene s2 = scene_from(std::string(one_sphere) + R"(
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
position = )") + position + "\n");
    };
    EXPECT_EQ(radiance(scene_with_light_at("[0, 10, 0]"), {{0.5f, 2, 0}, {0, -1, 0}}), glm::vec3(0.0f));
    // The light below the wall: lit, by the formula.
    const glm::vec3 L = radiance(scene_with_light_at("[0.5, 4, 0]"), {{0.5f, 2, 0}, {0, -1, 0}});
    EXPECT_NEAR(L.x, 0.5f * 100.0f / (pi * 16.0f), 1e-6f);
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
    Scene s = scene_from(text);
    RayStats st;
    const glm::vec3 L = radiance(s, {{0, 0, -5}, {0, 0, 1}}, &st);
    const glm::vec3 to(0, 3, 4);  // wall point (0, 0, -10) to the light
    const float wall = 0.8f * 50.0f * (4.0f / 5.0f) / (pi * 25.0f);
    EXPECT_NEAR(L.x, 0.5f * wall, 1e-5f);
    EXPECT_EQ(st.reflection, 1u);
    s.render.max_depth = 0;
    EXPECT_EQ(radiance(s, {{0, 0, -5}, {0, 0, 1}}), glm::vec3(0.0f));
}

// Two facing mirrors: the ray bounces exactly max_depth times, then stops.
TEST(Shading, DepthLimitBoundsTheRecursion) {
    Scene s = scene_from(R"(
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
    for (int depth : {0, 1, 3, 7}) {
        s.render.max_depth = depth;
        RayStats st;
        const glm::vec3 L = radiance(s, {{0, 0, 5}, glm::normalize(glm::vec3(0.1f, 0, 1))}, &st);
        EXPECT_EQ(st.reflection, std::uint64_t(depth));
        EXPECT_EQ(L, glm::vec3(0.0f));  // the path never escapes to the white background
    }
}

TEST(Shading, MissesSeeTheBackground) {
    Scene s = scene_from(std::string(one_sphere) + "[render]\nbackground = [0.1, 0.2, 0.3]\n");
    EXPECT_EQ(radiance(s, {{0, 0, -5}, {0, 1, 0}}), glm::vec3(0.1f, 0.2f, 0.3f));
}
