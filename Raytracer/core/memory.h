#pragma once
// What a render will take in memory, and what this process may use, checked
// before anything large is allocated: a scene of 10^8 spheres or a 16384 x
// 16384 image otherwise grows for a minute and ends in std::bad_alloc.
#include <cstdint>
#include <string>

#include "scene.h"

namespace rt {

struct MemoryEstimate {
    std::uint64_t objects = 0;  // objects in the scene once generated
    std::uint64_t triangles = 0;  // of the meshes' files, each counted once however many instances place it
    std::uint64_t scene = 0;    // bytes: objects, structure and build scratch at the build's peak
    std::uint64_t image = 0;    // bytes: accumulation, image and encoded file
    std::uint64_t total() const { return scene + image; }
};

// Peak use of prepare() and one render of scene (options applied, not yet
// prepared; its meshes loaded), measured on Linux x86-64 with GCC: about 100
// bytes a sphere in a BVH, 65 directly tested, 120 a mesh triangle for its
// BVH and packed copy, 32 bytes a pixel headless and 40 with the window.
MemoryEstimate estimate_memory(const Scene& scene, bool window);

struct MemoryLimit {
    std::uint64_t bytes = UINT64_MAX;  // what is left under the tightest limit that applies
    std::string source = "(no limit)"; // which limit: "of physical memory", "under its address-space limit (RLIMIT_AS, ...)", ...
};

// On Linux the least of physical memory, RLIMIT_AS and the cgroup's memory
// limit (v2 memory.max or v1 memory.limit_in_bytes), less what the process
// already uses against each; on Windows the smaller of physical memory and
// the free address space (GlobalMemoryStatusEx).
MemoryLimit memory_limit();

// Throws InputError (naming source, the scene file) when the estimate exceeds
// the limit: how much it needs, what the limit is and what to lower.
void check_memory(const MemoryEstimate& need, const MemoryLimit& limit, const std::string& source);

// Before an OBJ file of these counts is converted: tinyobjloader's arrays
// beside the mesh's own. Throws InputError naming path when they do not fit.
void check_mesh_memory(std::uint64_t vertices, std::uint64_t normals, std::uint64_t texcoords, std::uint64_t triangles,
                       const MemoryLimit& limit, const std::string& path);

// The peak resident memory of this process so far, in bytes (Linux: VmHWM;
// Windows: PeakWorkingSetSize); 0 where unknown. The renderer's own figure:
// a parent's getrusage would report the parent's size for a small child.
std::uint64_t peak_resident_bytes();

// "1.5 GB", "320 MB": for messages.
std::string format_bytes(std::uint64_t bytes);

}  // namespace rt
