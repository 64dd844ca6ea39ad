#pragma once
// OBJ files (Wavefront), read with tinyobjloader: positions, faces
// (polygons triangulated), vertex normals and texture coordinates, and when
// asked the faces' materials from the file's .mtl (io/mtl.h); groups are
// ignored.
#include <atomic>
#include <memory>
#include <string>

#include "base/error.h"
#include "geometry/mesh.h"
#include "io/mtl.h"

namespace rt {

// The most vertices of one face: tinyobjloader's ear clipping takes time
// quadratic in the count (a 100,000-vertex polygon took about 50 s).
constexpr int max_polygon_vertices = 1024;

// The most materials one OBJ's .mtl files may define (a triangle's is 16 bits).
constexpr std::size_t max_obj_materials = 65535;

// What the .mtl files of an OBJ give, for [[mesh]] materials = "mtl".
struct ObjMaterials {
    std::vector<MtlMaterial> materials;  // the first definition of each name; the mesh's triangle_material k is
                                         // materials[k - 1] (0: a face before any usemtl)
    std::vector<Warning> warnings;       // from the .mtl files (io/mtl.h)
};

// Reads path into a mesh, opening no other file when materials is null (an
// 'mtllib' is not followed; with it, every mtllib file is read into
// *materials, relative to the OBJ's folder, and the mesh's triangle_material
// filled), and only regular files, polling cancel (a signal's flag) as it
// reads and converts: raised, it throws Cancelled. Bad input throws InputError: a missing,
// unreadable or directory path at `named_at` (the scene's key that names
// the file); inside the file, with its path and line: a non-numeric or
// non-finite coordinate (as we read it or as tinyobjloader converts it), a
// face index out of range (relative ones against the vertices defined
// before their line) or unreadable, a face of fewer than 3 or more than
// max_polygon_vertices vertices, no triangles at all. Triangles whose float cross product is exactly zero are
// dropped and counted in mesh.degenerate (no area tolerance: that would drop
// slivers and open holes). Vertex normals are kept only when every corner of
// every triangle names one. With materials, also: no mtllib line (at
// named_at), a .mtl file's own errors (io/mtl.h), a usemtl without a name,
// of more than one word, before the first mtllib or naming no material of
// the files (at its line and column).
std::shared_ptr<TriangleMesh> load_obj(const std::string& path, const FileLoc& named_at,
                                       const std::atomic<bool>* cancel = nullptr, ObjMaterials* materials = nullptr);

}  // namespace rt
