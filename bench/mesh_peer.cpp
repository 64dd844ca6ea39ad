// rtmeshpeer: triangle meshes, ours beside Embree 3, in one process. The
// same camera rays through our mesh (a MeshInstance: the ray moved into the
// mesh's space, its BVH, watertight triangles) and through Embree's triangle
// geometry of the same triangles placed in the world (RTC_BUILD_QUALITY_MEDIUM,
// its default, rtcIntersect1), on 1 thread and on 2; both builds on 1 thread
// and on 2; memory per triangle (ours: the mesh's
// own arrays and BVH; Embree's: what its memory monitor counts during the
// build). Checks that the hits agree.
//
//   rtmeshpeer [--model bunny|sphere] [--triangles N] [--camera scene|framed]
//              [--width W] [--height H] [--spp S] [--runs R] [--csv FILE]
//
// bunny: scenes/bunny.toml's bunny as placed there, with that scene's camera
// or one framing the bunny; sphere: a UV sphere of about N triangles
// (default 1,000,000), framed. Times are medians of R runs (default 3).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <CLI/CLI.hpp>
#include <glm/geometric.hpp>

#include "base/error.h"
#include "geometry/mesh.h"
#include "io/scene_loader.h"
#include "options.h"
#include "peer_threads.h"
#include "render/render.h"
#include "report.h"
#include "scene/camera.h"

using namespace rt;
using rt::bench::parallel;
using rt::bench::set_ftz;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// A UV sphere of radius 1 with about n triangles (slices = 2 stacks).
std::shared_ptr<TriangleMesh> uv_sphere(std::size_t n) {
    auto m = std::make_shared<TriangleMesh>();
    const int stacks = std::max(2, int(std::lround(std::sqrt(double(n) / 4.0)))), slices = 2 * stacks;
    m->path = "uv sphere";
    m->positions.push_back({0, 1, 0});
    for (int i = 1; i < stacks; ++i) {
        const double th = std::numbers::pi * i / stacks;
        for (int j = 0; j < slices; ++j) {
            const double ph = 2.0 * std::numbers::pi * j / slices;
            m->positions.push_back(glm::vec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)));
        }
    }
    m->positions.push_back({0, -1, 0});
    const auto ring = [&](int i, int j) { return std::uint32_t(1 + (i - 1) * slices + (j % slices)); };
    const std::uint32_t bottom = std::uint32_t(m->positions.size() - 1);
    for (int j = 0; j < slices; ++j) m->indices.insert(m->indices.end(), {0, ring(1, j + 1), ring(1, j)});
    for (int i = 1; i + 1 < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            m->indices.insert(m->indices.end(), {ring(i, j), ring(i, j + 1), ring(i + 1, j)});
            m->indices.insert(m->indices.end(), {ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j)});
        }
    for (int j = 0; j < slices; ++j)
        m->indices.insert(m->indices.end(), {bottom, ring(stacks - 1, j), ring(stacks - 1, j + 1)});
    return m;
}

// The model name with its family and model numbers ("AMD EPYC (family 25,
// model 1)"): machines here share a model name across generations.
std::string cpu_model() {
    std::ifstream in("/proc/cpuinfo");
    std::string line, name = "unknown", family, model;
    auto value = [&] { return line.substr(line.find(':') + 2); };
    while (std::getline(in, line) && (name == "unknown" || family.empty() || model.empty())) {
        if (line.rfind("model name", 0) == 0)
            name = value();
        else if (line.rfind("cpu family", 0) == 0)
            family = value();
        else if (line.rfind("model\t", 0) == 0)
            model = value();
    }
    return family.empty() || model.empty() ? name : name + " (family " + family + ", model " + model + ")";
}

std::size_t embree_bytes = 0;
bool monitor(void*, ssize_t bytes, bool) {
    embree_bytes = std::size_t(std::max<ssize_t>(0, ssize_t(embree_bytes) + bytes));
    return true;
}

}  // namespace

int main(int argc, char** argv) try {
    CLI::App cli{"rtmeshpeer: a triangle mesh, ours beside Embree 3: camera rays on 1 and 2 threads, build, memory"};
    std::string model = "bunny", camera_mode = "framed", csv_path;
    std::size_t triangles = 1000000;
    int width = 1000, height = 1000, spp = 8, runs = 3;
    cli.add_option("--model", model, "bunny (scenes/bunny.toml's) or sphere (default bunny)")
        ->check(CLI::IsMember({"bunny", "sphere"}));
    cli.add_option("--triangles", triangles, "sphere: about this many triangles (default 1,000,000)")
        ->check(CLI::Range(8, 100000000));
    cli.add_option("--camera", camera_mode, "scene (bunny.toml's) or framed (the model filling the frame; default)")
        ->check(CLI::IsMember({"scene", "framed"}));
    cli.add_option("--width", width, "default 1000")->check(CLI::Range(1, 16384));
    cli.add_option("--height", height, "default 1000")->check(CLI::Range(1, 16384));
    cli.add_option("--spp", spp, "camera rays per pixel (default 8)")->check(CLI::Range(1, 1024));
    cli.add_option("--runs", runs, "timed runs per figure, the median reported (default 3)")->check(CLI::Range(1, 100));
    cli.add_option("--csv", csv_path, "append the figures to this CSV file");
    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return cli.exit(e);
    }
    set_ftz();

    // The mesh and its placement, and the camera.
    SceneFile file = load_scene(rt::app::resolve_scene("bunny", argv[0]));
    Scene& scene = file.scene;
    SceneSettings& settings = file.render;
    const MeshInstance* placed = nullptr;
    for (const auto& o : scene.objects())
        if (const auto* m = dynamic_cast<const MeshInstance*>(o.get());
            m && m->mesh().path.find("bunny") != std::string::npos)
            placed = m;
    if (!placed) throw std::runtime_error("scenes/bunny.toml has no bunny");
    std::shared_ptr<TriangleMesh> mesh;
    Placement place;
    if (model == "bunny") {
        mesh = std::make_shared<TriangleMesh>(placed->mesh());  // a copy of the arrays; built below
        place.scale = glm::dvec3(10.0);
        place.rotate = {0.0, 200.0, 0.0};
        place.translate = {-0.85, -0.33, 0.1};  // as scenes/bunny.toml places it
    } else {
        mesh = uv_sphere(triangles);
    }
    MeshInstance ours(mesh, place, false, false);
    const Aabb box = [&] {
        MeshInstance probe(mesh, place, false, false);
        return probe.bounds();
    }();
    CameraSettings cs = scene.camera;
    if (camera_mode == "framed" || model == "sphere") {
        const glm::vec3 c = 0.5f * (box.lo + box.hi);
        const float size = glm::length(box.hi - box.lo);
        cs.projection = Projection::Perspective;
        cs.fov = 40.0f;
        cs.look_at = c;
        cs.position = c + glm::vec3(0.0f, 0.1f * size, -0.95f * size);
        cs.up = {0.0f, 1.0f, 0.0f};
    }
    SceneSettings rs = settings;
    rs.width = width;
    rs.height = height;
    rs.spp = spp;
    const Camera camera(cs, width, height);
    std::vector<Ray> rays;
    rays.reserve(std::size_t(width) * std::size_t(height) * std::size_t(spp));
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int s = 0; s < spp; ++s) rays.push_back(camera_ray(rs, camera, x, y, s));

    // Builds: ours and Embree, each on 1 and on 2 threads.
    std::vector<double> ours_build, ours2_build, e1_build, e2_build;
    for (int r = 0; r < runs; ++r)
        for (int threads : {1, 2}) {
            auto copy = std::make_shared<TriangleMesh>(*mesh);
            BvhSettings config;
            config.threads = threads;
            const auto t0 = Clock::now();
            copy->build(config);
            (threads == 1 ? ours_build : ours2_build)
                .push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        }
    ours.prepare(BvhSettings{});
    // The world-space triangles for Embree, placed in double as ours are.
    const glm::dmat3 L = place.linear();
    std::vector<float> vertices;
    vertices.reserve(mesh->positions.size() * 3);
    for (const glm::vec3& p : mesh->positions) {
        const glm::dvec3 w = L * glm::dvec3(p) + place.translate;
        vertices.insert(vertices.end(), {float(w.x), float(w.y), float(w.z)});
    }
    auto build = [&](RTCDevice device, double& ms) {
        const auto t0 = Clock::now();
        RTCScene es = rtcNewScene(device);
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh->positions.size()));
        std::copy(vertices.begin(), vertices.end(), vb);
        auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                  3 * sizeof(unsigned), mesh->triangle_count()));
        std::copy(mesh->indices.begin(), mesh->indices.end(), ib);
        rtcCommitGeometry(g);
        rtcAttachGeometry(es, g);
        rtcReleaseGeometry(g);
        rtcCommitScene(es);
        ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        return es;
    };
    RTCDevice device1 = rtcNewDevice("threads=1"), device2 = rtcNewDevice("threads=2");
    rtcSetDeviceMemoryMonitorFunction(device1, monitor, nullptr);
    std::size_t embree_scene_bytes = 0;
    for (int r = 0; r < runs; ++r) {
        double ms;
        embree_bytes = 0;
        RTCScene es = build(device1, ms);
        embree_scene_bytes = embree_bytes;
        e1_build.push_back(ms);
        rtcReleaseScene(es);
        RTCScene es2 = build(device2, ms);
        e2_build.push_back(ms);
        rtcReleaseScene(es2);
    }
    double unused;
    RTCScene escene = build(device2, unused);

    // The hits, and whether they agree (hit or miss, and t within 1e-4 of it).
    std::vector<float> t_ours(rays.size()), t_embree(rays.size());
    auto trace_ours = [&](std::size_t i) {
        Hit h;
        t_ours[i] = ours.intersect(rays[i], h) ? h.t : INFINITY;
    };
    auto trace_embree = [&](std::size_t i) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRayHit rh{};
        const Ray& r = rays[i];
        rh.ray = {r.origin.x, r.origin.y, r.origin.z, 0.0f,        r.dir.x, r.dir.y,
                  r.dir.z,    0.0f,       INFINITY,   0xffffffffu, 0,       0};
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(escene, &ctx, &rh);
        t_embree[i] = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID ? rh.ray.tfar : INFINITY;
    };
    struct Row {
        int threads;
        double ours_mrays, embree_mrays;
    };
    std::vector<Row> rows;
    for (int threads : {1, 2}) {
        std::vector<double> a, b;
        for (int r = 0; r < runs; ++r) {
            a.push_back(parallel(rays.size(), threads, trace_ours));
            b.push_back(parallel(rays.size(), threads, trace_embree));
        }
        rows.push_back({threads, double(rays.size()) / median(a) / 1e6, double(rays.size()) / median(b) / 1e6});
    }
    std::size_t hits = 0, disagree = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        hits += t_ours[i] < INFINITY;
        const bool a = t_ours[i] < INFINITY, b = t_embree[i] < INFINITY;
        if (a != b || (a && std::fabs(t_ours[i] - t_embree[i]) > 1e-4f * t_embree[i])) ++disagree;
    }
    rtcReleaseScene(escene);
    rtcReleaseDevice(device1);
    rtcReleaseDevice(device2);

    const std::size_t n = mesh->triangle_count();
    const std::string cpu = cpu_model();
    std::printf(
        "%s, %zu triangles, %s camera, %d x %d, %d spp: %zu rays, %.1f %% hit the mesh; %zu disagree (hit or miss, or "
        "t by 1e-4)\n",
        model.c_str(), n, model == "sphere" ? "framed" : camera_mode.c_str(), width, height, spp, rays.size(),
        100.0 * double(hits) / double(rays.size()), disagree);
    std::printf("CPU %s; ours compiled for %s; medians of %d runs\n", cpu.c_str(), rt::app::instruction_set(), runs);
    std::printf("%-28s %12s %12s %8s\n", "", "ours", "Embree 3", "ratio");
    for (const Row& r : rows)
        std::printf(
            "%-28s %12.2f %12.2f %8.2f\n",
            (std::string("Mrays/s, ") + std::to_string(r.threads) + " thread" + (r.threads > 1 ? "s" : "")).c_str(),
            r.ours_mrays, r.embree_mrays, r.ours_mrays / r.embree_mrays);
    std::printf("%-28s %12.1f %12.1f %8.2f\n", "build ms, 1 thread", median(ours_build), median(e1_build),
                median(ours_build) / median(e1_build));
    std::printf("%-28s %12.1f %12.1f %8.2f\n", "build ms, 2 threads", median(ours2_build), median(e2_build),
                median(ours2_build) / median(e2_build));
    std::printf("%-28s %12.1f %12.1f %8.2f\n", "bytes per triangle", double(mesh->memory_bytes()) / double(n),
                double(embree_scene_bytes) / double(n), double(mesh->memory_bytes()) / double(embree_scene_bytes));
    if (!csv_path.empty()) {
        const bool fresh = !std::ifstream(csv_path).good();
        std::ofstream out(csv_path, std::ios::app);
        if (fresh)
            out << "model,triangles,camera,width,height,spp,threads,ours_mrays,embree_mrays,ours_build_ms,embree_build_"
                   "ms,"
                   "ours_bytes,embree_bytes,disagree,cpu,isa\n";
        for (const Row& r : rows)
            out << model << ',' << n << ',' << (model == "sphere" ? "framed" : camera_mode) << ',' << width << ','
                << height << ',' << spp << ',' << r.threads << ',' << r.ours_mrays << ',' << r.embree_mrays << ','
                << median(r.threads == 1 ? ours_build : ours2_build) << ','
                << median(r.threads == 1 ? e1_build : e2_build) << ',' << mesh->memory_bytes() << ','
                << embree_scene_bytes << ',' << disagree << ",\"" << cpu << "\"," << rt::app::instruction_set() << '\n';
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "rtmeshpeer: %s\n", e.what());
    return 1;
}
