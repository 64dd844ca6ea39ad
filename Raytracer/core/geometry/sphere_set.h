#pragma once
// Many spheres of one radius and material as one Object: what a
// [[random_spheres]] generator makes. 12 bytes a sphere (its centre), where
// one Sphere object each took a heap block, a vtable pointer and an owning
// pointer. The scene enters each sphere of a set into its structure on its
// own (so `none` stays brute force over every sphere); hit.prim names the sphere.
#include <vector>

#include <glm/vec3.hpp>

#include "geometry/object.h"
#include "geometry/sphere.h"

namespace rt {

class SphereSet final : public Object {
public:
    explicit SphereSet(float radius) : radius(radius) {}

    // Brute force over the spheres (the scene does not call it: it tests the
    // spheres one by one through its structure); hit.prim = the sphere's index.
    bool intersect(const Ray& ray, Hit& hit) const override;
    Aabb bounds() const override;
    SphereList spheres() const override { return {true, centers.data(), std::uint32_t(centers.size()), radius}; }
    SurfacePoint surface(const Ray& ray, const Hit& hit) const override;
    glm::vec2 uv(const Hit& hit, const SurfacePoint& sp) const override {
        return sphere_uv(centers[hit.prim], radius, sp.p);
    }

    std::vector<glm::vec3> centers;
    float radius;  // > 0, of every sphere
};

}  // namespace rt
