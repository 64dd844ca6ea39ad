#include "scene/memory_estimate.h"

#include "base/error.h"

namespace rt {

namespace {

constexpr std::uint64_t fixed_bytes = 64ull << 20;  // program, libraries, threads' stacks, font, window
// Peak bytes per sphere, measured with /usr/bin/time -f %M on the original
// scene at 1 and 4 million spheres (the difference over 3 million): 101 with
// a BVH (12 the sphere set's centre, 24 its entry, the builder's box,
// centroid and index and, at its end, the index in leaf order, the nodes),
// 63 tested directly. Rounded up.
constexpr std::uint64_t bytes_per_tree_object = 104;
constexpr std::uint64_t bytes_per_direct_object = 68;
// A mesh triangle's share of its BVH build at its peak: the builder's box,
// centroid and index, the nodes, the leaf-order index and the packed
// triangle (40). Measured with --stats' peak_rss_kb on a 2,000,000-triangle
// grid: 361 MB in all, load included; the loaded mesh itself (positions,
// indices) is resident already when the estimate is made.
constexpr std::uint64_t bytes_per_triangle = 120;

}  // namespace

MemoryEstimate estimate_memory(const Scene& scene, const SceneSettings& settings, bool window) {
    MemoryEstimate e;
    e.objects = scene.objects().size();
    for (const RandomSpheres& g : scene.random_spheres) e.objects += std::uint64_t(g.count);
    const bool tree = settings.structure != Structure::None;
    for (const TriangleMesh* m : scene.meshes()) e.triangles += m->triangle_count();
    e.scene = fixed_bytes + e.objects * (tree ? bytes_per_tree_object : bytes_per_direct_object) +
              e.triangles * bytes_per_triangle;
    e.image = std::uint64_t(settings.width) * std::uint64_t(settings.height) * (window ? 40 : 32);
    return e;
}

void check_memory(const MemoryEstimate& need, const MemoryLimit& limit, const std::string& source) {
    if (need.total() <= limit.bytes) return;
    throw InputError(
        {source}, "this render needs about " + format_bytes(need.total()) + " (" + std::to_string(need.objects) +
                      " objects: " + format_bytes(need.scene) + "; image: " + format_bytes(need.image) +
                      "), more than this process has left: " + format_bytes(limit.bytes) + " " + limit.source +
                      ". Lower --spheres (about " + std::to_string(bytes_per_tree_object) + " bytes a sphere)" +
                      (need.triangles > 0 ? ", the meshes' triangles (" + std::to_string(need.triangles) + ", about " +
                                                std::to_string(bytes_per_triangle) + " bytes each)"
                                          : std::string()) +
                      " or --width and --height (32 bytes a pixel)");
}

void check_mesh_memory(std::uint64_t vertices, std::uint64_t normals, std::uint64_t texcoords, std::uint64_t triangles,
                       const MemoryLimit& limit, const std::string& path) {
    // tinyobjloader while it parses: 12 bytes a vertex and a normal, 8 a
    // texture coordinate, and per face a vector of its corners (12 bytes
    // each, with the allocation's own overhead about 90 bytes a triangle)
    // before they are copied out (12 a corner, 12 a face); ours: the lines'
    // numbers, positions, indices and normal sums. Measured: 2,000,000
    // triangles and 1,002,001 vertices peak at 361 MB, build included.
    const std::uint64_t need = vertices * 40 + normals * 28 + texcoords * 8 + triangles * 150;
    if (need <= limit.bytes) return;
    throw InputError({path}, "loading this mesh needs about " + format_bytes(need) + " (" + std::to_string(triangles) +
                                 " triangles, " + std::to_string(vertices) +
                                 " vertices), more than this process has left: " + format_bytes(limit.bytes) + " " +
                                 limit.source + ". Use a smaller mesh (fewer triangles)");
}

}  // namespace rt
