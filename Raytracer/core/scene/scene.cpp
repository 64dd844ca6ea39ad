#include "scene/scene.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "base/check.h"
#include "geometry/sphere_set.h"

namespace rt {

std::vector<const TriangleMesh*> Scene::meshes() const {
    std::vector<const TriangleMesh*> out;
    for (const auto& o : objects_)
        if (const TriangleMesh* m = o->placed_mesh())
            if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
    return out;
}

std::vector<Scene::MeshPlacement> Scene::mesh_placements() const {
    std::vector<MeshPlacement> out;
    for (const auto& o : objects_)
        if (const TriangleMesh* m = o->placed_mesh()) {
            auto it = std::find_if(out.begin(), out.end(), [&](const MeshPlacement& p) { return p.mesh == m; });
            if (it == out.end()) it = out.insert(out.end(), {m, 0, Aabb{}});
            ++it->instances;
            it->world.expand(o->bounds());
        }
    return out;
}

std::size_t Scene::mesh_instances() const {
    std::size_t n = 0;
    for (const auto& o : objects_) n += o->placed_mesh() != nullptr;
    return n;
}

void Scene::add(std::unique_ptr<Object> object) {
    RT_CHECK(!expanded_ && "add() after the generators expanded: generated spheres must stay last");
    objects_.push_back(std::move(object));
    prepared_ = false;
}

glm::vec3 Scene::textured_emission(const AreaLight& l, const glm::vec3& p) const {
    const glm::vec2 uv = l.rect() ? l.rect()->uv_at(p) : sphere_uv(l.sphere()->center, l.sphere()->radius, p);
    return l.radiance * textures[std::size_t(l.texture)].eval(uv);
}

void Scene::add_light(const Rect& shape, const glm::vec3& radiance, bool two_sided) {
    auto object = std::make_unique<Rect>(shape);
    AreaLight l;
    l.two_sided = two_sided;
    l.shape = static_cast<const Rect*>(object.get());
    add_emitter(std::move(object), l, radiance);
}

void Scene::add_light(const Sphere& shape, const glm::vec3& radiance) {
    auto object = std::make_unique<Sphere>(shape);
    AreaLight l;
    l.shape = static_cast<const Sphere*>(object.get());
    add_emitter(std::move(object), l, radiance);
}

void Scene::add_emitter(std::unique_ptr<Object> object, AreaLight light, const glm::vec3& radiance) {
    light.radiance = radiance;
    light.object = std::uint32_t(objects_.size());
    object->light = std::uint32_t(area_lights.size());
    area_lights.push_back(light);
    add(std::move(object));
}

void Scene::expand_generators(const ProgressFn& progress) {
    if (expanded_) return;
    std::vector<std::unique_ptr<Object>>
        made;  // appended once all are made: a cancelled expansion leaves no part behind
    std::size_t generated = 0;
    std::uint64_t total = 0;
    for (const RandomSpheres& g : random_spheres) total += std::uint64_t(g.count);
    for (const RandomSpheres& g : random_spheres) {
        auto set = std::make_unique<SphereSet>(g.radius);
        set->material = g.material;
        set->centers.reserve(std::size_t(g.count));  // grown once, not doubled: peak memory stays near the estimate
        std::mt19937 rng(g.seed);
        auto unit = [&rng] { return float(rng() >> 8) * 0x1p-24f; };  // [0, 1), same on every platform
        for (int i = 0; i < g.count; ++i) {
            // Three draws per centre, z first, then y, then x: one statement
            // each, as the order of a constructor's arguments is unspecified
            // (GCC evaluated them right to left, Clang left to right, so the
            // two made other spheres; this is GCC's order, which the shipped
            // images were made with).
            const float uz = unit();
            const float uy = unit();
            const float ux = unit();
            const glm::vec3 u(ux, uy, uz);
            // In double only where hi - lo overflows a float (regions spanning
            // more than 3.4e38): the float formula fixes every shipped scene's spheres.
            const glm::vec3 span = g.hi - g.lo;
            const glm::vec3 c =
                std::isfinite(span.x) && std::isfinite(span.y) && std::isfinite(span.z)
                    ? g.lo + u * span
                    : glm::vec3(glm::dvec3(g.lo) + glm::dvec3(u) * (glm::dvec3(g.hi) - glm::dvec3(g.lo)));
            set->centers.push_back(c);
            if (++generated % (1 << 16) == 0 && progress)
                progress("generating spheres", double(generated) / double(total));
        }
        made.push_back(std::move(set));
    }
    for (auto& o : made) objects_.push_back(std::move(o));
    generated_ = generated;
    expanded_ = true;
}

void Scene::prepare(const StructureSettings& params, const ProgressFn& progress) {
    prepared_ = false;
    expand_generators(progress);
    aggregate_ = Aggregate(objects_, params, progress);
    prepared_ = true;
}

}  // namespace rt
