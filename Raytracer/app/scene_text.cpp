#include "scene_text.h"

#include <cstdio>

#include "geometry/mesh.h"
#include "geometry/plane.h"
#include "geometry/rect.h"

namespace rt::app {

namespace {

std::string vec(const glm::vec3& v) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "[%.4g, %.4g, %.4g]", double(v.x), double(v.y), double(v.z));
    return buf;
}

std::string box(const Aabb& b) {
    if (b.empty()) return "empty";
    const glm::vec3 size = b.hi - b.lo;
    char buf[80];
    std::snprintf(buf, sizeof buf, " (%.3g x %.3g x %.3g)", double(size.x), double(size.y), double(size.z));
    return vec(b.lo) + " to " + vec(b.hi) + buf;
}

}  // namespace

std::string mesh_bounds_text(const Scene::MeshPlacement& p) {
    return p.mesh->path + ": " + std::to_string(p.mesh->triangle_count()) + " triangles, its own bounds " +
           box(p.mesh->bounds()) + "; " + std::to_string(p.instances) +
           (p.instances == 1 ? " instance" : " instances") + ", in the world " + box(p.world);
}

std::vector<std::string> lights_facing_nothing(const Scene& scene) {
    std::vector<std::string> out;
    for (const AreaLight& light : scene.area_lights) {
        if (!light.rect() || light.two_sided) continue;
        const Rect& r = *light.rect();
        const glm::vec3 n = r.normal;
        // The light's own height along its normal, and how far a box reaches in front of it.
        const double own = double(glm::dot(n, r.corner));
        const double slack = 1e-4 * (double(glm::length(r.edge1)) + double(glm::length(r.edge2)));
        // Whether the box [lo, hi] reaches in front: its farthest corner along n.
        auto in_front = [&](const glm::vec3& lo, const glm::vec3& hi) {
            const glm::vec3 far(n.x > 0 ? hi.x : lo.x, n.y > 0 ? hi.y : lo.y, n.z > 0 ? hi.z : lo.z);
            return double(glm::dot(n, far)) > own + slack;
        };
        bool reached = false;
        for (std::size_t i = 0; i < scene.objects().size() && !reached; ++i) {
            if (i == light.object) continue;
            const Object& o = *scene.objects()[i];
            if (const auto* plane = dynamic_cast<const Plane*>(&o)) {
                // Wholly behind only when parallel to the light and below its plane.
                const float along = glm::dot(plane->normal, n);
                reached = std::abs(along) < 0.999999f || double(glm::dot(n, plane->point)) > own - slack;
                continue;
            }
            const Aabb b = o.bounds();
            if (b.empty()) continue;
            if (!b.bounded()) {
                reached = true;
                continue;
            }
            reached = in_front(b.lo, b.hi);
        }
        // Random spheres are made by prepare(): their region stands for them.
        for (const RandomSpheres& g : scene.random_spheres) {
            if (reached || g.count == 0) continue;
            reached = in_front(g.lo - glm::vec3(g.radius), g.hi + glm::vec3(g.radius));
        }
        if (!reached)
            out.push_back("the rectangular light at corner " + vec(r.corner) +
                          " faces away from every object (edge1 x edge2 points to " + vec(n) +
                          "), so it lights nothing: swap its edge1 and edge2, or add two_sided = true");
    }
    return out;
}

}  // namespace rt::app
