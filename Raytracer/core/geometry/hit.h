#pragma once
// Two-stage intersection: traversal keeps only the small Hit; the surface
// (point, normal, material) is computed once, for the winning hit.
#include <bit>
#include <cstdint>
#include <limits>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace rt {

struct Hit {
    float t = std::numeric_limits<float>::infinity();  // closest distance so far; the search bound
    std::uint32_t object = UINT32_MAX;                 // index into Scene::objects()
    std::uint32_t prim = 0;                            // primitive inside the object (triangle of a mesh)
    float u = 0.0f, v = 0.0f;                          // parametric coordinates on the primitive

    bool found() const { return object != UINT32_MAX; }
};

// Search bound that also admits a tie with the closest hit so far at t: the
// next float up (t >= 0; infinity stays infinity). Equal distances then go to
// the lower object (the scene) or triangle (a mesh) number, so every structure
// and traversal order picks the same hit.
inline float tie_bound(float t) {
    return t < std::numeric_limits<float>::infinity() ? std::bit_cast<float>(std::bit_cast<std::uint32_t>(t) + 1u) : t;
}

struct SurfacePoint {
    glm::vec3 p{0.0f};    // hit position
    glm::vec3 err{0.0f};  // bound on |p - the exact surface point| per coordinate (offset.h steps past it)
    glm::vec3 n{0.0f};    // unit geometric normal, facing the side the ray came from
    glm::vec3 ns{
        0.0f};  // unit shading normal on the same side: n, or a smooth mesh's interpolated normal (set it with n)
    bool front = true;  // true when the ray hit the outside (the side the object's normal points to)
    std::uint32_t material = 0;
};

// The surface point every shape returns, with the one face-forward rule:
// outward is the shape's unit normal on its outside at p; the point's normal
// faces the ray (direction dir) instead, and front says whether the ray came
// from the outside. A ray exactly tangent to the surface (dot = 0) counts as
// hitting the back.
inline SurfacePoint oriented_surface(const glm::vec3& p, const glm::vec3& err, const glm::vec3& outward,
                                     const glm::vec3& dir, std::uint32_t material) {
    SurfacePoint s;
    s.p = p;
    s.err = err;
    s.front = glm::dot(outward, dir) < 0.0f;
    s.n = s.front ? outward : -outward;
    s.ns = s.n;
    s.material = material;
    return s;
}

}  // namespace rt
