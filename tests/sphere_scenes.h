#pragma once
// Sphere scenes that break naive builders and traversals, and random rays
// through them: shared by the BVH's tests and the aggregate's.
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

#include "geometry/plane.h"
#include "geometry/sphere.h"
#include "scene/scene.h"

namespace rt::test {

struct Sph {
    glm::vec3 c;
    float r;
};

inline Scene make_scene(const std::vector<Sph>& spheres, Structure mode, BvhBuilder builder, int leaf,
                        bool with_plane = false) {
    Scene s;
    s.materials.push_back({});
    for (const Sph& p : spheres) s.add(std::make_unique<Sphere>(p.c, p.r));
    if (with_plane) s.add(std::make_unique<Plane>(glm::vec3(0, -50, 0), glm::vec3(0.1f, 1, 0)));
    StructureSettings sp;
    sp.structure = mode;
    sp.bvh.builder = builder;
    sp.bvh.max_leaf = leaf;
    s.prepare(sp);
    return s;
}

// Scenes that break naive builders and traversals.
inline std::vector<std::vector<Sph>> test_scenes() {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<std::vector<Sph>> scenes;
    scenes.push_back({});                                    // no objects
    scenes.push_back({{{0, 0, 0}, 1}});                      // one object
    scenes.push_back(std::vector<Sph>(40, {{1, 2, 3}, 2}));  // all centroids equal (and ties everywhere)
    std::vector<Sph> random, mixed, line, nested;
    for (int i = 0; i < 300; ++i)
        random.push_back({{u(rng) * 40, u(rng) * 40, u(rng) * 40}, 0.5f + 2 * std::abs(u(rng))});
    for (int i = 0; i < 200; ++i)
        mixed.push_back({{u(rng) * 30, u(rng) * 30, u(rng) * 30}, i % 50 == 0 ? 1e5f : 1e-3f + std::abs(u(rng))});
    mixed.push_back({{0, -101000, 0}, 1e5f});
    for (int i = 0; i < 100; ++i) line.push_back({{float(i) * 3, 0, 0}, 1});  // on a line, axis-parallel rays meet them
    for (int i = 0; i < 60; ++i) nested.push_back({{0, 0, 0}, float(i + 1)});  // concentric: rays start inside many
    scenes.push_back(random);
    scenes.push_back(mixed);
    scenes.push_back(line);
    scenes.push_back(nested);
    return scenes;
}

inline std::vector<Ray> random_rays(int n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<Ray> rays;
    for (int i = 0; i < n; ++i) {
        glm::vec3 o(u(rng) * 60, u(rng) * 60, u(rng) * 60);
        glm::vec3 d(u(rng), u(rng), u(rng));
        if (i % 5 == 0) {  // axis-parallel, some along sphere rows and box faces
            d = glm::vec3(0);
            d[i % 3] = u(rng) < 0 ? -1.0f : 1.0f;
            if (i % 10 == 0) o = glm::vec3(std::round(o.x), i % 20 == 0 ? 1.0f : 0.0f, 0.0f);
        }
        if (glm::length(d) < 1e-3f) d = {0, 0, 1};
        rays.push_back({o, glm::normalize(d)});
    }
    return rays;
}

}  // namespace rt::test
