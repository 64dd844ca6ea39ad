#pragma once
#include <cstdint>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "math/ray.h"
#include "math/simd.h"

namespace rt {

enum class Projection : std::uint8_t { Perspective, Orthographic };

struct CameraSettings {
    Projection projection = Projection::Perspective;  // which of the two models generate() uses
    glm::vec3 position{0.0f, 0.0f, -5.0f};            // eye (perspective) or centre of the view (orthographic)
    glm::vec3 look_at{0.0f};                          // point at the centre of the image; != position
    glm::vec3 up{0.0f, 1.0f, 0.0f};  // world direction that points up in the image; not parallel to the view
    float fov = 60.0f;               // perspective: vertical field of view in degrees, in (0, 180)
    float view_height = 0.0f;        // orthographic: height of the view in world units; 0 = the height
                                     // the perspective view has at the look-at distance
    float aperture = 0.0f;           // perspective: radius of the thin lens in world units; 0 = a pinhole
    float focus_distance = 0.0f;     // perspective: distance along the view of the plane in focus; 0 = look_at's
};

// Film coordinates: (x, y) in pixels, x right, y down, (0, 0) the top-left
// corner of the image and (width, height) the bottom-right one.
class Camera {
public:
    Camera(const CameraSettings& settings, int width, int height);

    // The rays through film points (x, y), N at a time (math/simd.h): one
    // kernel for a ray and for a packet, lane by lane the same bits.
    template <int N>
    void generate(const Float<N>& x, const Float<N>& y, Vec3<N>& origin, Vec3<N>& dir) const {
        const Float<N> one = 1.0f, two = 2.0f;
        const Float<N> sx = (two * x * Float<N>(inv_w_) - one) * Float<N>(half_w_);  // -half_w .. half_w, left to right
        const Float<N> sy =
            (one - two * y * Float<N>(inv_h_)) * Float<N>(half_h_);  //  half_h .. -half_h, top to bottom
        const Vec3<N> side = sx * Vec3<N>(right_), lift = sy * Vec3<N>(up_);
        if (projection_ == Projection::Perspective) {
            const Vec3<N> v = Vec3<N>(forward_) + side + lift;
            dir = v * (one / sqrt(dot(v, v)));  // glm::normalize: v * (1 / sqrt(v . v))
            origin = Vec3<N>(position_);
        } else {
            origin = Vec3<N>(position_) + side + lift;
            dir = Vec3<N>(forward_);
        }
    }
    Ray generate(float x, float y) const {
        Vec3<1> o, d;
        generate<1>(x, y, o, d);
        return {o.lane(0), d.lane(0)};
    }
    // A thin lens (Kolb et al. 1995; pbrt-v4 section 5.2.3): when
    // has_lens(), ray, one of generate()'s, moves to the lens point that u
    // in [0, 1)^2 picks (Shirley and Chiu's concentric map onto the disc of
    // radius aperture about the eye) and turns toward the point where it met
    // the plane in focus, distance focus_distance along the view. Points on
    // that plane stay sharp; the rest blur into discs (the circle of confusion).
    bool has_lens() const { return lens_radius_ > 0.0f; }
    void through_lens(Ray& ray, const glm::vec2& u) const;

    // generate(film[k].x, film[k].y) for k < count (at most packet_width,
    // math/simd.h) into out, bit for bit.
    void generate_packet(const glm::vec2* film, int count, Ray* out) const;

    glm::vec3 forward() const { return forward_; }
    glm::vec3 right() const { return right_; }
    glm::vec3 up() const { return up_; }
    float view_height() const { return 2.0f * half_h_; }  // world units (orthographic) or on the unit-distance plane

private:
    Projection projection_;
    glm::vec3 position_, forward_, right_, up_;
    float half_w_ = 0, half_h_ = 0;  // half extents of the view plane (at distance 1 for perspective)
    float inv_w_ = 0, inv_h_ = 0;
    float lens_radius_ = 0, focus_ = 0;  // the thin lens: radius, distance of the plane in focus
};

// Vertical field of view, in degrees, that an image plane `focal_distance`
// pixels from the eye gives an image `height` pixels tall (the original's model).
float fov_from_focal_distance(float focal_distance, int height);

// The window's wheel zoom: moves c.position toward c.look_at by factor f
// (and scales c.view_height), kept within 1e-3 and 1e3 times home's
// distance and view height: no number of clicks puts the eye on its look-at
// point (a camera the loader refuses, an image gone black) or at infinity.
void zoom(CameraSettings& c, const CameraSettings& home, float f);

}  // namespace rt
