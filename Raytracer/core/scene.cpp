#include "scene.h"

#include <cassert>
#include <random>

#include <glm/geometric.hpp>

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
    soa_ = {};
    sphere_ids_.clear();
    others_.clear();
    for (std::uint32_t i = 0; i < objects_.size(); ++i) {
        if (const auto* s = dynamic_cast<const Sphere*>(objects_[i].get())) {
            spheres_.push_back({s->center, s->radius});
            soa_.x.push_back(s->center.x);
            soa_.y.push_back(s->center.y);
            soa_.z.push_back(s->center.z);
            soa_.r2.push_back(s->radius * s->radius);
            soa_.cc.push_back(glm::dot(s->center, s->center) + s->radius * s->radius);
            sphere_ids_.push_back(i);
        } else {
            others_.push_back(i);
        }
    }
    prepared_ = true;
}

template <class F>
bool Scene::for_each_candidate(const Ray& ray, F&& f) const {
    const std::size_t n = spheres_.size();
    const glm::vec3 o = ray.origin, d = ray.dir;
    const float oo = glm::dot(o, o);
    const float *xs = soa_.x.data(), *ys = soa_.y.data(), *zs = soa_.z.data(), *r2 = soa_.r2.data(), *cc = soa_.cc.data();
    std::size_t i = 0;
    for (; i + 16 <= n; i += 16) {
        // The float test of sphere_candidate(), branch-free over a block.
        float slack[16];  // discriminant plus margin: >= 0 for a candidate
        for (int k = 0; k < 16; ++k) {
            const float fx = o.x - xs[i + k], fy = o.y - ys[i + k], fz = o.z - zs[i + k];
            const float b = fx * d.x + fy * d.y + fz * d.z;
            const float ff = fx * fx + fy * fy + fz * fz;
            slack[k] = r2[i + k] - (ff - b * b) + 1e-5f * (oo + cc[i + k]);
        }
        for (int k = 0; k < 16; ++k)
            if (slack[k] >= 0.0f && f(i + k)) return true;
    }
    for (; i < n; ++i)
        if (sphere_candidate(spheres_[i].center, spheres_[i].radius, ray) && f(i)) return true;
    return false;
}

bool Scene::intersect(const Ray& ray, Hit& hit, RayStats& stats) const {
    assert(prepared_);
    const std::uint32_t before = hit.object;
    RT_COUNT(stats, object_tests, spheres_.size() + others_.size());
    for_each_candidate(ray, [&](std::size_t i) {
        float t;
        if (intersect_sphere_exact(spheres_[i].center, spheres_[i].radius, ray, hit.t, t)) {
            hit.t = t;
            hit.object = sphere_ids_[i];
            hit.prim = 0;
        }
        return false;
    });
    for (std::uint32_t id : others_)
        if (objects_[id]->intersect(ray, hit)) hit.object = id;
    return hit.object != before;
}

bool Scene::occluded(const Ray& ray, float tmax, RayStats& stats) const {
    assert(prepared_);
    // Counted as if tested one by one up to the first blocker.
    std::size_t tested = spheres_.size();
    const bool blocked = for_each_candidate(ray, [&](std::size_t i) {
        float t;
        if (!intersect_sphere_exact(spheres_[i].center, spheres_[i].radius, ray, tmax, t)) return false;
        tested = i + 1;
        return true;
    });
    RT_COUNT(stats, object_tests, tested);
    if (blocked) return true;
    for (std::uint32_t id : others_) {
        RT_COUNT(stats, object_tests, 1);
        if (objects_[id]->occluded(ray, tmax)) return true;
    }
    return false;
}

}  // namespace rt
