// Camera rays: centre and corners for both models, in any orientation, and
// the original's convention (world +y down in the picture).
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "scene/camera.h"

using namespace rt;

namespace {

void expect_vec(const glm::vec3& a, const glm::vec3& b, float tol = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

struct View {
    glm::vec3 position, look_at, up;
};

// Orientations: the original's, looking straight down, a diagonal, looking back.
const View views[] = {
    {{0, 0, -500}, {0, 0, 0}, {0, -1, 0}},
    {{0, 10, 0}, {0, 0, 0}, {0, 0, 1}},
    {{3, 4, 5}, {-1, 0.5f, 2}, {0, 1, 0}},
    {{1, 2, 3}, {1, 2, -7}, {1, 1, 0}},
};

}  // namespace

TEST(Camera, PerspectiveCentreAndCorners) {
    for (const View& v : views) {
        CameraSettings s{Projection::Perspective, v.position, v.look_at, v.up, 60.0f, 0.0f};
        const int w = 200, h = 100;
        const Camera cam(s, w, h);
        const glm::vec3 fwd = glm::normalize(v.look_at - v.position);
        const Ray centre = cam.generate(w / 2.0f, h / 2.0f);
        expect_vec(centre.origin, v.position);
        expect_vec(centre.dir, fwd);
        // Basis: orthonormal, up on the side of the requested up vector.
        EXPECT_NEAR(glm::dot(cam.right(), cam.up()), 0.0f, 1e-6f);
        EXPECT_NEAR(glm::dot(cam.up(), fwd), 0.0f, 1e-6f);
        EXPECT_GT(glm::dot(cam.up(), v.up), 0.0f);
        const float th = std::tan(30.0f * std::numbers::pi_v<float> / 180.0f), tw = th * 2.0f;
        const Ray tl = cam.generate(0, 0), br = cam.generate(float(w), float(h));
        expect_vec(tl.dir, glm::normalize(fwd - tw * cam.right() + th * cam.up()));
        expect_vec(br.dir, glm::normalize(fwd + tw * cam.right() - th * cam.up()));
        // Top edge centre: exactly half the vertical field of view above forward.
        const Ray top = cam.generate(w / 2.0f, 0);
        EXPECT_NEAR(std::acos(glm::dot(top.dir, fwd)), 30.0f * std::numbers::pi_v<float> / 180.0f, 1e-5f);
    }
}

TEST(Camera, OrthographicCentreAndCorners) {
    for (const View& v : views) {
        CameraSettings s{Projection::Orthographic, v.position, v.look_at, v.up, 60.0f, 8.0f};
        const Camera cam(s, 300, 200);
        const glm::vec3 fwd = glm::normalize(v.look_at - v.position);
        const Ray centre = cam.generate(150, 100);
        expect_vec(centre.origin, v.position);
        expect_vec(centre.dir, fwd);
        const Ray tl = cam.generate(0, 0);
        expect_vec(tl.dir, fwd);
        expect_vec(tl.origin, v.position - 6.0f * cam.right() + 4.0f * cam.up());  // height 8, width 12
    }
}

TEST(Camera, OrthographicDefaultHeightMatchesPerspectiveAtLookAt) {
    // view_height 0: the orthographic view shows what the perspective view
    // shows in the look-at plane (the original scene: 1000 units at distance 500).
    CameraSettings s{Projection::Orthographic, {0, 0, -500}, {0, 0, 0}, {0, -1, 0}, 90.0f, 0.0f};
    const Camera cam(s, 100, 100);
    EXPECT_NEAR(cam.view_height(), 1000.0f, 1e-2f);
}

TEST(Camera, OriginalConventionWorldYPointsDown) {
    CameraSettings s{Projection::Perspective, {0, 0, -500}, {0, 0, 0}, {0, -1, 0}, 90.0f, 0.0f};
    const Camera cam(s, 1000, 1000);
    // Pixel (0, 0) looks toward world (-500, -500, 0): the original's image plane.
    const Ray r = cam.generate(0, 0);
    const glm::vec3 on_plane = r.at(500.0f / r.dir.z);
    expect_vec(on_plane, {-500, -500, 0}, 1e-2f);
    const Ray r2 = cam.generate(1000, 1000);
    expect_vec(r2.at(500.0f / r2.dir.z), {500, 500, 0}, 1e-2f);
}

TEST(Camera, FocalDistanceGivesTheOriginalsFieldOfView) {
    EXPECT_NEAR(fov_from_focal_distance(500, 1000), 90.0f, 1e-4f);
}

// generate_packet (SSE or AVX for perspective) gives generate()'s rays bit
// for bit, for any count of lanes, at random film positions and unusual views.
TEST(Camera, APacketEqualsOneAtATime) {
    constexpr int P = packet_width;
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (Projection p : {Projection::Perspective, Projection::Orthographic}) {
        CameraSettings s;
        s.projection = p;
        s.position = {1.5f, -2.0f, 30.0f};
        s.look_at = {-0.25f, 0.5f, 0.0f};
        s.up = {0.3f, 1.0f, 0.1f};
        s.fov = 73.0f;
        const Camera cam(s, 640, 360);
        for (int trial = 0; trial < 2000; ++trial) {
            const int count = 1 + trial % P;
            glm::vec2 film[P];
            for (auto& f : film) f = {640.0f * u(rng), 360.0f * u(rng)};
            Ray got[P];
            cam.generate_packet(film, count, got);
            for (int k = 0; k < count; ++k) {
                const Ray want = cam.generate(film[k].x, film[k].y);
                ASSERT_EQ(std::memcmp(&got[k], &want, sizeof(Ray)), 0) << "projection " << int(p) << " lane " << k;
            }
        }
    }
}
