#pragma once
// Triangle meshes. A TriangleMesh is one file's triangles with a BVH of
// their own, loaded and built once however many times the scene places it;
// a MeshInstance is one placement: an Object holding a transform and a
// reference to the shared mesh (two levels, as Embree's instances: the
// scene's structure sees one box per instance, and a ray is moved into the
// mesh's space, once per instance it reaches, to run the mesh's own BVH).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/ext/matrix_double3x3.hpp>
#include <glm/ext/vector_double3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "bvh/bvh.h"
#include "geometry/object.h"

namespace rt {

struct TriangleMesh {
    std::string path;                    // as the scene names it (messages, --stats)
    std::vector<glm::vec3> positions;    // object space
    std::vector<glm::vec3> normals;      // per vertex, unit, for smooth shading; empty until needed
    std::vector<std::uint32_t> indices;  // three per triangle; the outside is where (p1 - p0) x (p2 - p0) points
    std::vector<glm::vec2> corner_uv;    // three per triangle, as indices: the file's (vt u, 1 - vt v), so v = 0
                                         // is an image's top row as everywhere; empty unless every corner has one
    std::vector<std::uint16_t> triangle_material;  // per triangle, a slot of MeshInstance's materials (0: the
                                                   // instance's own); empty when every triangle takes the instance's
    std::vector<std::string> material_files;       // the .mtl files its slots were read from (--slice's scene hash)
    std::size_t degenerate = 0;                    // triangles dropped at load: a float cross product of exactly zero
    std::size_t untriangulated = 0;  // triangles a polygon's ear clipping did not produce (n - 2 expected)

    std::size_t triangle_count() const { return indices.size() / 3; }
    // Angle-weighted vertex normals from the faces (Thuermer and Wuethrich),
    // for smooth shading of a file that has none.
    void compute_normals();
    // Builds the BVH over the triangles with config, unless it was built with
    // an equal config before (instances share one build).
    void build(const BvhSettings& config, const ProgressFn& progress = {});
    Aabb bounds() const;               // object space, of the positions used by triangles
    std::size_t memory_bytes() const;  // positions, normals, indices, corner uvs, the triangle blocks and the BVH

    // The triangles as the hot loop reads them: each leaf of the BVH in
    // blocks of 4, side by side (intersect_triangles<4>, triangle.h), its
    // first block at the leaf's entry / 4 (Bvh::renumber_leaves). A leaf of
    // 1 to 3 triangles pads its block; padding lanes are never read.
    struct TriangleBlock {
        float p[3][3][4];        // vertex, axis, lane
        std::uint32_t index[4];  // triangle number in indices
        glm::vec3 vertex(int v, int lane) const { return {p[v][0][lane], p[v][1][lane], p[v][2][lane]}; }
    };
    std::vector<TriangleBlock> blocks;
    Bvh bvh;

private:
    bool built_ = false;
    BvhSettings config_;
};

// Where an instance goes: M = T Rz Ry Rx S, rotations in degrees about the
// world axes, applied to the mesh's coordinates.
struct Placement {
    glm::dvec3 scale{1.0};      // per axis, non-zero; negative mirrors
    glm::dvec3 rotate{0.0};     // degrees about x, y, z
    glm::dvec3 translate{0.0};  // world units

    glm::dmat3 linear() const;  // Rz Ry Rx S
};

class MeshInstance final : public Object {
public:
    // smooth: interpolate the mesh's vertex normals for shading (mesh.normals
    // must be filled); flip_normals: the outside is the other side.
    MeshInstance(std::shared_ptr<TriangleMesh> mesh, const Placement& placement, bool smooth, bool flip_normals);

    bool intersect(const Ray& ray, Hit& hit) const override;
    bool occluded(const Ray& ray, float tmax) const override;
    Aabb bounds() const override { return bounds_; }
    SurfacePoint surface(const Ray& ray, const Hit& hit) const override;
    // The corners' (u, v) interpolated, or without them the barycentrics (hit.u, hit.v).
    glm::vec2 uv(const Hit& hit, const SurfacePoint& sp) const override;
    void prepare(const BvhSettings& config, const ProgressFn& progress = {}) override {
        mesh_->build(config, progress);
    }

    // The scene's material for each slot of the mesh's triangle_material
    // (slot 0: the faces before any usemtl). Empty: every triangle takes
    // `material`. Each slot the mesh uses must be there.
    void set_slot_materials(std::vector<std::uint32_t> slots) { slots_ = std::move(slots); }

    const TriangleMesh& mesh() const { return *mesh_; }
    const TriangleMesh* placed_mesh() const override { return mesh_.get(); }
    const std::shared_ptr<TriangleMesh>& shared_mesh() const { return mesh_; }
    // The ray in the mesh's space, computed in double and rounded once (the
    // origin exact to its own ulp there); its direction is not unit: a
    // distance along it is the same distance along the world ray.
    Ray to_object(const Ray& ray) const;

private:
    std::shared_ptr<TriangleMesh> mesh_;
    glm::dmat3 linear_, inverse_, normal_;  // M's 3x3 part, its inverse, and the inverse transpose for normals
    glm::dmat3 abs_linear_;                 // |M| per entry: object-space error bounds to world ones
    glm::dvec3 translate_;
    std::vector<std::uint32_t> slots_;  // set_slot_materials
    bool smooth_, flip_;
    Aabb bounds_;
};

}  // namespace rt
