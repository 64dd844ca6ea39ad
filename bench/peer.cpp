// rtpeer: the same rays through our structure and through Embree 3, in one
// process. Records the rays of a render of the scene (camera rays alone, and
// the whole mix of camera, shadow and reflection rays), traces each set with
// both on 1 thread and on all, checks that hits agree, and prints Mrays/s.
//
//   rtpeer [SCENE] [--spheres N] [--width W] [--height H] [--spp S]
//          [--structure none|bvh|mix] [--bvh median|sah] [--csv FILE]   (rtpeer --help)
//
// Embree gets the scene's spheres as its built-in RTC_GEOMETRY_TYPE_SPHERE_POINT
// (float precision; scenes with other objects are refused). Both run the
// single-ray API (rtcIntersect1 / rtcOccluded1 against Scene::intersect /
// Scene::occluded), one ray at a time, with flush-to-zero set as Embree asks.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <CLI/CLI.hpp>

#include "error.h"
#include "options.h"
#include "names.h"
#include "render.h"
#include "sphere_set.h"
#include "scene_loader.h"
#include "sphere.h"

using namespace rt;
using Clock = std::chrono::steady_clock;

namespace {

struct Result {
    bool hit;
    float t;
    std::uint32_t id;  // sphere index (object index for ours, primID for Embree; the same numbering)
};

void set_ftz() {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

// Runs f(i) for i in [0, n) on `threads` threads; returns seconds.
template <class F>
double parallel(std::size_t n, int threads, F f) {
    const auto t0 = Clock::now();
    std::vector<std::thread> pool;
    for (int k = 0; k < threads; ++k)
        pool.emplace_back([&, k] {
            set_ftz();
            const std::size_t a = n * std::size_t(k) / std::size_t(threads), b = n * std::size_t(k + 1) / std::size_t(threads);
            for (std::size_t i = a; i < b; ++i) f(i);
        });
    for (auto& t : pool) t.join();
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) try {
    CLI::App cli{"rtpeer: the same rays through our structure and through Embree 3, on 1 thread and on all;\n"
                 "checks that the hits agree and prints Mrays/s. SCENE as raytracer finds it (default: original)."};
    std::string scene_name = "original", mode = "mix", builder = "sah", csv_path;
    std::optional<int> sphere_count, width, height, spp;
    cli.add_option("scene", scene_name, "scene file, or the name of one in scenes/ (default: original)");
    cli.add_option("--spheres", sphere_count, "count of the scene's random spheres")->check(CLI::Range(0, max_random_spheres));
    cli.add_option("--width", width, "image width in pixels")->check(CLI::Range(1, 16384));
    cli.add_option("--height", height, "image height in pixels")->check(CLI::Range(1, 16384));
    cli.add_option("--spp", spp, "samples per pixel")->check(CLI::Range(1, 65536));
    cli.add_option("--structure", mode, "our structure: " + name_list<Structure>() + " (default mix)")
        ->check(CLI::IsMember(all_names<Structure>()));
    cli.add_option("--bvh", builder, "our builder: " + name_list<BvhBuilder>() + " (default sah)")
        ->check(CLI::IsMember(all_names<BvhBuilder>()));
    cli.add_option("--csv", csv_path, "also write the figures to this CSV file");
    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return cli.exit(e);  // --help: usage, exit 0; a bad or unknown option: its message, non-zero
    }
    const std::string scene_path = rt::app::resolve_scene(scene_name, argv[0]);
    Scene scene = load_scene(scene_path);
    if (sphere_count)
        for (auto& g : scene.random_spheres) g.count = *sphere_count;
    if (width) scene.render.width = *width;
    if (height) scene.render.height = *height;
    if (spp) scene.render.spp = *spp;
    scene.render.structure = from_name<Structure>(mode).value();  // IsMember admitted only the table's names
    scene.render.bvh.builder = from_name<BvhBuilder>(builder).value();
    scene.render.threads = 1;
    set_ftz();
    scene.prepare(scene.render);
    const double our_build_ms = scene.build_ms();

    // The rays: camera rays generated as the renderer does, and every query of a real render.
    const Camera camera(scene.camera, scene.render.width, scene.render.height);
    std::vector<LoggedRay> camera_rays, all_rays;
    for (int y = 0; y < scene.render.height; ++y)
        for (int x = 0; x < scene.render.width; ++x)
            for (int s = 0; s < scene.render.spp; ++s) camera_rays.push_back({camera_ray(scene.render, camera, x, y, s), INFINITY, false});
    all_rays.reserve(camera_rays.size() * 4);
    scene.log_rays(&all_rays);
    render(scene, scene.render);
    scene.log_rays(nullptr);

    // Embree: the same spheres, by object index.
    // A sphere set's spheres follow one another: (object, prim) maps to first[object] + prim.
    std::vector<float> spheres;
    std::vector<std::uint32_t> first;
    for (const auto& o : scene.objects()) {
        first.push_back(std::uint32_t(spheres.size() / 4));
        if (const auto* s = dynamic_cast<const Sphere*>(o.get())) {
            spheres.insert(spheres.end(), {s->center.x, s->center.y, s->center.z, s->radius});
        } else if (const auto* set = dynamic_cast<const SphereSet*>(o.get())) {
            for (const glm::vec3& c : set->centers) spheres.insert(spheres.end(), {c.x, c.y, c.z, set->radius});
        } else {
            throw std::runtime_error("rtpeer compares sphere scenes only");
        }
    }
    RTCDevice device = rtcNewDevice(nullptr);
    const auto eb0 = Clock::now();
    RTCScene escene = rtcNewScene(device);
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), spheres.size() / 4));
    std::copy(spheres.begin(), spheres.end(), vb);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(escene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(escene);
    const double embree_build_ms = std::chrono::duration<double, std::milli>(Clock::now() - eb0).count();

    auto ours = [&](const LoggedRay& r, Result& out) {
        RayStats st;
        if (r.shadow) {
            out = {scene.occluded(r.ray, r.tmax, st), 0.0f, 0};
        } else {
            Hit h;
            h.t = r.tmax;
            const bool hit = scene.intersect(r.ray, h, st);
            out = {hit, h.t, hit ? first[h.object] + h.prim : 0};
        }
    };
    auto embree = [&](const LoggedRay& r, Result& out) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        if (r.shadow) {
            RTCRay ray{r.ray.origin.x, r.ray.origin.y, r.ray.origin.z, 0.0f, r.ray.dir.x, r.ray.dir.y, r.ray.dir.z, 0.0f,
                       r.tmax, 0xffffffffu, 0, 0};
            rtcOccluded1(escene, &ctx, &ray);
            out = {ray.tfar < 0.0f, 0.0f, 0};
        } else {
            RTCRayHit rh{};
            rh.ray = {r.ray.origin.x, r.ray.origin.y, r.ray.origin.z, 0.0f, r.ray.dir.x, r.ray.dir.y, r.ray.dir.z, 0.0f,
                      r.tmax, 0xffffffffu, 0, 0};
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(escene, &ctx, &rh);
            out = {rh.hit.geomID != RTC_INVALID_GEOMETRY_ID, rh.ray.tfar, rh.hit.primID};
        }
    };

    const int all_threads = int(std::max(1u, std::thread::hardware_concurrency()));
    std::FILE* csv = nullptr;
    if (const std::string& path = csv_path; !path.empty()) {
        const bool fresh = !std::ifstream(path).good();
        csv = std::fopen(path.c_str(), "a");
        if (fresh && csv)
            std::fprintf(csv, "n,structure,builder,rays_kind,rays,threads,ours_mrays,embree_mrays,ratio,disagree_hit,disagree_object,"
                              "max_rel_t_diff,our_build_ms,embree_build_ms\n");
    }
    std::printf("scene %s: %zu spheres; our build %.3f ms (%s/%s), Embree build %.3f ms\n", scene_path.c_str(), spheres.size() / 4,
                our_build_ms, mode.c_str(), builder.c_str(), embree_build_ms);
    for (auto* set : {&camera_rays, &all_rays}) {
        const char* kind = set == &camera_rays ? "camera" : "all";
        std::vector<Result> a(set->size()), b(set->size());
        for (int threads : {1, all_threads}) {
            // Best of two runs each, alternating, to damp the noise of a shared machine.
            double ta = 1e30, tb = 1e30;
            for (int rep = 0; rep < 2; ++rep) {
                ta = std::min(ta, parallel(set->size(), threads, [&](std::size_t i) { ours((*set)[i], a[i]); }));
                tb = std::min(tb, parallel(set->size(), threads, [&](std::size_t i) { embree((*set)[i], b[i]); }));
            }
            std::size_t bad_hit = 0, bad_obj = 0, only_ours = 0;
            double max_rel = 0.0;
            for (std::size_t i = 0; i < set->size(); ++i) {
                if (a[i].hit != b[i].hit) {
                    ++bad_hit;
                    only_ours += a[i].hit;
                    continue;
                }
                if (!a[i].hit || (*set)[i].shadow) continue;
                if (a[i].id != b[i].id) ++bad_obj;
                else max_rel = std::max(max_rel, double(std::abs(a[i].t - b[i].t) / a[i].t));
            }
            // Where Embree alone sees a blocker: its closest hit along that shadow ray.
            std::size_t self_hits = 0;
            for (std::size_t i = 0; i < set->size(); ++i) {
                if (!(*set)[i].shadow || a[i].hit || !b[i].hit) continue;
                Result c;
                embree({(*set)[i].ray, (*set)[i].tmax, false}, c);
                self_hits += c.hit && c.t < 1.0f && spheres[4 * std::size_t(c.id) + 3] >= 1e4f;
            }
            if (self_hits) std::printf("       (%zu of Embree's extra blockers are huge spheres less than 1 unit from the ray's origin)\n", self_hits);
            const double ma = double(set->size()) / ta / 1e6, mb = double(set->size()) / tb / 1e6;
            std::printf("%-6s rays %9zu, %d thread%s: ours %7.2f Mrays/s, Embree %7.2f Mrays/s, ours/Embree %.2f; "
                        "disagree: %zu hit/miss (%zu hit by ours only), %zu object, max relative t difference %.1e\n",
                        kind, set->size(), threads, threads == 1 ? " " : "s", ma, mb, ma / mb, bad_hit, only_ours, bad_obj, max_rel);
            if (csv)
                std::fprintf(csv, "%zu,%s,%s,%s,%zu,%d,%.3f,%.3f,%.4f,%zu,%zu,%.3e,%.4f,%.4f\n", scene.generated_count(), mode.c_str(),
                             builder.c_str(), kind, set->size(), threads, ma, mb, ma / mb, bad_hit, bad_obj, max_rel, our_build_ms,
                             embree_build_ms);
        }
    }
    if (csv) std::fclose(csv);
    rtcReleaseScene(escene);
    rtcReleaseDevice(device);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "rtpeer: %s\n", e.what());
    return 1;
}
