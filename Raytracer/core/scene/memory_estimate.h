#pragma once
// What a render will take in memory, checked against what this process may
// use before anything large is allocated: a scene of 10^8 spheres or a 16384
// x 16384 image otherwise grows for a minute and ends in std::bad_alloc.
#include <cstdint>
#include <string>

#include "base/memory.h"
#include "scene/scene.h"
#include "scene/settings.h"

namespace rt {

struct MemoryEstimate {
    std::uint64_t objects = 0;    // objects in the scene once generated
    std::uint64_t triangles = 0;  // of the meshes' files, each counted once however many instances place it
    std::uint64_t scene = 0;      // bytes: objects, structure and build scratch at the build's peak
    std::uint64_t image = 0;      // bytes: accumulation, image and encoded file
    std::uint64_t total() const { return scene + image; }
};

// Peak use of prepare() and one render of scene by settings (options applied, not yet
// prepared; its meshes loaded), measured on Linux x86-64 with GCC: about 100
// bytes a sphere in a BVH, 65 directly tested, 120 a mesh triangle for its
// BVH and packed copy, 32 bytes a pixel headless and 40 with the window.
MemoryEstimate estimate_memory(const Scene& scene, const SceneSettings& settings, bool window);

// Throws InputError (naming source, the scene file) when the estimate exceeds
// the limit: how much it needs, what the limit is and what to lower.
void check_memory(const MemoryEstimate& need, const MemoryLimit& limit, const std::string& source);

// Before an OBJ file of these counts is converted: tinyobjloader's arrays
// beside the mesh's own. Throws InputError naming path when they do not fit.
void check_mesh_memory(std::uint64_t vertices, std::uint64_t normals, std::uint64_t texcoords, std::uint64_t triangles,
                       const MemoryLimit& limit, const std::string& path);

}  // namespace rt
