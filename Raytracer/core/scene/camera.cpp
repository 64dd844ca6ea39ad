#include "scene/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "base/check.h"
#include "math/unit_vector.h"

namespace rt {

Camera::Camera(const CameraSettings& s, int width, int height) : projection_(s.projection), position_(s.position) {
    RT_CHECK(width > 0 && height > 0);
    forward_ = unit_vector(s.look_at - s.position);
    // right = forward x up: with up = -y and forward = +z, image x runs along
    // world +x and image y (down) along world +y, as in the original.
    right_ = glm::normalize(glm::cross(forward_, unit_vector(s.up)));
    up_ = glm::cross(right_, forward_);
    const float aspect = float(width) / float(height);
    if (projection_ == Projection::Perspective) {
        half_h_ = std::tan(0.5f * s.fov * std::numbers::pi_v<float> / 180.0f);
    } else {
        const float dist = glm::length(s.look_at - s.position);
        const float h = s.view_height > 0.0f
                            ? s.view_height
                            : 2.0f * dist * std::tan(0.5f * s.fov * std::numbers::pi_v<float> / 180.0f);
        half_h_ = 0.5f * h;
    }
    half_w_ = half_h_ * aspect;
    if (projection_ == Projection::Perspective && s.aperture > 0.0f) {
        lens_radius_ = s.aperture;
        focus_ = s.focus_distance > 0.0f ? s.focus_distance : glm::length(s.look_at - s.position);
    }
    inv_w_ = 1.0f / float(width);
    inv_h_ = 1.0f / float(height);
}

void Camera::generate_packet(const glm::vec2* film, int count, Ray* out) const {
    constexpr int P = packet_width;
    auto at = [&](int k) { return film[k < count ? k : 0]; };  // unused lanes copy lane 0
    Vec3<P> o, d;
    generate<P>(Float<P>::from([&](int k) { return at(k).x; }), Float<P>::from([&](int k) { return at(k).y; }), o, d);
    float c[3][P];
    for (int a = 0; a < 3; ++a) d[a].store(c[a]);
    for (int k = 0; k < count; ++k) out[k].dir = {c[0][k], c[1][k], c[2][k]};
    if (projection_ == Projection::Perspective) {
        for (int k = 0; k < count; ++k) out[k].origin = position_;
        return;
    }
    for (int a = 0; a < 3; ++a) o[a].store(c[a]);
    for (int k = 0; k < count; ++k) out[k].origin = {c[0][k], c[1][k], c[2][k]};
}

void Camera::through_lens(Ray& ray, const glm::vec2& u) const {
    // Shirley and Chiu, "A Low Distortion Map Between Disk and Square" (1997):
    // equal areas of the square to equal areas of the disc.
    const float a = 2.0f * u.x - 1.0f, b = 2.0f * u.y - 1.0f;
    float r = 0.0f, phi = 0.0f;
    constexpr float quarter = 0.25f * std::numbers::pi_v<float>;
    if (a * a > b * b) {
        r = a;
        phi = quarter * (b / a);
    } else if (b != 0.0f) {
        r = b;
        phi = 2.0f * quarter - quarter * (a / b);
    }
    const glm::vec3 lens = position_ + (lens_radius_ * r) * (std::cos(phi) * right_ + std::sin(phi) * up_);
    const glm::vec3 focus = ray.origin + ray.dir * (focus_ / glm::dot(ray.dir, forward_));
    ray = {lens, glm::normalize(focus - lens)};
}

float fov_from_focal_distance(float focal_distance, int height) {
    return 2.0f * std::atan(0.5f * float(height) / focal_distance) * 180.0f / std::numbers::pi_v<float>;
}

void zoom(CameraSettings& c, const CameraSettings& home, float f) {
    const glm::vec3 offset = c.position - c.look_at;
    const float d = glm::length(offset), d0 = glm::length(home.position - home.look_at);
    if (!(d > 0.0f) || !(d0 > 0.0f) || !(f > 0.0f)) return;
    const float to = std::clamp(d * f, 1e-3f * d0, 1e3f * d0);
    c.position = c.look_at + offset * (to / d);
    if (c.view_height > 0.0f) {
        const float h0 = home.view_height > 0.0f ? home.view_height : c.view_height;
        c.view_height = std::clamp(c.view_height * f, 1e-3f * h0, 1e3f * h0);
    }
}

}  // namespace rt
