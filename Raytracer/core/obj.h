#pragma once
// OBJ files (Wavefront), read with tinyobjloader: positions, faces
// (polygons triangulated) and vertex normals; materials, texture
// coordinates and groups are ignored (a scene gives each mesh its material).
#include <memory>
#include <string>

#include "error.h"
#include "mesh.h"

namespace rt {

// Reads path into a mesh. Bad input throws InputError: a missing,
// unreadable or directory path at `named_at` (the scene's key that names
// the file); inside the file, with its path and line: a non-numeric or
// non-finite coordinate, a face index out of range or unreadable, no
// triangles at all. Triangles whose float cross product is exactly zero are
// dropped and counted in mesh.degenerate (no area tolerance: that would drop
// slivers and open holes). Vertex normals are kept only when every corner of
// every triangle names one.
std::shared_ptr<TriangleMesh> load_obj(const std::string& path, const FileLoc& named_at);

}  // namespace rt
