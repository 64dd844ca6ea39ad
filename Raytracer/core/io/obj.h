#pragma once
// OBJ files (Wavefront), read with tinyobjloader: positions, faces
// (polygons triangulated) and vertex normals; materials, texture
// coordinates and groups are ignored (a scene gives each mesh its material).
#include <atomic>
#include <memory>
#include <string>

#include "base/error.h"
#include "geometry/mesh.h"

namespace rt {

// The most vertices of one face: tinyobjloader's ear clipping takes time
// quadratic in the count (a 100,000-vertex polygon took about 50 s).
constexpr int max_polygon_vertices = 1024;

// Reads path into a mesh, opening no other file (an 'mtllib' is not
// followed) and only a regular file, polling cancel (a signal's flag) as it
// reads and converts: raised, it throws Cancelled. Bad input throws InputError: a missing,
// unreadable or directory path at `named_at` (the scene's key that names
// the file); inside the file, with its path and line: a non-numeric or
// non-finite coordinate (as we read it or as tinyobjloader converts it), a
// face index out of range (relative ones against the vertices defined
// before their line) or unreadable, a face of fewer than 3 or more than
// max_polygon_vertices vertices, no triangles at all. Triangles whose float cross product is exactly zero are
// dropped and counted in mesh.degenerate (no area tolerance: that would drop
// slivers and open holes). Vertex normals are kept only when every corner of
// every triangle names one.
std::shared_ptr<TriangleMesh> load_obj(const std::string& path, const FileLoc& named_at,
                                       const std::atomic<bool>* cancel = nullptr);

}  // namespace rt
