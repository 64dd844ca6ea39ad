#include "obj.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>

#include <glm/geometric.hpp>
#include <tiny_obj_loader.h>

namespace rt {

namespace {

// tinyobjloader names a line in some messages ("... line 12."): that line, else 0.
int line_in(const std::string& message) {
    static const std::regex re("line ([0-9]+)");
    std::smatch m;
    return std::regex_search(message, m, re) ? std::atoi(m[1].str().c_str()) : 0;
}

std::string first_line(const std::string& s) {
    std::string out = s.substr(0, s.find('\n'));
    while (!out.empty() && (out.back() == '\r' || out.back() == ' ')) out.pop_back();
    return out;
}

// The checks tinyobjloader does not make (it reads "abc" as 0 and a missing
// coordinate as 0): every 'v' and 'vn' line holds at least three finite numbers.
void check_numbers(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        const bool v = line.rfind("v ", 0) == 0 || line.rfind("v\t", 0) == 0;
        const bool vn = line.rfind("vn ", 0) == 0 || line.rfind("vn\t", 0) == 0;
        if (!v && !vn) continue;
        const char* p = line.c_str() + (v ? 1 : 2);
        for (int k = 0; k < 3; ++k) {
            while (*p == ' ' || *p == '\t') ++p;
            const char* start = p;
            char* end = nullptr;
            errno = 0;
            const double x = std::strtod(start, &end);
            const bool delimited = end != start && (*end == '\0' || *end == ' ' || *end == '\t' || *end == '\r');
            if (!delimited || !std::isfinite(x) || std::fabs(x) > 3.4e38) {
                std::string token(start, std::strcspn(start, " \t\r"));
                throw InputError({path, number, int(start - line.c_str()) + 1},
                                 token.empty() ? std::string(v ? "'v'" : "'vn'") + " needs three numbers"
                                               : "'" + token + "' is not a finite number (" + (v ? "'v'" : "'vn'") + " needs three)");
            }
            p = end;
        }
    }
}

}  // namespace

std::shared_ptr<TriangleMesh> load_obj(const std::string& path, const FileLoc& named_at) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (!fs::exists(st)) throw InputError(named_at, "no such mesh file: " + path);
    if (fs::is_directory(st)) throw InputError(named_at, "the mesh file " + path + " is a folder");
    if (!fs::is_regular_file(st)) throw InputError(named_at, "the mesh file " + path + " is not a regular file");
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw InputError(named_at, "cannot read the mesh file " + path + ": " + std::strerror(errno));
    }
    check_numbers(path);

    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    config.mtl_search_path = "";  // a file's own materials are not used
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(path, config)) {
        const std::string e = first_line(reader.Error());
        throw InputError({path, line_in(e), 0}, "cannot read the mesh: " + e);
    }
    const tinyobj::attrib_t& attrib = reader.GetAttrib();
    const std::string warning = reader.Warning();

    auto mesh = std::make_shared<TriangleMesh>();
    mesh->path = path;
    const std::size_t nv = attrib.vertices.size() / 3, nn = attrib.normals.size() / 3;
    mesh->positions.resize(nv);
    for (std::size_t i = 0; i < nv; ++i)
        mesh->positions[i] = {attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]};

    bool every_normal = nn > 0;
    std::vector<glm::vec3> normal_sum(nn > 0 ? nv : 0, glm::vec3(0.0f));
    for (const tinyobj::shape_t& shape : reader.GetShapes()) {
        const std::vector<tinyobj::index_t>& idx = shape.mesh.indices;
        for (std::size_t c = 0; c + 2 < idx.size(); c += 3) {
            std::uint32_t v[3];
            for (int k = 0; k < 3; ++k) {
                const int i = idx[c + std::size_t(k)].vertex_index;
                if (i < 0 || std::size_t(i) >= nv)
                    throw InputError({path, line_in(warning), 0}, "a face names vertex " + std::to_string(i + 1) +
                                                                      ", but the file has " + std::to_string(nv) + " vertices");
                v[k] = std::uint32_t(i);
                const int n = idx[c + std::size_t(k)].normal_index;
                if (n < 0 || std::size_t(n) >= nn) every_normal = false;
                else normal_sum[v[k]] += glm::vec3(attrib.normals[3 * std::size_t(n)], attrib.normals[3 * std::size_t(n) + 1],
                                                   attrib.normals[3 * std::size_t(n) + 2]);
            }
            const glm::vec3 cross = glm::cross(mesh->positions[v[1]] - mesh->positions[v[0]], mesh->positions[v[2]] - mesh->positions[v[0]]);
            if (cross == glm::vec3(0.0f)) {
                ++mesh->degenerate;
                continue;
            }
            mesh->indices.insert(mesh->indices.end(), {v[0], v[1], v[2]});
        }
    }
    if (mesh->indices.empty())
        throw InputError({path, 0, 0}, mesh->degenerate > 0 ? "every triangle of the mesh has zero area (" + std::to_string(mesh->degenerate) + ")"
                                                            : "the mesh has no faces");
    mesh->indices.shrink_to_fit();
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
