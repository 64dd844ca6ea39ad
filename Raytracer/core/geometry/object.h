#pragma once
// Every scene object stands behind Object. The renderer calls it per object
// test, never per structure node; the aggregate packs spheres so that its
// brute-force loop calls no virtual function at all (scene/aggregate.h).
#include <cstdint>

#include <glm/vec2.hpp>

#include "base/progress.h"
#include "bvh/config.h"
#include "geometry/hit.h"
#include "math/aabb.h"
#include "math/ray.h"

namespace rt {

struct TriangleMesh;

// Spheres an object is made of, for the aggregate to pack (no virtual call
// per sphere test): count centres (maybe none), one radius.
struct SphereList {
    bool spheres = false;  // the object is these spheres (false: it is something else)
    const glm::vec3* centers = nullptr;
    std::uint32_t count = 0;
    float radius = 0.0f;
};

class Object {
public:
    virtual ~Object() = default;

    // Closest intersection with distance in (0, hit.t). On success overwrites
    // hit.t, hit.prim, hit.u, hit.v (not hit.object: the caller owns the index)
    // and returns true; otherwise leaves hit untouched.
    virtual bool intersect(const Ray& ray, Hit& hit) const = 0;

    // True when anything lies at a distance in (0, tmax). May stop at the first.
    virtual bool occluded(const Ray& ray, float tmax) const {
        Hit h;
        h.t = tmax;
        return intersect(ray, h);
    }

    // World-space bounds; infinite for unbounded objects.
    virtual Aabb bounds() const = 0;

    // Surface data for a hit this object reported.
    virtual SurfacePoint surface(const Ray& ray, const Hit& hit) const = 0;

    // The surface's texture coordinates at a hit this object reported, sp its
    // surface(): analytic on spheres and planes, the file's vt on a mesh;
    // by default the primitive's (hit.u, hit.v). Asked only of textured
    // materials, so the hot loop never pays for it.
    virtual glm::vec2 uv(const Hit& hit, const SurfacePoint& /*sp*/) const { return {hit.u, hit.v}; }

    // Builds what the object's own queries need (a mesh's BVH, with the
    // scene's builder settings); Scene::prepare() calls it before bounds().
    // progress hears of a long build and may throw to stop it (progress.h).
    virtual void prepare(const BvhSettings&, const ProgressFn& = {}) {}

    // The spheres this object is, when it is only spheres (a Sphere, a
    // SphereSet, of any count): the aggregate then tests them itself.
    virtual SphereList spheres() const { return {}; }
    // The mesh this object places, if it is a mesh instance.
    virtual const TriangleMesh* placed_mesh() const { return nullptr; }

    std::uint32_t material = 0;      // index into Scene::materials
    std::uint32_t light = no_light;  // index into Scene::area_lights when this surface emits
    static constexpr std::uint32_t no_light = UINT32_MAX;
};

}  // namespace rt
