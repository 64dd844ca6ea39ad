#pragma once
// The scene's intersection structure (pbrt-v4's BVHAggregate, Mitsuba 3's
// accelerator): built from the scene's objects and StructureSettings, it
// answers closest-hit and any-hit queries. Spheres are packed into it, so
// its brute-force loop and leaves call no virtual function for them; what
// it packs it learns through Object::spheres(). The scene owns one and
// rebuilds only it when the structure changes (Scene::prepare).
#include <cstdint>
#include <memory>
#include <vector>

#include "base/progress.h"
#include "base/stats.h"
#include "bvh/bvh.h"
#include "bvh/wide.h"
#include "geometry/hit.h"
#include "geometry/object.h"
#include "math/ray.h"
#include "math/rays.h"
#include "math/simd.h"
#include "scene/settings.h"

namespace rt {

class Aggregate {
public:
    Aggregate() = default;  // empty: finds nothing
    // Prepares every object (a mesh's own BVH, with params.bvh), then
    // builds the structure params name over them. objects must outlive the
    // aggregate and keep their addresses. progress hears of long builds
    // (see progress.h) and may throw to stop it.
    Aggregate(const std::vector<std::unique_ptr<Object>>& objects, const StructureSettings& params,
              const ProgressFn& progress = {});

    // Closest hit with distance in (0, hit.t): fills hit and returns true.
    // Equal distances go to the lower object index, so every structure and
    // traversal order picks the same object.
    bool intersect(const Ray& ray, Hit& hit, RayStats& stats) const;
    // Anything at a distance in (0, tmax)?
    bool occluded(const Ray& ray, float tmax, RayStats& stats) const;
    // Both for up to packet_width rays at once (a packet, math/simd.h; see
    // Bvh::traverse_packet): lane k is
    // rays[k], traced when bit k of active is set; lanes not set are left
    // alone. Returns the lanes that hit (were occluded). Lane by lane, bit for
    // bit, the answers of intersect() and occluded().
    unsigned intersect_packet(const Ray* rays, Hit* hits, unsigned active, RayStats& stats) const;
    unsigned occluded_packet(const Ray* rays, const float* tmax, unsigned active, RayStats& stats) const;

    // What the build made. The entries: every sphere of a set counted on its own.
    std::size_t primitive_count() const { return tree_.size() + direct_.size() + plane_count_ + others_.size(); }
    const Bvh& bvh() const { return bvh_; }
    std::size_t direct_count() const {  // objects tested outside the tree
        return direct_.size() + plane_count_ + others_.size();
    }
    double build_ms() const { return build_ms_; }
    std::size_t structure_bytes() const;  // nodes, leaf entries and packed objects

private:
    // Spheres packed for direct tests: no virtual call, and the float
    // rejection test of sphere.h on arrays the compiler vectorises.
    struct PackedSphere {
        glm::vec3 center;
        float radius;          // < 0: not a sphere; test objects_[object] through Object
        std::uint32_t object;  // index into objects_
        std::uint32_t prim;    // the sphere's index in a SphereSet, else 0
    };
    // Planes, tested directly packet_width at a time with no virtual call
    // (geometry/plane.h's plane_distance, as Plane::intersect does: the
    // same hits, bit for bit). A last block's spare lanes repeat its last
    // plane, which finds what that plane finds.
    struct PlaneBlock {
        float point[3][packet_width], normal[3][packet_width];  // by component, then lane
        std::uint32_t object[packet_width];                     // index into objects_
        int count;                                              // the planes in it, the rest repeats
    };
    struct SphereArrays {
        std::vector<float> x, y, z, r2, cc;  // centre, radius^2, |centre|^2 + radius^2
    };
    // Calls f(i) for each direct sphere i that may be hit before bound (read
    // anew for each sphere: f may lower it), in index order, until f returns true.
    template <class F>
    bool for_each_candidate(const Ray& ray, const float& bound, F&& f) const;
    // The parts of a query: the objects tested directly, and one leaf entry
    // of the tree (tree_[i]).
    void intersect_direct(const Ray& ray, Hit& hit, RayStats& stats) const;
    bool occluded_direct(const Ray& ray, float tmax, RayStats& stats) const;
    // The same for a packet (packet: the rays by component, math/rays.h).
    void intersect_direct_packet(const Ray* rays, const Rays<packet_width>& packet, Hit* hits, unsigned active,
                                 RayStats& stats) const;
    unsigned occluded_direct_packet(const Ray* rays, const Rays<packet_width>& packet, const float* tmax,
                                    unsigned active, RayStats& stats) const;
    // The objects tested directly that are not spheres (planes, then the rest).
    void intersect_others(const Ray& ray, Hit& hit) const;
    bool occluded_others(const Ray& ray, float tmax, RayStats& stats) const;
    void intersect_leaf(std::uint32_t i, const Ray& ray, float tmax, Hit& hit) const;
    bool occluded_leaf(std::uint32_t i, const Ray& ray, float tmax) const;

    const std::unique_ptr<Object>* objects_ = nullptr;  // the scene's, by index
    std::vector<PackedSphere> direct_;                  // spheres tested directly, by every ray
    SphereArrays soa_;                                  // the same, as arrays
    std::vector<PlaneBlock> planes_;                    // planes (all tested directly)
    std::size_t plane_count_ = 0;
    std::vector<std::uint32_t> others_;  // other objects tested directly, through Object
    // Single rays traverse bvh_ collapsed to 8 children where the copy has
    // 8 lanes; at 4 the wide tree measured slower than the binary one
    // (docs/benchmarks.md, "Eight wide"). Packets traverse bvh_.
    static constexpr bool wide_single_rays = packet_width >= 8;
    Bvh bvh_;                         // over tree_
    WideBvh<packet_width> wide_;      // bvh_ collapsed (empty unless wide_single_rays)
    std::vector<PackedSphere> tree_;  // the tree's objects in leaf order
    double build_ms_ = 0.0;
};

}  // namespace rt
