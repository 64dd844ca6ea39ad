#include "camera.h"

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "check.h"
#include "unit_vector.h"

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
        const float h = s.view_height > 0.0f ? s.view_height
                                             : 2.0f * dist * std::tan(0.5f * s.fov * std::numbers::pi_v<float> / 180.0f);
        half_h_ = 0.5f * h;
    }
    half_w_ = half_h_ * aspect;
    inv_w_ = 1.0f / float(width);
    inv_h_ = 1.0f / float(height);
}

Ray Camera::generate(float x, float y) const {
    const float sx = (2.0f * x * inv_w_ - 1.0f) * half_w_;  // -half_w .. half_w, left to right
    const float sy = (1.0f - 2.0f * y * inv_h_) * half_h_;  //  half_h .. -half_h, top to bottom
    if (projection_ == Projection::Perspective)
        return {position_, glm::normalize(forward_ + sx * right_ + sy * up_)};
    return {position_ + sx * right_ + sy * up_, forward_};
}

float fov_from_focal_distance(float focal_distance, int height) {
    return 2.0f * std::atan(0.5f * float(height) / focal_distance) * 180.0f / std::numbers::pi_v<float>;
}

}  // namespace rt
