#pragma once
// A scene is a camera, materials, objects and lights: what to render (how to
// render it, the settings, is a value of its own: SceneSettings). After
// prepare() it answers closest-hit and any-hit queries through its aggregate
// (scene/aggregate.h), the structure that prepare()'s StructureSettings name.
// Rendering reads it and never writes it.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "base/progress.h"
#include "base/stats.h"
#include "geometry/hit.h"
#include "geometry/mesh.h"
#include "geometry/object.h"
#include "geometry/rect.h"
#include "geometry/sphere.h"
#include "scene/aggregate.h"
#include "scene/camera.h"
#include "scene/environment.h"
#include "scene/light.h"
#include "scene/material.h"
#include "scene/settings.h"
#include "scene/texture.h"

namespace rt {

// Generator of N spheres with centres uniform in [lo, hi) from std::mt19937
// (its sequence is fixed by the C++ standard; the float conversion and the
// order of the draws, z, y, x per centre, are ours, so every platform and
// compiler gets the same spheres).
// The most random spheres a scene may generate, over all its generators.
inline constexpr int max_random_spheres = 100'000'000;

struct RandomSpheres {
    int count = 0;                 // number of spheres, >= 0
    std::uint32_t seed = 0;        // mt19937 seed
    glm::vec3 lo{0.0f}, hi{1.0f};  // region of the centres, lo < hi
    float radius = 1.0f;           // radius of every sphere, > 0
    std::uint32_t material = 0;    // index into Scene::materials
};

class Scene {
public:
    CameraSettings camera;
    glm::vec3 background{0.0f};                      // radiance of rays that leave the scene, without environment
    std::shared_ptr<const Environment> environment;  // when set: the radiance of rays that leave, and a light
    std::vector<Material> materials;
    std::vector<Texture> textures;  // Material::texture's
    std::vector<PointLight> point_lights;
    std::vector<AreaLight> area_lights;         // their surfaces are objects (add_light)
    std::vector<RandomSpheres> random_spheres;  // expanded once, by the first prepare() (or expand_generators())
    std::string name = "scene";                 // file stem, for default output names

    void add(std::unique_ptr<Object> object);
    // An area light over a copy of shape, which becomes one of the objects.
    // radiance: per channel, >= 0; two_sided: a Rect emits from both sides.
    void add_light(const Rect& shape, const glm::vec3& radiance, bool two_sided = false);
    void add_light(const Sphere& shape, const glm::vec3& radiance);

    // Expands the generators into objects, once: later calls keep the
    // spheres they made (the window's B key changes the structure, not the
    // scene). progress hears of it for large counts.
    void expand_generators(const ProgressFn& progress = {});
    // Expands the generators (once), then builds the aggregate that params
    // name. Call after the last edit and before the first ray; calling it
    // again rebuilds the aggregate only. progress hears of long builds (see
    // progress.h); when it throws, the scene stays unprepared.
    void prepare(const StructureSettings& params, const ProgressFn& progress = {});

    // The aggregate's queries (scene/aggregate.h), after prepare().
    bool intersect(const Ray& ray, Hit& hit, RayStats& stats) const { return aggregate_.intersect(ray, hit, stats); }
    bool occluded(const Ray& ray, float tmax, RayStats& stats) const { return aggregate_.occluded(ray, tmax, stats); }
    unsigned intersect_packet(const Ray* rays, Hit* hits, unsigned active, RayStats& stats) const {
        return aggregate_.intersect_packet(rays, hits, active, stats);
    }
    unsigned occluded_packet(const Ray* rays, const float* tmax, unsigned active, RayStats& stats) const {
        return aggregate_.occluded_packet(rays, tmax, active, stats);
    }
    // What the last prepare() built: its counts, its BVH, the ray log.
    const Aggregate& aggregate() const { return aggregate_; }

    SurfacePoint surface(const Ray& ray, const Hit& hit) const { return objects_[hit.object]->surface(ray, hit); }
    // The radiance of a ray that leaves the scene along unit dir.
    glm::vec3 sky(const glm::vec3& dir) const { return environment ? environment->radiance(dir) : background; }
    // Material m's albedo or tint at a hit (sp: its surface point): its
    // texture at the hit's (u, v), or its colour.
    glm::vec3 color(const Material& m, const Hit& hit, const SurfacePoint& sp) const {
        if (m.texture < 0) return m.color;
        return textures[std::size_t(m.texture)].eval(objects_[hit.object]->uv(hit, sp));
    }
    // Area light l's radiance at p on its surface: l.radiance, times its
    // texture at p's (u, v) (Rect::uv_at, sphere_uv) when it has one.
    glm::vec3 emitted(const AreaLight& l, const glm::vec3& p) const {
        return l.texture < 0 ? l.radiance : textured_emission(l, p);
    }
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

private:
    glm::vec3 textured_emission(const AreaLight& l, const glm::vec3& p) const;
    // Adds the surface of an area light and the light (its type and shape
    // pointer set) that names it, each pointing at the other.
    void add_emitter(std::unique_ptr<Object> object, AreaLight light, const glm::vec3& radiance);

    std::vector<std::unique_ptr<Object>> objects_;
    std::size_t generated_ = 0;  // spheres the generators made
    bool expanded_ = false;      // the generators have been expanded
    bool prepared_ = false;
    Aggregate aggregate_;  // over objects_, as the last prepare() asked
};

}  // namespace rt
