#include "scene.h"

#include <cassert>
#include <random>

#include "sphere.h"

namespace rt {

void Scene::add(std::unique_ptr<Object> object) {
    assert(generated_ == 0 && "add() after prepare(): generated spheres must stay last");
    objects_.push_back(std::move(object));
    explicit_count_ = objects_.size();
    prepared_ = false;
}

void Scene::prepare() {
    objects_.resize(explicit_count_);
    generated_ = 0;
    for (const RandomSpheres& g : random_spheres) {
        std::mt19937 rng(g.seed);
        auto unit = [&rng] { return float(rng() >> 8) * 0x1p-24f; };  // [0, 1), same on every platform
        for (int i = 0; i < g.count; ++i) {
            const glm::vec3 u(unit(), unit(), unit());
            auto s = std::make_unique<Sphere>(g.lo + u * (g.hi - g.lo), g.radius);
            s->material = g.material;
            objects_.push_back(std::move(s));
            ++generated_;
        }
    }
    spheres_.clear();
    sphere_ids_.clear();
    others_.clear();
    for (std::uint32_t i = 0; i < objects_.size(); ++i) {
        if (const auto* s = dynamic_cast<const Sphere*>(objects_[i].get())) {
            spheres_.push_back({s->center, s->radius});
            sphere_ids_.push_back(i);
        } else {
            others_.push_back(i);
        }
    }
    prepared_ = true;
}

bool Scene::intersect(const Ray& ray, Hit& hit, RayStats& stats) const {
    assert(prepared_);
    const std::uint32_t before = hit.object;
    RT_COUNT(stats, object_tests, spheres_.size() + others_.size());
    for (std::size_t i = 0; i < spheres_.size(); ++i) {
        float t;
        if (intersect_sphere(spheres_[i].center, spheres_[i].radius, ray, hit.t, t)) {
            hit.t = t;
            hit.object = sphere_ids_[i];
            hit.prim = 0;
        }
    }
    for (std::uint32_t id : others_) {
        if (objects_[id]->intersect(ray, hit)) hit.object = id;
    }
    return hit.object != before;
}

bool Scene::occluded(const Ray& ray, float tmax, RayStats& stats) const {
    assert(prepared_);
    for (std::size_t i = 0; i < spheres_.size(); ++i) {
        float t;
        if (intersect_sphere(spheres_[i].center, spheres_[i].radius, ray, tmax, t)) {
            RT_COUNT(stats, object_tests, i + 1);
            return true;
        }
    }
    RT_COUNT(stats, object_tests, spheres_.size());
    for (std::uint32_t id : others_) {
        RT_COUNT(stats, object_tests, 1);
        if (objects_[id]->occluded(ray, tmax)) return true;
    }
    return false;
}

}  // namespace rt
