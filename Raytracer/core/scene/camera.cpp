#include "scene/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#endif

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

void Camera::generate4(const glm::vec2* film, int count, Ray* out) const {
#if defined(__SSE2__) || defined(_M_X64)
    if (projection_ == Projection::Perspective) {
        // generate()'s operations in its order, lane by lane (SSE's division
        // and square root are exactly rounded, as the scalar ones).
        auto at = [&](int k) { return film[k < count ? k : 0]; };  // unused lanes copy lane 0
        const __m128 two = _mm_set1_ps(2.0f), one = _mm_set1_ps(1.0f);
        const __m128 X = _mm_setr_ps(at(0).x, at(1).x, at(2).x, at(3).x), Y = _mm_setr_ps(at(0).y, at(1).y, at(2).y, at(3).y);
        const __m128 sx = _mm_mul_ps(_mm_sub_ps(_mm_mul_ps(_mm_mul_ps(two, X), _mm_set1_ps(inv_w_)), one), _mm_set1_ps(half_w_));
        const __m128 sy = _mm_mul_ps(_mm_sub_ps(one, _mm_mul_ps(_mm_mul_ps(two, Y), _mm_set1_ps(inv_h_))), _mm_set1_ps(half_h_));
        __m128 v[3];
        for (int a = 0; a < 3; ++a)
            v[a] = _mm_add_ps(_mm_add_ps(_mm_set1_ps(forward_[a]), _mm_mul_ps(sx, _mm_set1_ps(right_[a]))),
                              _mm_mul_ps(sy, _mm_set1_ps(up_[a])));
        const __m128 len2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(v[0], v[0]), _mm_mul_ps(v[1], v[1])), _mm_mul_ps(v[2], v[2]));
        const __m128 inv = _mm_div_ps(one, _mm_sqrt_ps(len2));  // glm::normalize: v * (1 / sqrt(v . v))
        alignas(16) float d[3][4];
        for (int a = 0; a < 3; ++a) _mm_store_ps(d[a], _mm_mul_ps(v[a], inv));
        for (int k = 0; k < count; ++k) out[k] = {position_, {d[0][k], d[1][k], d[2][k]}};
        return;
    }
#endif
    for (int k = 0; k < count; ++k) out[k] = generate(film[k].x, film[k].y);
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
