#include "io/obj.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <istream>
#include <map>
#include <optional>

#include <tiny_obj_loader.h>
#include <glm/geometric.hpp>

#include "base/nearest.h"
#include "io/input_file.h"
#include "scene/memory_estimate.h"

namespace rt {

namespace {

bool blank(char c) { return c == ' ' || c == '\t'; }

// A decimal number as tinyobjloader's tryParseDouble reads one, and nothing
// else in its token: [+-] (digits [. digits] | . digits) [(e|E) [+-] digits].
// (It reads "0x10" as 0 and "1.5abc" as 1.5; strtod reads the first as 16.)
bool decimal(const char* s, const char* e) {
    if (s < e && (*s == '+' || *s == '-')) ++s;
    const char* d = s;
    while (s < e && unsigned(*s - '0') < 10) ++s;
    bool digits = s > d;
    if (s < e && *s == '.') {
        const char* f = ++s;
        while (s < e && unsigned(*s - '0') < 10) ++s;
        digits = digits || s > f;
    }
    if (!digits) return false;
    if (s < e && (*s == 'e' || *s == 'E')) {
        ++s;
        if (s < e && (*s == '+' || *s == '-')) ++s;
        const char* x = s;
        while (s < e && unsigned(*s - '0') < 10) ++s;
        if (s == x) return false;
    }
    return s == e;
}

// An index: [+-] digits, as a long long (saturated: a huge one is out of range anyway).
bool integer(const char* s, const char* e, long long& out) {
    const bool neg = s < e && *s == '-';
    if (s < e && (*s == '+' || *s == '-')) ++s;
    if (s == e) return false;
    long long v = 0;
    for (; s < e; ++s) {
        if (unsigned(*s - '0') >= 10) return false;
        v = v > (1LL << 40) ? v : v * 10 + (*s - '0');
    }
    out = neg ? -v : v;
    return true;
}

const char* ordinal_suffix(long long n) {
    if (n % 100 >= 11 && n % 100 <= 13) return "th";
    return n % 10 == 1 ? "st" : n % 10 == 2 ? "nd" : n % 10 == 3 ? "rd" : "th";
}

// What the first pass over the file learns: each 'v' and 'vn' line's number
// (to name the line of a value tinyobjloader reads as non-finite), the
// counts, and the largest absolute indices with where they stand (absolute
// indices may name vertices defined further down).
struct Scan {
    std::vector<std::uint32_t> vertex_line, normal_line;
    std::size_t texcoords = 0, triangles = 0;
    long long max_v = 0, max_vn = 0;
    FileLoc max_v_at, max_vn_at;
    struct Named {
        std::string name;      // a file of mtllib, the material of usemtl ("" when it names none)
        FileLoc at;            // where it is written
        bool one_word = true;  // usemtl: nothing follows the name (tinyobjloader reads only the first word)
    };
    std::vector<Named> mtllibs, usemtls;
};

// Checks one line of the file: the checks tinyobjloader does not make (it
// reads "abc" and a missing coordinate as 0, drops a polygon with an index
// out of range, and reads relative indices past the start as garbage).
void scan_line(const std::string& path, const std::string& line, int number, Scan& scan) {
    const char* const start = line.c_str();
    const char* p = start;
    while (blank(*p)) ++p;
    auto at = [&](const char* q) { return FileLoc{path, number, int(q - start) + 1}; };
    auto token_end = [](const char* q) { return q + std::strcspn(q, " \t"); };
    const bool v = p[0] == 'v' && blank(p[1]), vn = p[0] == 'v' && p[1] == 'n' && blank(p[2]);
    if (v || vn) {
        const char* what = v ? "'v'" : "'vn'";
        p += v ? 1 : 2;
        for (int k = 0; k < 3; ++k) {
            while (blank(*p)) ++p;
            const char* end = token_end(p);
            if (end == p) throw InputError(at(p), std::string(what) + " needs three numbers");
            const std::string token(p, end);
            const double x = std::strtod(token.c_str(), nullptr);
            if (!decimal(p, end))
                throw InputError(at(p), "'" + token + "' is not a decimal number (" + what + " needs three)");
            if (!std::isfinite(x) || std::fabs(x) > 3.4e38)
                throw InputError(at(p), "'" + token + "' is beyond the 32-bit float range");
            p = end;
        }
        (v ? scan.vertex_line : scan.normal_line).push_back(std::uint32_t(number));
        return;
    }
    if (p[0] == 'v' && p[1] == 't' && blank(p[2])) {
        ++scan.texcoords;
        return;
    }
    const bool mtllib = std::strncmp(p, "mtllib", 6) == 0 && blank(p[6]);
    // As tinyobjloader: "usemtl" at the line's start, then the name's first word.
    if (mtllib || std::strncmp(p, "usemtl", 6) == 0) {
        const bool lib = mtllib;
        const char* q = p + 6;
        for (;;) {
            while (blank(*q)) ++q;
            if (*q == '\0') break;
            const char* end = token_end(q);
            if (lib) {
                scan.mtllibs.push_back({std::string(q, end), at(q)});
            } else if (scan.usemtls.empty() || scan.usemtls.back().at.line != number) {
                scan.usemtls.push_back({std::string(q, end), at(q)});
            } else {
                scan.usemtls.back().one_word = false;
            }
            q = end;
        }
        if (!lib && (scan.usemtls.empty() || scan.usemtls.back().at.line != number))
            scan.usemtls.push_back({"", at(p)});
        return;
    }
    if (!(p[0] == 'f' && blank(p[1]))) return;  // comments, groups, materials, lines, points: not read
    ++p;
    int corners = 0;
    for (;;) {
        while (blank(*p)) ++p;
        if (*p == '\0') break;
        const char* const end = token_end(p);
        const std::string token(p, end);
        // v, v/vt, v//vn, v/vt/vn
        const char* parts[3] = {p, nullptr, nullptr};
        const char* ends[3] = {end, nullptr, nullptr};
        int n = 1;
        for (const char* q = p; q < end; ++q)
            if (*q == '/') {
                if (n == 3)
                    throw InputError(at(p), "'" + token + "' is not a vertex reference (v, v/vt, v//vn or v/vt/vn)");
                ends[n - 1] = q;
                parts[n] = q + 1;
                ends[n] = end;
                ++n;
            }
        const long long counts[3] = {(long long)scan.vertex_line.size(), (long long)scan.texcoords,
                                     (long long)scan.normal_line.size()};
        const char* names[3] = {"vertex", "texture coordinate", "normal"};
        for (int k = 0; k < n; ++k) {
            if (k == 1 && n == 3 && parts[1] == ends[1]) continue;  // v//vn
            long long i = 0;
            if (!integer(parts[k], ends[k], i))
                throw InputError(
                    at(parts[k]),
                    "'" + token + "' is not a vertex reference (v, v/vt, v//vn or v/vt/vn, each an integer)");
            if (i == 0)
                throw InputError(at(parts[k]), std::string("a face names ") + names[k] + " 0; OBJ counts from 1");
            if (i < 0 && -i > counts[k])
                throw InputError(at(parts[k]), "'" + std::string(parts[k], ends[k]) + "' names the " +
                                                   std::to_string(-i) + ordinal_suffix(-i) + " " + names[k] +
                                                   " back, but " + std::to_string(counts[k]) +
                                                   (counts[k] == 1 ? " is" : " are") + " defined before this line");
            if (k == 0 && i > scan.max_v) scan.max_v = i, scan.max_v_at = at(parts[k]);
            if (k == 2 && i > scan.max_vn) scan.max_vn = i, scan.max_vn_at = at(parts[k]);
        }
        ++corners;
        p = end;
    }
    if (corners < 3) throw InputError(at(p), "a face needs at least 3 vertices, not " + std::to_string(corners));
    if (corners > max_polygon_vertices)
        throw InputError(at(start), "a face of " + std::to_string(corners) + " vertices; at most " +
                                        std::to_string(max_polygon_vertices) +
                                        " are triangulated (the time grows with the square of the count)");
    scan.triangles += std::size_t(corners - 2);
}

// tinyobjloader's view of the materials: their names, in our order, so
// that its per-triangle material_ids are our indices. Called at the first
// mtllib line (we read every file before); later calls find the map filled.
class MaterialNames final : public tinyobj::MaterialReader {
public:
    explicit MaterialNames(const std::vector<MtlMaterial>& m) : materials_(m) {}
    bool operator()(const std::string&, std::vector<tinyobj::material_t>* materials, std::map<std::string, int>* names,
                    std::string*, std::string*) override {
        if (!names->empty()) return true;
        for (const MtlMaterial& m : materials_) {
            (*names)[m.name] = int(materials->size());
            materials->emplace_back().name = m.name;
        }
        return true;
    }

private:
    const std::vector<MtlMaterial>& materials_;
};

// For materials = "mtl": reads every mtllib file (relative to the OBJ's
// folder, each once, in order; the first definition of a name is kept) and
// checks that every usemtl names one of their materials.
void read_materials(const std::string& path, const Scan& scan, const FileLoc& named_at, ObjMaterials& out,
                    std::vector<std::string>& files, const std::atomic<bool>* cancel) {
    namespace fs = std::filesystem;
    if (scan.mtllibs.empty())
        throw InputError(named_at, "materials = \"mtl\", but " + path + " names no .mtl (it has no mtllib line)");
    const fs::path folder = fs::path(path).parent_path();
    std::map<std::string, std::size_t> index;
    for (const Scan::Named& lib : scan.mtllibs) {
        const fs::path p = fs::path(lib.name).is_absolute() ? fs::path(lib.name) : folder / lib.name;
        if (std::find(files.begin(), files.end(), p.string()) != files.end()) continue;
        files.push_back(p.string());
        for (MtlMaterial& m : read_mtl(p.string(), lib.at, out.warnings, cancel)) {
            if (const auto it = index.find(m.name); it != index.end()) {
                out.warnings.push_back({m.at, "material '" + m.name + "' is defined in " +
                                                  out.materials[it->second].at.file + " too; that one is used"});
                continue;
            }
            index[m.name] = out.materials.size();
            out.materials.push_back(std::move(m));
        }
    }
    if (out.materials.size() > max_obj_materials)
        throw InputError(named_at, path + " names " + std::to_string(out.materials.size()) + " materials; at most " +
                                       std::to_string(max_obj_materials) + " are read");
    std::vector<std::string> names;
    for (const MtlMaterial& m : out.materials) names.push_back(m.name);
    const int first_lib = scan.mtllibs.front().at.line;
    for (const Scan::Named& u : scan.usemtls) {
        if (u.name.empty()) throw InputError(u.at, "usemtl needs a material name");
        if (!u.one_word) throw InputError(u.at, "a material name is one word (tinyobjloader reads only the first)");
        if (u.at.line < first_lib)
            throw InputError(u.at, "usemtl before the file's first mtllib (line " + std::to_string(first_lib) +
                                       "): name the .mtl first");
        if (index.count(u.name)) continue;
        const std::string near = nearest(u.name, names);
        throw InputError(u.at, "unknown material '" + u.name + "'" +
                                   (names.empty()  ? ": the .mtl files define none"
                                    : near.empty() ? ""
                                                   : " (did you mean '" + near + "'?)"));
    }
}

Scan scan_file(const std::string& path, const std::atomic<bool>* cancel) {
    InputFile file(path, "the mesh file", cancel);
    Scan scan;
    std::string line;
    for (int number = 1; next_line(file, line); ++number) scan_line(path, line, number, scan);
    file.check();
    auto beyond = [&](long long max, std::size_t count, const FileLoc& where, const char* what) {
        if (max > (long long)count)
            throw InputError(where, std::string("a face names ") + what + " " + std::to_string(max) +
                                        ", but the file has " + std::to_string(count));
    };
    beyond(scan.max_v, scan.vertex_line.size(), scan.max_v_at, "vertex");
    beyond(scan.max_vn, scan.normal_line.size(), scan.max_vn_at, "normal");
    return scan;
}

}  // namespace

std::shared_ptr<TriangleMesh> load_obj(const std::string& path, const FileLoc& named_at,
                                       const std::atomic<bool>* cancel, ObjMaterials* materials_out) {
    require_regular_file(path, named_at, "mesh");
    const Scan scan = scan_file(path, cancel);
    check_mesh_memory(scan.vertex_line.size(), scan.normal_line.size(), scan.texcoords, scan.triangles, memory_limit(),
                      path);

    std::vector<std::string> material_files;
    if (materials_out) read_materials(path, scan, named_at, *materials_out, material_files, cancel);

    // The second pass: tinyobjloader reads from our stream. It opens no other
    // file: without materials_out it has no material reader ('mtllib' is
    // skipped: the scene gives the mesh its material); with it, a reader
    // that names the materials read above.
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warning, error;
    {
        InputFile file(path, "the mesh file", cancel);
        std::istream in(&file);
        std::optional<MaterialNames> names;
        if (materials_out) names.emplace(materials_out->materials);
        const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warning, &error, &in, names ? &*names : nullptr,
                                         true, false);
        file.check();
        if (!ok) throw InputError({path}, "cannot read the mesh: " + error.substr(0, error.find('\n')));
    }
    const std::size_t nv = attrib.vertices.size() / 3, nn = attrib.normals.size() / 3;
    if (nv != scan.vertex_line.size() || nn != scan.normal_line.size())
        throw InputError({path}, "tinyobjloader read " + std::to_string(nv) + " vertices and " + std::to_string(nn) +
                                     " normals where the file has " + std::to_string(scan.vertex_line.size()) +
                                     " 'v' and " + std::to_string(scan.normal_line.size()) + " 'vn' lines");
    auto poll = [&](std::size_t i) {
        if ((i & 0xffff) == 0 && cancel && cancel->load(std::memory_order_relaxed)) throw Cancelled();
    };
    auto mesh = std::make_shared<TriangleMesh>();
    mesh->path = path;
    mesh->material_files = std::move(material_files);
    mesh->positions.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) {
        poll(i);
        const glm::vec3 p(attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]);
        // The scan vouched for each number's text; tinyobjloader's own
        // conversion can still overflow (0e999: 0 x 10^999 = NaN).
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw InputError({path, int(scan.vertex_line[i]), 0},
                             "tinyobjloader reads this vertex as not finite (an exponent beyond the float range?)");
        mesh->positions[i] = p;
    }
    for (std::size_t i = 0; i < nn; ++i)
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(attrib.normals[3 * i + std::size_t(k)]))
                throw InputError({path, int(scan.normal_line[i]), 0},
                                 "tinyobjloader reads this normal as not finite (an exponent beyond the float range?)");

    bool every_normal = nn > 0;
    const std::size_t nt = attrib.texcoords.size() / 2;
    bool every_uv = nt > 0;
    std::vector<glm::vec3> normal_sum(nn > 0 ? nv : 0, glm::vec3(0.0f));
    std::size_t triangles = 0;
    for (const tinyobj::shape_t& shape : shapes) {
        const std::vector<tinyobj::index_t>& idx = shape.mesh.indices;
        for (std::size_t c = 0; c + 2 < idx.size(); c += 3) {
            poll(++triangles);
            std::uint32_t v[3];
            for (int k = 0; k < 3; ++k) {
                const int i = idx[c + std::size_t(k)].vertex_index;
                // The scan checked every index; tinyobjloader resolved them.
                if (i < 0 || std::size_t(i) >= nv)
                    throw InputError({path}, "tinyobjloader resolved a face to vertex " + std::to_string(i + 1) +
                                                 " of " + std::to_string(nv));
                v[k] = std::uint32_t(i);
                const int n = idx[c + std::size_t(k)].normal_index;
                if (n < 0 || std::size_t(n) >= nn)
                    every_normal = false;
                else
                    normal_sum[v[k]] +=
                        glm::vec3(attrib.normals[3 * std::size_t(n)], attrib.normals[3 * std::size_t(n) + 1],
                                  attrib.normals[3 * std::size_t(n) + 2]);
            }
            const glm::vec3 cross = glm::cross(mesh->positions[v[1]] - mesh->positions[v[0]],
                                               mesh->positions[v[2]] - mesh->positions[v[0]]);
            if (cross == glm::vec3(0.0f)) {
                ++mesh->degenerate;
                continue;
            }
            mesh->indices.insert(mesh->indices.end(), {v[0], v[1], v[2]});
            if (materials_out) {
                const std::size_t f = c / 3;
                const int id = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
                // The usemtl check above vouched for every name: -1 is a face before any usemtl.
                if (id >= int(materials_out->materials.size()))
                    throw InputError({path}, "tinyobjloader gave a face material " + std::to_string(id) + " of " +
                                                 std::to_string(materials_out->materials.size()));
                mesh->triangle_material.push_back(std::uint16_t(id + 1));
            }
            for (int k = 0; k < 3 && every_uv; ++k) {
                const int t = idx[c + std::size_t(k)].texcoord_index;
                if (t < 0 || std::size_t(t) >= nt) {
                    every_uv = false;
                    break;
                }
                const glm::vec2 uv(attrib.texcoords[2 * std::size_t(t)],
                                   1.0f - attrib.texcoords[2 * std::size_t(t) + 1]);
                if (!std::isfinite(uv.x) || !std::isfinite(uv.y))
                    throw InputError({path}, "tinyobjloader reads a texture coordinate as not finite");
                mesh->corner_uv.push_back(uv);
            }
        }
    }
    // Ear clipping gives up on some polygons (self-intersecting, or folded
    // onto a line): what it did not cover is counted, not hidden.
    if (triangles < scan.triangles) mesh->untriangulated = scan.triangles - triangles;
    if (mesh->indices.empty())
        throw InputError({path, 0, 0}, mesh->degenerate > 0 ? "every triangle of the mesh has zero area (" +
                                                                  std::to_string(mesh->degenerate) + ")"
                                                            : "the mesh has no faces");
    mesh->indices.shrink_to_fit();
    if (!every_uv || mesh->corner_uv.size() != mesh->indices.size())
        mesh->corner_uv = {};  // some corner without vt: the barycentrics serve (MeshInstance::uv)
    else
        mesh->corner_uv.shrink_to_fit();
    if (every_normal) {
        mesh->normals.resize(nv);
        for (std::size_t i = 0; i < nv; ++i) {
            const float len = glm::length(normal_sum[i]);
            mesh->normals[i] = len > 0.0f && std::isfinite(len) ? normal_sum[i] / len : glm::vec3(0.0f, 0.0f, 1.0f);
        }
    }
    return mesh;
}

}  // namespace rt
