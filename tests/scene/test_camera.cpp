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

// The thin lens. A point on the plane in focus is met by every ray through
// its film point, whatever the lens sample (within float rounding). The rays
// of the image's centre, from lens radius a toward the axis point at the focus
// distance f, cross the plane at distance z at radius a |z - f| / f: a point
// there is seen spread over that disc (the thin lens's circle of confusion,
// measured in the object's plane).
TEST(Camera, ThinLensKeepsThePlaneInFocusSharp) {
    for (const View& v : views) {
        CameraSettings s{Projection::Perspective, v.position, v.look_at, v.up, 50.0f, 0.0f};
        s.aperture = 0.3f;
        s.focus_distance = 7.0f;
        const Camera cam(s, 64, 48);
        ASSERT_TRUE(cam.has_lens());
        std::mt19937 rng(5);
        std::uniform_real_distribution<float> unit(0.0f, 1.0f);
        for (int film = 0; film < 20; ++film) {
            const float x = 64.0f * unit(rng), y = 48.0f * unit(rng);
            const Ray pin = cam.generate(x, y);
            const glm::vec3 sharp = pin.at(7.0f / glm::dot(pin.dir, cam.forward()));
            for (int k = 0; k < 50; ++k) {
                Ray r = pin;
                cam.through_lens(r, {unit(rng), unit(rng)});
                EXPECT_NEAR(glm::length(r.dir), 1.0f, 1e-6f);
                // Within the lens disc about the eye, in the lens plane.
                EXPECT_LE(glm::length(r.origin - v.position), 0.3f * (1.0f + 1e-5f));
                EXPECT_NEAR(glm::dot(r.origin - v.position, cam.forward()), 0.0f, 1e-5f);
                const glm::vec3 met = r.at(glm::dot(sharp - r.origin, r.dir));
                expect_vec(met, sharp, 4e-6f * glm::length(sharp - v.position) + 1e-6f);
            }
        }
    }
}

TEST(Camera, ThinLensBlursByTheCircleOfConfusion) {
    CameraSettings s{Projection::Perspective, {0, 0, 0}, {0, 0, 1}, {0, 1, 0}, 40.0f, 0.0f};
    s.aperture = 0.25f;  // focus_distance 0: the look-at distance, 1
    s.look_at = {0, 0, 4};
    const Camera cam(s, 32, 32);
    const Ray pin = cam.generate(16.0f, 16.0f);  // along the axis
    for (const float z : {1.0f, 2.0f, 3.0f, 6.0f, 12.0f}) {
        const float want = 0.25f * std::fabs(z - 4.0f) / 4.0f;
        float most = 0.0f;
        double mean_r2 = 0.0;
        const int n = 64;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                Ray r = pin;
                cam.through_lens(r, {(float(i) + 0.5f) / n, (float(j) + 0.5f) / n});
                const glm::vec3 q = r.at((z - r.origin.z) / r.dir.z);
                const float rad = std::hypot(q.x, q.y);
                most = std::max(most, rad);
                mean_r2 += double(rad) * rad / (n * n);
            }
        // The disc's edge, and its uniform fill (mean r^2 = R^2 / 2: the
        // concentric map keeps areas).
        EXPECT_NEAR(most, want * (1.0f - 1.0f / n), want * 1e-3f + 1e-6f) << z;
        EXPECT_NEAR(mean_r2, 0.5 * want * want, 0.01 * want * want) << z;
    }
}

TEST(Camera, APinholeAndAnOrthographicViewHaveNoLens) {
    CameraSettings s;
    EXPECT_FALSE(Camera(s, 8, 8).has_lens());
    s.aperture = 0.1f;
    s.projection = Projection::Orthographic;  // the loader refuses this; --camera orthographic drops the lens
    EXPECT_FALSE(Camera(s, 8, 8).has_lens());
}
