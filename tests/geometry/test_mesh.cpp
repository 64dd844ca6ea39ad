// Triangle meshes: OBJ loading and its errors, instancing, the watertight
// triangle test against Moller-Trumbore (the naive baseline) on the shared
// edges and vertices of closed meshes at many scales and placements, hits on
// the bunny at its real size against a double-precision reference, mirrored
// placements, and the same bits from every structure and builder.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "base/error.h"
#include "geometry/mesh.h"
#include "geometry/triangle.h"
#include "helpers.h"
#include "io/obj.h"

using namespace rt;

namespace {

std::string model(const char* name) { return test::source_path(std::string("scenes/models/") + name); }

std::shared_ptr<TriangleMesh> load(const char* name) { return load_obj(model(name), {"test"}); }

// An icosphere of radius 1 (the icosahedron, each triangle split in four
// `levels` times, projected onto the sphere), wound outward: closed, every
// edge shared by two triangles.
std::shared_ptr<TriangleMesh> icosphere(int levels) {
    auto m = std::make_shared<TriangleMesh>();
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    std::vector<glm::vec3> p = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                                {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
    std::vector<std::uint32_t> f = {0, 11, 5,  0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                                    4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3,  9,  4, 3,  4,  2, 3, 2, 6, 3,
                                    6, 8,  3,  8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1};
    for (auto& v : p) v = glm::normalize(v);
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
        auto middle = [&](std::uint32_t a, std::uint32_t b) {
            const auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            p.push_back(glm::normalize(p[a] + p[b]));
            return mid[key] = std::uint32_t(p.size() - 1);
        };
        std::vector<std::uint32_t> g;
        for (std::size_t i = 0; i < f.size(); i += 3) {
            const std::uint32_t a = f[i], b = f[i + 1], c = f[i + 2], ab = middle(a, b), bc = middle(b, c),
                                ca = middle(c, a);
            g.insert(g.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
        }
        f = std::move(g);
    }
    m->path = "icosphere";
    m->positions = p;
    m->indices = f;
    return m;
}

// Moller-Trumbore in float, as most small renderers write it: the naive
// baseline. eps: the absolute determinant threshold (0: only det == 0).
bool moller_trumbore(const Ray& r, const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2, float eps, float& t) {
    const glm::vec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(r.dir, e2);
    const float det = glm::dot(e1, pv);
    if (std::fabs(det) <= eps) return false;
    const float inv = 1.0f / det;
    const glm::vec3 tv = r.origin - p0;
    const float u = glm::dot(tv, pv) * inv;
    if (u < 0.0f || u > 1.0f) return false;
    const glm::vec3 qv = glm::cross(tv, e1);
    const float v = glm::dot(r.dir, qv) * inv;
    if (v < 0.0f || u + v > 1.0f) return false;
    t = glm::dot(e2, qv) * inv;
    return t > 0.0f;
}

glm::dvec3 dv(const glm::vec3& v) { return glm::dvec3(v); }

// A double point rounded to float. Through volatile: GCC 12 at -O3 kept
// double(float(x)) as x here (the round trip folded away), so the rays were
// aimed from points they did not start at.
glm::vec3 rounded(const glm::dvec3& v) {
    volatile float x = float(v.x), y = float(v.y), z = float(v.z);
    return {x, y, z};
}

// The exact answer's stand-in: Moller-Trumbore in double, no threshold.
bool double_hit(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& p0, const glm::dvec3& p1,
                const glm::dvec3& p2, double& t) {
    const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(d, e2);
    const double det = glm::dot(e1, pv);
    if (det == 0.0) return false;
    const glm::dvec3 tv = o - p0;
    const double u = glm::dot(tv, pv) / det;
    const glm::dvec3 qv = glm::cross(tv, e1);
    const double v = glm::dot(d, qv) / det;
    if (u < 0.0 || v < 0.0 || u + v > 1.0) return false;
    t = glm::dot(e2, qv) / det;
    return t > 0.0;
}

}  // namespace

TEST(Mesh, LoadsTheModels) {
    struct Want {
        const char* file;
        std::size_t vertices, triangles;
    };
    for (const Want& w :
         {Want{"stanford-bunny.obj", 35947, 69451}, Want{"spot.obj", 2930, 5856}, Want{"cow.obj", 2903, 5804}}) {
        const auto m = load(w.file);
        EXPECT_EQ(m->positions.size(), w.vertices) << w.file;
        EXPECT_EQ(m->triangle_count(), w.triangles) << w.file;
        EXPECT_EQ(m->degenerate, 0u) << w.file;
        EXPECT_TRUE(m->normals.empty()) << w.file;  // none of them has normals
    }
}

// Each class of bad input: its message, and the OBJ file's line where there is one.
TEST(Mesh, BadInputSaysWhereAndWhat) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "rt_mesh_test";
    std::filesystem::create_directories(dir);
    auto write = [&](const char* name, const char* text) {
        const auto p = dir / name;
        std::ofstream(p) << text;
        return p.string();
    };
    auto error = [](const std::string& path) -> InputError {
        try {
            load_obj(path, {"scene.toml", 7, 3});
        } catch (const InputError& e) {
            return e;
        }
        ADD_FAILURE() << path << " loaded";
        return InputError({}, "");
    };
    {  // missing: at the scene's key
        const InputError e = error((dir / "missing.obj").string());
        EXPECT_EQ(e.loc().file, "scene.toml");
        EXPECT_EQ(e.loc().line, 7);
        EXPECT_NE(e.message().find("no such mesh file"), std::string::npos) << e.what();
    }
    {  // a folder
        const InputError e = error(dir.string());
        EXPECT_EQ(e.loc().line, 7);
        EXPECT_NE(e.message().find("folder"), std::string::npos) << e.what();
    }
    {  // an index out of range, with its line
        const std::string p = write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
        const InputError e = error(p);
        EXPECT_EQ(e.loc().file, p);
        EXPECT_EQ(e.loc().line, 5) << e.what();
        EXPECT_NE(e.message().find("vertex 9"), std::string::npos) << e.what();
    }
    {  // a non-numeric coordinate, with line and column
        const std::string p = write("nan.obj", "v 0 0 0\nv 1 abc 0\nv 0 1 0\nf 1 2 3\n");
        const InputError e = error(p);
        EXPECT_EQ(e.loc().line, 2) << e.what();
        EXPECT_EQ(e.loc().column, 5) << e.what();
        EXPECT_NE(e.message().find("'abc'"), std::string::npos) << e.what();
    }
    {  // too few coordinates, and a non-finite one
        EXPECT_EQ(error(write("short.obj", "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")).loc().line, 1);
        EXPECT_EQ(error(write("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n")).loc().line, 3);
    }
    {  // an unreadable face
        const InputError e = error(write("face.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n"));
        EXPECT_EQ(e.loc().line, 4) << e.what();
    }
    {  // no faces at all, and only degenerate ones
        EXPECT_NE(error(write("empty.obj", "v 0 0 0\nv 1 0 0\n")).message().find("no faces"), std::string::npos);
        EXPECT_NE(error(write("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")).message().find("zero area"),
                  std::string::npos);
    }
    {  // degenerate triangles dropped and counted; a quad triangulated
        const auto m =
            load_obj(write("mixed.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 2 0 0\nf 1 2 4 3\nf 1 2 5\n"), {"x"});
        EXPECT_EQ(m->triangle_count(), 2u);
        EXPECT_EQ(m->degenerate, 1u);
    }
    std::filesystem::remove_all(dir);
}

// What the number and index checks missed before (issue 21, item 7), each
// found on its own line: a quad whose index is out of range (tinyobjloader's
// triangulation dropped it silently: half the mesh, exit 0), "0e999" (strtod
// reads 0, tinyobjloader 0 x inf = NaN: a hole), lines with leading blanks
// and CR-only line endings (never checked), "0x10" (16 to strtod, 0 to the
// loader), relative indices past the start (reported as "vertex -3" for -7,
// on the file's last line), and faces of too few or too many vertices.
TEST(Mesh, BadFacesAndNumbersAreFoundOnTheirLine) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "rt_mesh_faces_test";
    std::filesystem::create_directories(dir);
    int n = 0;
    auto error = [&](const std::string& text) -> InputError {
        const std::string path = (dir / ("f" + std::to_string(n++) + ".obj")).string();
        std::ofstream(path, std::ios::binary) << text;
        try {
            const auto m = load_obj(path, {"scene.toml", 7, 3});
            ADD_FAILURE() << "loaded, " << m->triangle_count() << " triangles: " << text;
        } catch (const InputError& e) {
            EXPECT_EQ(e.loc().file, path) << e.what();
            return e;
        }
        return InputError({}, "");
    };
    const std::string quad = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n";
    {
        const InputError e = error(quad + "f 1 2 3\nf 1 2 4 9\nf 1 2 3\n");
        EXPECT_EQ(e.loc().line, 6) << e.what();
        EXPECT_NE(e.message().find("vertex 9, but the file has 4"), std::string::npos) << e.what();
    }
    {
        const InputError e = error(quad + "f 1 2 3 4 5 6 -9\n");  // relative, an n-gon
        EXPECT_EQ(e.loc().line, 5) << e.what();
        EXPECT_NE(e.message().find("'-9' names the 9th vertex back, but 4 are defined before this line"),
                  std::string::npos)
            << e.what();
    }
    {
        const InputError e =
            error("v 0 0 0\nf -1 -2 -3\nv 1 0 0\nv 0 1 0\n");  // relative to the vertices so far, not the file's
        EXPECT_EQ(e.loc().line, 2) << e.what();
        EXPECT_NE(e.message().find("'-2'"), std::string::npos) << e.what();
    }
    {
        const InputError e = error("v 0 0 0\nv 1 0e999 0\nv 0 1 0\nf 1 2 3\n");
        EXPECT_EQ(e.loc().line, 2) << e.what();
        EXPECT_NE(e.message().find("not finite"), std::string::npos) << e.what();
    }
    {
        const InputError e = error("v 0 0 0\n   \tv 1 abc 0\nv 0 1 0\nf 1 2 3\n");  // leading blanks
        EXPECT_EQ(e.loc().line, 2) << e.what();
        EXPECT_EQ(e.loc().column, 9) << e.what();
    }
    {
        const InputError e = error("v 0 0 0\rv 1 0 0\rv 0 1 0x10\rf 1 2 3\r");  // CR-only endings, hexadecimal
        EXPECT_EQ(e.loc().line, 3) << e.what();
        EXPECT_NE(e.message().find("'0x10' is not a decimal number"), std::string::npos) << e.what();
    }
    EXPECT_EQ(error(quad + "f 1 2\n").loc().line, 5);
    EXPECT_EQ(error(quad + "f 1 0 2\n").loc().line, 5);
    EXPECT_EQ(error(quad + "f 1 2.5 3\n").loc().line, 5);
    EXPECT_EQ(error(quad + "f 1 2//7 3\n").loc().line, 5);  // a normal the file lacks
    {
        std::string big;
        for (int i = 0; i < 1025; ++i)
            big += "v " + std::to_string(std::cos(i * 0.0061)) + " " + std::to_string(std::sin(i * 0.0061)) + " 0\n";
        big += "f";
        for (int i = 1; i <= 1025; ++i) {
            big += ' ';
            big += std::to_string(i);
        }
        const InputError e = error(big + "\n");
        EXPECT_EQ(e.loc().line, 1026) << e.what();
        EXPECT_NE(e.message().find("a face of 1025 vertices; at most 1024"), std::string::npos) << e.what();
    }
    // What loads: a quad, a pentagon, CR-only and CRLF endings, blanks before
    // keys, relative indices, an 'mtllib' that names nothing.
    {
        const std::string path = (dir / "good.obj").string();
        std::ofstream(path, std::ios::binary)
            << "mtllib no_such.mtl\r\n  v 0 0 0\rv 1 0 0\r\n\tv 1 1 0\nv 0 1 0\nv -1 0.5 0\n"
               "usemtl nothing\nf 1 2 3 4\nf -5 -4 -3 -2 -1\n";
        const auto m = load_obj(path, {"x"});
        EXPECT_EQ(m->triangle_count(), 5u);
        EXPECT_EQ(m->untriangulated, 0u);
    }
    std::filesystem::remove_all(dir);
}

// A raised cancel flag (a signal) stops a mesh's load and its BVH's build:
// before, neither polled it, and a 100,000-vertex polygon ran for 50 s past SIGTERM.
TEST(Mesh, LoadAndBuildStopOnTheCancelFlag) {
    std::atomic<bool> raised{true};
    EXPECT_THROW(load_obj(model("stanford-bunny.obj"), {"x"}, &raised), Cancelled);
    test::Loaded s = parse_scene(
        "[materials]\nm = {}\n[[mesh]]\nfile = \"" + model("spot.obj") + "\"\nmaterial = \"m\"\n", "t.toml");
    EXPECT_THROW(s.prepare(s.render, [](const char*, double) { throw Cancelled(); }), Cancelled);
}

// The same file placed many times is loaded once: 1,000 instances share one
// mesh and cost a transform each.
TEST(Mesh, InstancesShareOneMesh) {
    std::string toml =
        "[camera]\nposition = [0, 5, -20]\nlook_at = [0, 0, 0]\n[materials]\nm = { type = \"diffuse\" }\n";
    for (int i = 0; i < 1000; ++i)
        toml += "[[mesh]]\nfile = \"" + model("cow.obj") + "\"\nmaterial = \"m\"\nscale = 0.1\ntranslate = [" +
                std::to_string(i % 40) + ", 0, " + std::to_string(i / 40) + "]\n";
    test::Loaded s = parse_scene(toml, "herd.toml");
    s.prepare(s.render);
    ASSERT_EQ(s.meshes().size(), 1u);
    EXPECT_EQ(s.mesh_instances(), 1000u);
    const auto* first = dynamic_cast<const MeshInstance*>(s.objects()[0].get());
    ASSERT_NE(first, nullptr);
    EXPECT_EQ(first->shared_mesh().use_count(), 1000);
    std::printf("1,000 cows: one mesh of %.0f KB, %zu bytes per instance\n",
                double(s.meshes()[0]->memory_bytes()) / 1e3, sizeof(MeshInstance));
}

// Watertightness: rays aimed at the shared edges and vertices of closed
// meshes (an icosphere of 1,280 triangles, spot), from outside and from just
// inside, at scales 1e-4, 1 and 1e4 at the origin and at scales 1 and 1e4
// placed 1e4 from it, rotated. A ray counts where the triangles around the
// point all face it the same way (it must enter or leave the surface there,
// not graze a silhouette) and where, in double, it meets a triangle around
// the point (the edge's two, or any around its ends: near a vertex the
// float rays pass into the fan); it leaks when no triangle there reports a
// hit. Tested in the mesh's space, as MeshInstance tests them (the
// ray moved there by the instance). Ours leaks none; float Moller-Trumbore
// on the same rays leaks.
TEST(Mesh, WatertightOnSharedEdgesAndVertices) {
    // 20 groups: 10 million rays counted. Unoptimised builds, and the CI jobs
    // that rebuild the suite under sanitizers or other flags (RT_TEST_FEWER_RAYS
    // set by scripts/test.sh), run the same test on a twentieth of them.
#ifdef NDEBUG
    const bool all = std::getenv("RT_TEST_FEWER_RAYS") == nullptr;
#else
    const bool all = false;
#endif
    const int rays_per_group = all ? 510000 : 25500;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    long long counted = 0, ours_leaks = 0, naive_leaks = 0, misses_full = 0, full = 0;
    for (int which = 0; which < 2; ++which) {
        const std::shared_ptr<TriangleMesh> mesh = which == 0 ? icosphere(3) : load("spot.obj");
        mesh->build(BvhSettings{});
        // Edges to their two triangles, vertices to their fans.
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> edges;
        std::vector<std::vector<std::uint32_t>> fans(mesh->positions.size());
        for (std::uint32_t t = 0; t < mesh->triangle_count(); ++t)
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t a = mesh->indices[3 * t + std::uint32_t(k)],
                                    b = mesh->indices[3 * t + std::uint32_t(k + 1) % 3];
                edges[std::minmax(a, b)].push_back(t);
                fans[a].push_back(t);
            }
        std::vector<std::pair<std::uint32_t, std::uint32_t>> edge_list;
        for (const auto& [e, tris] : edges) {
            ASSERT_EQ(tris.size(), 2u) << mesh->path << " is not closed";
            edge_list.push_back(e);
        }
        for (auto [scale, far] : {std::pair{1e-4, 0.0}, std::pair{1.0, 0.0}, std::pair{1e4, 0.0}, std::pair{1.0, 1e4},
                                  std::pair{1e4, 1e4}}) {
            Placement place;
            place.scale = glm::dvec3(scale);
            place.rotate = {10, 20, 30};
            place.translate = {far, 0.3 * far, -0.2 * far};
            const MeshInstance inst(mesh, place, false, false);
            const glm::dmat3 L = place.linear(), N = glm::transpose(glm::inverse(L));
            for (int inside = 0; inside < 2; ++inside) {
                for (int i = 0; i < rays_per_group; ++i) {
                    // A point on an edge (3 in 4) or a vertex (1 in 4), and the triangles around it.
                    std::vector<std::uint32_t> around,
                        near;  // the triangles at the point; with their neighbours around its vertices
                    glm::dvec3 q;
                    if (i % 4 != 3) {
                        const auto& e = edge_list[std::size_t(u(rng) * double(edge_list.size())) % edge_list.size()];
                        const double s = u(rng);
                        q = dv(mesh->positions[e.first]) * (1.0 - s) + dv(mesh->positions[e.second]) * s;
                        around = edges[e];
                        near = fans[e.first];
                        near.insert(near.end(), fans[e.second].begin(), fans[e.second].end());
                    } else {
                        const std::size_t v = std::size_t(u(rng) * double(fans.size())) % fans.size();
                        q = dv(mesh->positions[v]);
                        around = fans[v];
                        near = around;
                    }
                    const glm::dvec3 qw = L * q + place.translate;
                    glm::dvec3 nw(0.0);
                    for (std::uint32_t t : around) {
                        const std::uint32_t* x = &mesh->indices[3 * t];
                        nw += glm::normalize(N * glm::cross(dv(mesh->positions[x[1]]) - dv(mesh->positions[x[0]]),
                                                            dv(mesh->positions[x[2]]) - dv(mesh->positions[x[0]])));
                    }
                    nw = glm::normalize(nw);
                    const glm::dvec3 jitter(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
                    // Just inside: 1e-4 of the size, or 64 ulps of the coordinates where that is more (1e4 out).
                    const double depth = std::max(1e-4 * scale, 64.0 * 0x1p-23 * (far + 1.2 * scale));
                    const glm::dvec3 from =
                        inside ? qw - nw * depth : qw + (nw * (0.5 + 2.5 * u(rng)) + jitter) * scale;
                    // Aimed from the rounded origin, so the ray passes the point within its direction's rounding.
                    const glm::vec3 origin = rounded(from);
                    const Ray ray{origin, rounded(glm::normalize(qw - dv(origin)))};
                    // Only rays that cross the surface there (every triangle around faces them the same way).
                    bool same = true;
                    int sign = 0;
                    for (std::uint32_t t : around) {
                        const std::uint32_t* x = &mesh->indices[3 * t];
                        const glm::dvec3 n =
                            glm::normalize(N * glm::cross(dv(mesh->positions[x[1]]) - dv(mesh->positions[x[0]]),
                                                          dv(mesh->positions[x[2]]) - dv(mesh->positions[x[0]])));
                        const double c = glm::dot(n, dv(ray.dir));
                        const int sg = c > 1e-3 ? 1 : c < -1e-3 ? -1 : 0;
                        if (sg == 0 || (sign != 0 && sg != sign)) same = false;
                        sign = sg;
                    }
                    if (!same) continue;
                    const Ray local = inst.to_object(ray);
                    const TriangleRay tr(local);
                    bool ours = false, naive = false, exact = false;
                    for (std::uint32_t t : near) {
                        const std::uint32_t* x = &mesh->indices[3 * t];
                        const glm::vec3 &a = mesh->positions[x[0]], &b = mesh->positions[x[1]],
                                        &c = mesh->positions[x[2]];
                        float th, uu, vv;
                        double td;
                        ours |= intersect_triangle(tr, a, b, c, INFINITY, th, uu, vv);
                        naive |= moller_trumbore(local, a, b, c, 0.0f, th);
                        exact |= double_hit(dv(local.origin), dv(local.dir), dv(a), dv(b), dv(c), td);
                    }
                    // Counted where this float ray meets those triangles in double.
                    if (!exact) continue;
                    ++counted;
                    ours_leaks += !ours;
                    naive_leaks += !naive;
                    // And through the whole instance (its BVH), every 16th ray: a hit at the point or before it.
                    if (i % 16 == 0) {
                        ++full;
                        Hit h;
                        const double want = glm::length(qw - dv(ray.origin));
                        // Within 1e-3 of the size past the point (its rounding over a
                        // grazing angle moves t; the far side is at least 2e-3 away).
                        if (!inst.intersect(ray, h) || double(h.t) > want + 1e-3 * scale) ++misses_full;
                    }
                }
            }
        }
    }
    std::printf(
        "watertight: %lld rays at shared edges and vertices; passed through: ours %lld, float Moller-Trumbore %lld; "
        "through the whole instance: %lld of %lld missed\n",
        counted, ours_leaks, naive_leaks, misses_full, full);
    if (all) {
        EXPECT_GE(counted, 10'000'000);
    }
    EXPECT_EQ(ours_leaks, 0);
    EXPECT_EQ(misses_full, 0);
    EXPECT_GT(naive_leaks, 0);
}

// The bunny at its real size (0.16 units): rays from all around at points
// inside its triangles (every barycentric above 1e-3, where the exact answer
// is a hit) find a hit no farther than that point (a nearer part may block
// it). Moller-Trumbore with an absolute determinant threshold, as many
// libraries write it, loses some there: the determinants of its 1e-3-unit
// triangles are about 1e-6.
TEST(Mesh, NoHitLostOnTheBunnyAtItsRealSize) {
    const auto mesh = load("stanford-bunny.obj");
    mesh->build(BvhSettings{});
    const MeshInstance inst(mesh, Placement{}, false, false);
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const glm::dvec3 centre(-0.017, 0.11, 0.0);
    int lost = 0, naive_lost = 0;
    const int n =
        std::getenv("RT_TEST_FEWER_RAYS") ? 20000 : 200000;  // fewer in the sanitizer and flag jobs (scripts/test.sh)
    for (int i = 0; i < n; ++i) {
        const std::uint32_t t =
            std::uint32_t(u(rng) * double(mesh->triangle_count())) % std::uint32_t(mesh->triangle_count());
        const std::uint32_t* x = &mesh->indices[3 * t];
        double b1 = u(rng), b2 = u(rng);
        if (b1 + b2 > 1.0) {
            b1 = 1.0 - b1;
            b2 = 1.0 - b2;
        }
        if (std::min({b1, b2, 1.0 - b1 - b2}) < 1e-3) {
            --i;
            continue;
        }
        const glm::dvec3 p0 = dv(mesh->positions[x[0]]), p1 = dv(mesh->positions[x[1]]), p2 = dv(mesh->positions[x[2]]);
        const glm::dvec3 q = p0 * (1.0 - b1 - b2) + p1 * b1 + p2 * b2;
        const glm::dvec3 dir = glm::normalize(glm::dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
        const glm::dvec3 from = centre + 0.5 * dir;
        const glm::vec3 origin = rounded(from);
        const Ray ray{origin, rounded(glm::normalize(q - dv(origin)))};
        // The reference: this float ray against the aimed triangle in double.
        double want;
        if (!double_hit(dv(ray.origin), dv(ray.dir), p0, p1, p2, want)) {
            --i;
            continue;
        }
        Hit h;
        // Found: a hit no farther than the reference's (its t within 1e-4: grazing hits carry the
        // edge functions' rounding into t, 2.5e-6 of it seen).
        const bool ok = inst.intersect(ray, h) && double(h.t) <= want * (1.0 + 1e-4);
        if (!ok && lost < 4) {
            const TriangleRay tr(inst.to_object(ray));
            float tt = -1, uu, vv;
            const bool alone = intersect_triangle(tr, mesh->positions[x[0]], mesh->positions[x[1]],
                                                  mesh->positions[x[2]], INFINITY, tt, uu, vv);
            std::printf("lost: alone %d t %.9g want %.9g inst %.9g prim %u (aimed %u) b %g %g o %a %a %a d %a %a %a\n",
                        int(alone), double(tt), want, double(h.t), h.prim, t, b1, b2, ray.origin.x, ray.origin.y,
                        ray.origin.z, ray.dir.x, ray.dir.y, ray.dir.z);
        }
        lost += !ok;
        float tn;
        naive_lost +=
            !moller_trumbore(ray, mesh->positions[x[0]], mesh->positions[x[1]], mesh->positions[x[2]], 1e-6f, tn);
    }
    std::printf("bunny at its real size: %d of %d hits lost by ours, %d by Moller-Trumbore with |det| > 1e-6\n", lost,
                n, naive_lost);
    EXPECT_EQ(lost, 0);
    EXPECT_GT(naive_lost, n / 100);  // (125,809 of 200,000 here)
}

// A mirroring placement (scale [-1, 1, 1]) reverses the world winding but not
// the outside: a ray from outside hits the front, the normal faces it, and
// the mirrored icosphere (symmetric in x) renders as the unmirrored one.
TEST(Mesh, MirroringKeepsTheOutside) {
    const auto mesh = icosphere(2);
    Placement mirrored;
    mirrored.scale = {-1.0, 1.0, 1.0};
    MeshInstance a(mesh, Placement{}, false, false), b(mesh, mirrored, false, false);
    a.prepare(BvhSettings{});
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> u(-1, 1);
    for (int i = 0; i < 1000; ++i) {
        const glm::vec3 from = glm::normalize(glm::vec3(u(rng), u(rng), u(rng))) * 4.0f;
        const Ray ray{from, glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) * 0.5f - from)};
        for (const MeshInstance* m : {&a, &b}) {
            Hit h;
            ASSERT_TRUE(m->intersect(ray, h));
            const SurfacePoint sp = m->surface(ray, h);
            EXPECT_TRUE(sp.front);
            EXPECT_LT(glm::dot(sp.n, ray.dir), 0.0f);
            EXPECT_GT(glm::dot(sp.n, sp.p), 0.9f);  // outward on a unit sphere
        }
        // Inside, the ray meets the back.
        Hit h;
        const Ray in{glm::vec3(0.0f), glm::normalize(from)};
        ASSERT_TRUE(b.intersect(in, h));
        EXPECT_FALSE(b.surface(in, h).front);
    }
}

// Every structure and builder gives the same bits on the mesh scenes (the
// mesh's own BVH is built by the same builder as the scene's).
TEST(Mesh, EveryStructureAndBuilderGivesTheSameBits) {
    for (const char* name : {"scenes/bunny.toml", "scenes/herd.toml"}) {
        test::Loaded s = load_scene(test::source_path(name));
        SceneSettings rs = test::sized(s.render, 48, 27, 2);
        rs.threads = 1;
        rs.structure = Structure::None;
        s.prepare(rs);
        const RenderResult ref = render(s, rs);
        double sum = 0;
        for (const glm::vec3& p : ref.image.pixels) {
            ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
            sum += p.x + p.y + p.z;
        }
        EXPECT_GT(sum, 1.0) << name;
        for (Structure mode : {Structure::Bvh, Structure::Mix})
            for (BvhBuilder b : {BvhBuilder::Median, BvhBuilder::Sah}) {
                SceneSettings other = rs;
                other.structure = mode;
                other.bvh.builder = b;
                other.threads = 2;
                other.tile = 7;
                s.prepare(other);
                const RenderResult r = render(s, other);
                EXPECT_EQ(std::memcmp(ref.image.pixels.data(), r.image.pixels.data(),
                                      ref.image.pixels.size() * sizeof(glm::vec3)),
                          0)
                    << name << ": " << int(mode) << " " << int(b);
            }
    }
}

// [[mesh]] in a scene file: a missing OBJ is reported at the scene's 'file'
// key, a zero scale at 'scale', an unknown key by name; relative paths are
// the scene file's folder's.
TEST(Mesh, SceneEntriesSayWhatIsWrong) {
    const std::string head = "[materials]\nm = { type = \"diffuse\" }\n";
    auto error = [&](const std::string& entry) -> InputError {
        try {
            parse_scene(head + entry, test::source_path("scenes/x.toml"));
        } catch (const InputError& e) {
            return e;
        }
        ADD_FAILURE() << entry;
        return InputError({}, "");
    };
    {
        const InputError e = error("[[mesh]]\nmaterial = \"m\"\nfile = \"models/nothing.obj\"\n");
        EXPECT_EQ(e.loc().line, 5);
        EXPECT_NE(e.message().find("no such mesh file"), std::string::npos) << e.what();
    }
    {
        const InputError e = error("[[mesh]]\nfile = \"models/cow.obj\"\nmaterial = \"m\"\nscale = [1, 0, 1]\n");
        EXPECT_EQ(e.loc().line, 6);
        EXPECT_NE(e.message().find("non-zero"), std::string::npos) << e.what();
    }
    EXPECT_NE(error("[[mesh]]\nfile = \"models/cow.obj\"\nmaterial = \"m\"\nscael = 2\n")
                  .message()
                  .find("unknown key 'scael'"),
              std::string::npos);
    EXPECT_NE(error("[[mesh]]\nfile = \"models/cow.obj\"\nmaterial = \"nope\"\n").message().find("nope"),
              std::string::npos);
    // Resolved against scenes/, the folder of the (nominal) scene file.
    const test::Loaded s = parse_scene(head + "[[mesh]]\nfile = \"models/cow.obj\"\nmaterial = \"m\"\nscale = -2\n",
                                       test::source_path("scenes/x.toml"));
    ASSERT_EQ(s.meshes().size(), 1u);
    EXPECT_EQ(s.meshes()[0]->triangle_count(), 5804u);
}

// The mesh's BVH gives, bit for bit, the hit a brute-force loop over every
// triangle gives (closest, ties to the lower triangle number): distance,
// triangle and barycentrics, and the same any-hit answers, on rays from all
// around and grazing ones.
TEST(Mesh, BvhEqualsBruteForceBitForBit) {
    std::mt19937 rng(12);
    std::uniform_real_distribution<float> u(-1, 1);
    for (const auto& mesh : {icosphere(3), load("spot.obj")}) {
        mesh->build(BvhSettings{});
        const MeshInstance inst(mesh, Placement{}, false, false);
        int hits = 0;
        const int rays = std::getenv("RT_TEST_FEWER_RAYS") ? 1000 : 4000;
        for (int i = 0; i < rays; ++i) {
            const glm::vec3 from = glm::normalize(glm::vec3(u(rng), u(rng), u(rng))) * 3.0f;
            const glm::vec3 to = glm::vec3(u(rng), u(rng), u(rng)) * (i % 2 ? 0.3f : 1.2f);
            const Ray ray{from, glm::normalize(to - from)};
            const float tmax = i % 3 == 0 ? 3.0f : INFINITY;
            // Brute force, one at a time.
            const TriangleRay tr(ray);
            float bt = tmax, bu = 0, bv = 0;
            std::uint32_t bp = UINT32_MAX;
            for (std::uint32_t t = 0; t < mesh->triangle_count(); ++t) {
                const std::uint32_t* x = &mesh->indices[3 * t];
                float th, uu, vv;
                if (intersect_triangle(tr, mesh->positions[x[0]], mesh->positions[x[1]], mesh->positions[x[2]],
                                       bp == UINT32_MAX ? bt : std::nextafter(bt, INFINITY), th, uu, vv) &&
                    (th < bt || t < bp)) {
                    bt = th;
                    bu = uu;
                    bv = vv;
                    bp = t;
                }
            }
            Hit h;
            h.t = tmax;
            const bool found = inst.intersect(ray, h);
            ASSERT_EQ(found, bp != UINT32_MAX) << i;
            EXPECT_EQ(inst.occluded(ray, tmax), found) << i;
            if (!found) continue;
            ++hits;
            EXPECT_EQ(std::memcmp(&h.t, &bt, sizeof(float)), 0) << i;
            EXPECT_EQ(h.prim, bp) << i;
            EXPECT_EQ(std::memcmp(&h.u, &bu, sizeof(float)), 0) << i;
            EXPECT_EQ(std::memcmp(&h.v, &bv, sizeof(float)), 0) << i;
        }
        EXPECT_GT(hits, rays / 4) << mesh->path;
    }
}
