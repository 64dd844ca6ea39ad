#pragma once
// Wavefront material libraries (.mtl), read for a [[mesh]] entry's
// materials = "mtl": the statements one of our materials can take, each
// number checked on its line (tinyobjloader reads "abc" as 0, so we read
// these ourselves). scenes/README.md says how each maps to a material.
#include <atomic>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "base/error.h"

namespace rt {

// One newmtl block as written; absent values keep these defaults.
struct MtlMaterial {
    std::string name;     // newmtl's (one word, as usemtl names it)
    FileLoc at;           // its newmtl line
    glm::vec3 kd{0.8f};   // Kd, diffuse reflectance, clamped to [0, 1]
    bool has_kd = false;  // a Kd statement was given
    glm::vec3 ks{0.0f};   // Ks, specular reflectance, clamped to [0, 1]
    float ns = -1.0f;     // Ns, the Phong exponent, >= 0; -1 when absent
    float pr = -1.0f;     // Pr, roughness in [0, 1] (the PBR extension); -1 when absent
    float pm = 0.0f;      // Pm, metallic in [0, 1] (the PBR extension)
    float ni = -1.0f;     // Ni, index of refraction, > 0; -1 when absent
    float d = 1.0f;       // d, dissolve in [0, 1] (Tr is 1 - d): below 1 the surface is transparent
    std::string map_kd;   // map_Kd's image, as written (relative to the .mtl's folder); empty when absent
    FileLoc map_kd_at;    // its line
};

// Reads path, a regular file only, polling cancel (raised: Cancelled).
// Throws InputError: at named_at (the OBJ's mtllib line) when the file is
// missing, a folder or unreadable; at the line and column inside it for a
// number that is missing, not decimal, not finite or out of its range, a
// statement before any newmtl, or a material name of more than one word.
// Appends to warnings: each statement not read (once per keyword, with its
// count), a colour above 1 clamped, map_Kd options ignored, an emission
// (Ke) that is not rendered, a name defined twice (the first is kept).
std::vector<MtlMaterial> read_mtl(const std::string& path, const FileLoc& named_at, std::vector<Warning>& warnings,
                                  const std::atomic<bool>* cancel = nullptr);

}  // namespace rt
