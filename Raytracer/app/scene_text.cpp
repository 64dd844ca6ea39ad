#include "scene_text.h"

#include <cstdio>

#include "mesh.h"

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
    return p.mesh->path + ": " + std::to_string(p.mesh->triangle_count()) + " triangles, its own bounds " + box(p.mesh->bounds()) +
           "; " + std::to_string(p.instances) + (p.instances == 1 ? " instance" : " instances") + ", in the world " + box(p.world);
}

}  // namespace rt::app
