#pragma once
// A scene is a camera, render settings, materials, objects and lights. After
// prepare() it answers closest-hit and any-hit queries through the structure
// that prepare()'s StructureParams name. Rendering reads it and never writes it.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "scene/camera.h"
#include "geometry/hit.h"
#include "scene/light.h"
#include "geometry/mesh.h"
#include "scene/material.h"
#include "geometry/object.h"
#include "base/progress.h"
#include "geometry/rect.h"
#include "scene/settings.h"
#include "geometry/sphere.h"
#include "base/stats.h"

namespace rt {

// Generator of N spheres with centres uniform in [lo, hi) from std::mt19937
// (its sequence is fixed by the C++ standard; the float conversion is ours, so
// every platform gets the same spheres).
// The most random spheres a scene may generate, over all its generators.
inline constexpr int max_random_spheres = 100'000'000;

struct RandomSpheres {
    int count = 0;                 // number of spheres, >= 0
    std::uint32_t seed = 0;        // mt19937 seed
    glm::vec3 lo{0.0f}, hi{1.0f};  // region of the centres, lo < hi
    float radius = 1.0f;           // radius of every sphere, > 0
    std::uint32_t material = 0;    // index into Scene::materials
};

// A query as the renderer made it, for replaying the same rays elsewhere
// (bench/peer.cpp traces them through Embree).
struct LoggedRay {
    Ray ray;
    float tmax;   // search bound
    bool shadow;  // any-hit (occluded) rather than closest-hit
};

class Scene {
public:
    CameraSettings camera;
    RenderSettings render;                      // as the file's [render] says; pass it (or a changed copy) to prepare() and render()
    glm::vec3 background{0.0f};                 // radiance of rays that leave the scene
    std::vector<Material> materials;
    std::vector<PointLight> lights;
    std::vector<AreaLight> area_lights;         // their surfaces are objects (add_light)
    std::vector<RandomSpheres> random_spheres;  // expanded by prepare()
    std::string name = "scene";                 // file stem, for default output names

    void add(std::unique_ptr<Object> object);
    // An area light over a copy of shape, which becomes one of the objects.
    // radiance: per channel, >= 0; two_sided: a Rect emits from both sides.
    void add_light(const Rect& shape, const glm::vec3& radiance, bool two_sided = false);
    void add_light(const Sphere& shape, const glm::vec3& radiance);

    // Expands the generators and builds the structure that params name. Call
    // after the last edit and before the first ray; calling it again rebuilds
    // from scratch. progress hears of long builds (see progress.h); when it
    // throws, the scene stays unprepared.
    void prepare(const StructureParams& params, const ProgressFn& progress = {});

    // Closest hit with distance in (0, hit.t): fills hit and returns true.
    // Equal distances go to the lower object index, so every structure and
    // traversal order picks the same object.
    bool intersect(const Ray& ray, Hit& hit, RayStats& stats) const;
    // Anything at a distance in (0, tmax)?
    bool occluded(const Ray& ray, float tmax, RayStats& stats) const;
    // Both for four rays at once (a packet; see Bvh::traverse4): lane k is
    // rays[k], traced when bit k of active is set; lanes not set are left
    // alone. Returns the lanes that hit (were occluded). Lane by lane, bit for
    // bit, the answers of intersect() and occluded().
    unsigned intersect4(const Ray* rays, Hit* hits, unsigned active, RayStats& stats) const;
    unsigned occluded4(const Ray* rays, const float* tmax, unsigned active, RayStats& stats) const;

    SurfacePoint surface(const Ray& ray, const Hit& hit) const { return objects_[hit.object]->surface(ray, hit); }
    const std::vector<std::unique_ptr<Object>>& objects() const { return objects_; }
    // The distinct triangle meshes the scene's instances share, in first-use order.
    std::vector<const TriangleMesh*> meshes() const;
    std::size_t mesh_instances() const;  // objects that are placed meshes
    // Per distinct mesh (meshes()' order): its instances and the union of their world-space bounds.
    struct MeshPlacement {
        const TriangleMesh* mesh;
        std::size_t instances;
        Aabb world;
    };
    std::vector<MeshPlacement> mesh_placements() const;
    std::size_t generated_count() const { return generated_; }  // spheres in the generators' SphereSets
    // What the structures hold: every sphere of a set counted on its own (after prepare()).
    std::size_t primitive_count() const { return tree_.size() + direct_.size() + others_.size(); }

    // Appends every later query to log (nullptr stops). Not thread-safe:
    // record with render.threads = 1.
    void log_rays(std::vector<LoggedRay>* log) const { log_ = log; }

    // What prepare() built.
    const Bvh& bvh() const { return bvh_; }
    std::size_t direct_count() const { return direct_.size() + others_.size(); }  // objects tested outside the tree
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
    struct SphereArrays {
        std::vector<float> x, y, z, r2, cc;  // centre, radius^2, |centre|^2 + radius^2
    };
    // Adds the surface of an area light and the light (its type and shape
    // pointer set) that names it, each pointing at the other.
    void add_emitter(std::unique_ptr<Object> object, AreaLight light, const glm::vec3& radiance);
    // Calls f(i) for each direct sphere i that may be hit before bound (read
    // anew for each sphere: f may lower it), in index order, until f returns true.
    template <class F>
    bool for_each_candidate(const Ray& ray, const float& bound, F&& f) const;
    // The parts of a query: the objects tested directly, and one leaf entry
    // of the tree (tree_[i]).
    void intersect_direct(const Ray& ray, Hit& hit, RayStats& stats) const;
    bool occluded_direct(const Ray& ray, float tmax, RayStats& stats) const;
    // The same for four rays (rays4: them by component, see Rays4).
    void intersect_direct4(const Ray* rays, const Rays4& rays4, Hit* hits, unsigned active, RayStats& stats) const;
    unsigned occluded_direct4(const Ray* rays, const Rays4& rays4, const float* tmax, unsigned active, RayStats& stats) const;
    // The objects tested directly that are not spheres (planes).
    void intersect_others(const Ray& ray, Hit& hit) const;
    bool occluded_others(const Ray& ray, float tmax, RayStats& stats) const;
    void intersect_leaf(std::uint32_t i, const Ray& ray, float tmax, Hit& hit) const;
    bool occluded_leaf(std::uint32_t i, const Ray& ray, float tmax) const;

    std::vector<std::unique_ptr<Object>> objects_;
    std::size_t explicit_count_ = 0;    // objects added by add(); generated ones follow
    std::size_t generated_ = 0;
    std::vector<PackedSphere> direct_;  // spheres tested directly, by every ray
    SphereArrays soa_;                  // the same, as arrays
    std::vector<std::uint32_t> others_; // non-sphere objects tested directly (planes, ...)
    Bvh bvh_;                           // over tree_
    std::vector<PackedSphere> tree_;    // the tree's objects in leaf order
    double build_ms_ = 0.0;
    bool prepared_ = false;
    mutable std::vector<LoggedRay>* log_ = nullptr;
};

}  // namespace rt
