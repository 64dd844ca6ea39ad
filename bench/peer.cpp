// rtpeer: the same rays through our structure and through Embree 3, in one
// process. Records the rays of a render of the scene (camera rays alone, the
// render's shadow rays alone, and the whole mix of camera, shadow and
// reflection rays), traces each set with both on 1 thread and on all, checks
// that hits agree, and prints Mrays/s. Camera and shadow rays are traced
// both one at a time and as packets, in the order the renderer makes them
// (a pixel's samples one after another; the shadow rays of a packet of
// surface points together): ours packet_width at a time (Scene::intersect_packet /
// occluded_packet), Embree eight at a time (rtcIntersect8 / rtcOccluded8), Embree
// at its best.
//
//   rtpeer [SCENE] [--spheres N] [--width W] [--height H] [--spp S]
//          [--structure none|bvh|mix] [--bvh median|sah] [--csv FILE]   (rtpeer --help)
//
// Embree gets the scene's spheres as its built-in RTC_GEOMETRY_TYPE_SPHERE_POINT
// (float precision; scenes with other objects are refused) and our rays with
// a tnear scaled to the origin (embree_tnear below). The single-ray
// rows run rtcIntersect1 / rtcOccluded1 against Scene::intersect /
// Scene::occluded, one ray at a time; all with flush-to-zero set as Embree asks.
// Every ratio is printed with the share of rays whose answers differ; over
// 1 % the two did different work, and rtpeer exits 3 saying so. A line per
// phase on stderr says how far it is and the time left.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <CLI/CLI.hpp>

#include "base/error.h"
#include "geometry/sphere.h"
#include "geometry/sphere_set.h"
#include "io/names.h"
#include "io/scene_loader.h"
#include "options.h"
#include "peer_threads.h"
#include "render/render.h"
#include "report.h"
#include "scene/ray_log.h"

using namespace rt;
using rt::bench::parallel;
using rt::bench::set_ftz;
using Clock = std::chrono::steady_clock;

namespace {

// Embree's tnear for every ray: this fraction of the ray origin's largest
// coordinate. Embree 3 intersects a sphere in float from the ray's origin,
// and on a wall that is a sphere of radius 1e5 (the original scene's) its
// hit distance is off by up to 0.95 units at grazing angles (measured on an
// AMD EPYC family 25 model 1: up to 2.9e-4 of the origin's magnitude), so a
// shadow ray that our offset origin takes off the wall finds the wall again
// (half of all shadow rays there; 0.1 % on the Xeon). A renderer using
// Embree sets such a tnear; 2^-10 keeps three times that margin. The
// disagreement left is printed beside every ratio.
// --embree-tnear sets it (0: Embree's rays start at their origins).
float embree_tnear_scale = 1.0f / 1024.0f;
float embree_tnear(const Ray& r) {
    return embree_tnear_scale * std::max({std::abs(r.origin.x), std::abs(r.origin.y), std::abs(r.origin.z)});
}
// Over this share of rays in disagreement, the ratios compare different work: rtpeer fails.
constexpr double max_disagreement = 0.01;

struct Result {
    bool hit;
    float t;
    std::uint32_t id;  // sphere index (object index for ours, primID for Embree; the same numbering)
};

}  // namespace

int main(int argc, char** argv) try {
    CLI::App cli{
        "rtpeer: the same rays through our structure and through Embree 3, on 1 thread and on all;\n"
        "checks that the hits agree and prints Mrays/s. SCENE as raytracer finds it (default: original)."};
    std::string scene_name = "original", mode = "mix", builder = "sah", integrator = "whitted", csv_path;
    std::optional<int> sphere_count, width, height, spp;
    cli.add_option("scene", scene_name, "scene file, or the name of one in scenes/ (default: original)");
    cli.add_option("--spheres", sphere_count, "count of the scene's random spheres")
        ->check(CLI::Range(0, max_random_spheres));
    cli.add_option("--width", width, "image width in pixels")->check(CLI::Range(1, 16384));
    cli.add_option("--height", height, "image height in pixels")->check(CLI::Range(1, 16384));
    cli.add_option("--spp", spp, "samples per pixel")->check(CLI::Range(1, 65536));
    cli.add_option("--structure", mode, "our structure: " + name_list<Structure>() + " (default mix)")
        ->check(CLI::IsMember(all_names<Structure>()));
    cli.add_option("--bvh", builder, "our builder: " + name_list<BvhBuilder>() + " (default sah)")
        ->check(CLI::IsMember(all_names<BvhBuilder>()));
    cli.add_option("--integrator", integrator,
                   "the render whose rays are recorded: " + name_list<IntegratorKind>() + " (default whitted)")
        ->check(CLI::IsMember(all_names<IntegratorKind>()));
    cli.add_option("--csv", csv_path, "also write the figures to this CSV file");
    cli.add_option("--embree-tnear", embree_tnear_scale,
                   "Embree's tnear as a fraction of the ray origin's largest coordinate (default 2^-10; 0: none)")
        ->check(CLI::Range(0.0f, 1.0f));
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // the figures in order with the progress on stderr
    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return cli.exit(e);  // --help: usage, exit 0; a bad or unknown option: its message, non-zero
    }
    const std::string scene_path = rt::app::resolve_scene(scene_name, argv[0]);
    SceneFile file = load_scene(scene_path);
    Scene& scene = file.scene;
    SceneSettings& settings = file.render;
    if (sphere_count)
        for (auto& g : scene.random_spheres) g.count = *sphere_count;
    if (width) settings.width = *width;
    if (height) settings.height = *height;
    if (spp) settings.spp = *spp;
    settings.structure = from_name<Structure>(mode).value();  // IsMember admitted only the table's names
    settings.integrator = from_name<IntegratorKind>(integrator).value();
    settings.bvh.builder = from_name<BvhBuilder>(builder).value();
    settings.threads = 1;
    set_ftz();
    // Our build on all threads, then on one (the scene the rays use).
    settings.bvh.threads = 0;
    scene.prepare(settings);
    const double our_build_all_ms = scene.aggregate().build_ms();
    settings.bvh.threads = 1;
    scene.prepare(settings);
    const double our_build_ms = scene.aggregate().build_ms();

    // The rays: camera rays generated as the renderer does, and every query of a real render.
    const Camera camera(scene.camera, settings.width, settings.height);
    std::vector<LoggedRay> camera_rays, all_rays;
    for (int y = 0; y < settings.height; ++y)
        for (int x = 0; x < settings.width; ++x)
            for (int s = 0; s < settings.spp; ++s)
                camera_rays.push_back({camera_ray(settings, camera, x, y, s), INFINITY, false});
    all_rays.reserve(camera_rays.size() * 4);
    log_rays(&all_rays);  // this program's aggregate is the recording build (scene/ray_log.h)
    render(scene, settings);
    log_rays(nullptr);
    // A render's queries hold at least its camera rays: fewer means the
    // core's own aggregate, which records nothing, was linked in place of the recording build.
    if (all_rays.size() < camera_rays.size())
        throw std::runtime_error("the ray log holds " + std::to_string(all_rays.size()) + " queries for " +
                                 std::to_string(camera_rays.size()) + " camera rays: not the recording build");
    std::vector<LoggedRay> shadow_rays;
    for (const LoggedRay& r : all_rays)
        if (r.shadow) shadow_rays.push_back(r);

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
    // Built twice: on one thread ("threads=1") and on all (the device the
    // rays are traced with).
    auto build = [&](RTCDevice device, double& ms) {
        const auto eb0 = Clock::now();
        RTCScene es = rtcNewScene(device);
        RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
        auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                                                               4 * sizeof(float), spheres.size() / 4));
        std::copy(spheres.begin(), spheres.end(), vb);
        rtcCommitGeometry(geom);
        rtcAttachGeometry(es, geom);
        rtcReleaseGeometry(geom);
        rtcCommitScene(es);
        ms = std::chrono::duration<double, std::milli>(Clock::now() - eb0).count();
        return es;
    };
    double embree_build1_ms = 0.0, embree_build_ms = 0.0;
    RTCDevice device1 = rtcNewDevice("threads=1");
    rtcReleaseScene(build(device1, embree_build1_ms));
    rtcReleaseDevice(device1);
    RTCDevice device = rtcNewDevice(nullptr);
    RTCScene escene = build(device, embree_build_ms);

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
            RTCRay ray{r.ray.origin.x, r.ray.origin.y, r.ray.origin.z, embree_tnear(r.ray), r.ray.dir.x, r.ray.dir.y,
                       r.ray.dir.z,    0.0f,           r.tmax,         0xffffffffu,         0,           0};
            rtcOccluded1(escene, &ctx, &ray);
            out = {ray.tfar < 0.0f, 0.0f, 0};
        } else {
            RTCRayHit rh{};
            rh.ray = {r.ray.origin.x, r.ray.origin.y, r.ray.origin.z, embree_tnear(r.ray), r.ray.dir.x, r.ray.dir.y,
                      r.ray.dir.z,    0.0f,           r.tmax,         0xffffffffu,         0,           0};
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(escene, &ctx, &rh);
            out = {rh.hit.geomID != RTC_INVALID_GEOMETRY_ID, rh.ray.tfar, rh.hit.primID};
        }
    };

    // Packets: group g of a set holds rays [w g, w g + w) (fewer at the end), all of one kind.
    constexpr std::size_t P = packet_width;  // this copy's packets (math/simd.h)
    auto ours_packets = [&](const std::vector<LoggedRay>& set, std::size_t g, std::vector<Result>& out) {
        const std::size_t at = P * g, n = std::min<std::size_t>(P, set.size() - at);
        Ray rays[P];
        float tmax[P] = {};
        Hit hits[P];
        for (std::size_t k = 0; k < n; ++k) {
            rays[k] = set[at + k].ray;
            tmax[k] = hits[k].t = set[at + k].tmax;
        }
        const unsigned lanes = (1u << n) - 1u;
        RayStats st;
        if (set[at].shadow) {
            const unsigned blocked = scene.occluded_packet(rays, tmax, lanes, st);
            for (std::size_t k = 0; k < n; ++k) out[at + k] = {bool((blocked >> k) & 1u), 0.0f, 0};
        } else {
            const unsigned found = scene.intersect_packet(rays, hits, lanes, st);
            for (std::size_t k = 0; k < n; ++k) {
                const bool hit = (found >> k) & 1u;
                out[at + k] = {hit, hits[k].t, hit ? first[hits[k].object] + hits[k].prim : 0};
            }
        }
    };
    auto embree8 = [&](const std::vector<LoggedRay>& set, std::size_t g, std::vector<Result>& out) {
        const std::size_t at = 8 * g, n = std::min<std::size_t>(8, set.size() - at);
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        alignas(32) int valid[8];
        alignas(32) RTCRayHit8 rh{};
        for (std::size_t k = 0; k < 8; ++k) {
            valid[k] = k < n ? -1 : 0;
            const LoggedRay& r = set[at + std::min(k, n - 1)];
            rh.ray.org_x[k] = r.ray.origin.x, rh.ray.org_y[k] = r.ray.origin.y, rh.ray.org_z[k] = r.ray.origin.z;
            rh.ray.dir_x[k] = r.ray.dir.x, rh.ray.dir_y[k] = r.ray.dir.y, rh.ray.dir_z[k] = r.ray.dir.z;
            rh.ray.tnear[k] = embree_tnear(r.ray), rh.ray.time[k] = 0.0f, rh.ray.tfar[k] = r.tmax;
            rh.ray.mask[k] = 0xffffffffu, rh.ray.id[k] = 0, rh.ray.flags[k] = 0;
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        }
        if (set[at].shadow) {
            rtcOccluded8(valid, escene, &ctx, &rh.ray);
            for (std::size_t k = 0; k < n; ++k) out[at + k] = {rh.ray.tfar[k] < 0.0f, 0.0f, 0};
        } else {
            rtcIntersect8(valid, escene, &ctx, &rh);
            for (std::size_t k = 0; k < n; ++k) {
                const bool hit = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
                out[at + k] = {hit, rh.ray.tfar[k], rh.hit.primID[k]};
            }
        }
    };

    const int all_threads = int(std::max(1u, std::thread::hardware_concurrency()));
    std::FILE* csv = nullptr;
    if (const std::string& path = csv_path; !path.empty()) {
        const char* header =
            "n,structure,builder,rays_kind,rays,threads,ours_mrays,embree_mrays,ratio,disagree_hit,disagree_object,"
            "max_rel_t_diff,our_build_ms,embree_build_ms,ours4_mrays,embree8_mrays,ratio_packets,"
            "ours4_equals_ours,embree_build1_ms,disagree_packets,embree_tnear";
        std::string first_line;
        const bool fresh = !std::getline(std::ifstream(path) >> std::ws, first_line);
        if (!fresh && first_line != header)
            throw std::runtime_error(path +
                                     " has other columns than this rtpeer writes (an older one's): give another --csv");
        csv = std::fopen(path.c_str(), "a");
        if (!csv) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
        if (fresh) std::fprintf(csv, "%s\n", header);
    }
    std::printf(
        "scene %s: %zu spheres; ours compiled for %s, packets of %d; our build (%s/%s) %.3f ms on 1 thread, %.3f ms "
        "on %d; Embree build %.3f ms on 1 thread, %.3f ms on %d\n",
        scene_path.c_str(), spheres.size() / 4, rt::app::instruction_set(), packet_width, mode.c_str(), builder.c_str(),
        our_build_ms, our_build_all_ms, all_threads, embree_build1_ms, embree_build_ms, all_threads);
    // Progress on stderr, a line per phase with the time left: each phase's
    // work counted as its rays x traces / threads, the seconds per unit so far.
    double work_total = 0.0, work_done = 0.0;
    for (auto* set : {&camera_rays, &shadow_rays, &all_rays})
        for (int threads : {1, all_threads}) work_total += double(set->size()) * (set != &all_rays ? 4 : 2) / threads;
    const auto traced0 = Clock::now();
    int phase = 0;
    double worst = 0.0;  // the largest share of rays in disagreement, any line
    std::string worst_line;
    for (auto* set : {&camera_rays, &shadow_rays, &all_rays}) {
        const char* kind = set == &camera_rays ? "camera" : set == &shadow_rays ? "shadow" : "all";
        const bool packets = set != &all_rays;  // one kind of query per set
        std::vector<Result> a(set->size()), b(set->size()), a4(set->size()), b8(set->size());
        for (int threads : {1, all_threads}) {
            const double elapsed = std::chrono::duration<double>(Clock::now() - traced0).count();
            std::fprintf(stderr, "rtpeer: [%d/6] %s rays on %d thread%s; %.0f s so far, ", ++phase, kind, threads,
                         threads == 1 ? "" : "s", elapsed);
            if (work_done > 0.0)
                std::fprintf(stderr, "about %.0f s left\n", elapsed / work_done * (work_total - work_done));
            else
                std::fprintf(stderr, "time left known after this phase\n");
            work_done += double(set->size()) * (packets ? 4 : 2) / threads;
            // Best of two runs each, alternating, to damp the noise of a shared machine.
            double ta = 1e30, tb = 1e30, ta4 = 1e30, tb8 = 1e30;
            for (int rep = 0; rep < 2; ++rep) {
                ta = std::min(ta, parallel(set->size(), threads, [&](std::size_t i) { ours((*set)[i], a[i]); }));
                tb = std::min(tb, parallel(set->size(), threads, [&](std::size_t i) { embree((*set)[i], b[i]); }));
                if (!packets) continue;
                ta4 = std::min(ta4, parallel((set->size() + P - 1) / P, threads,
                                             [&](std::size_t g) { ours_packets(*set, g, a4); }));
                tb8 = std::min(tb8,
                               parallel((set->size() + 7) / 8, threads, [&](std::size_t g) { embree8(*set, g, b8); }));
            }
            std::size_t bad_hit = 0, bad_obj = 0, only_ours = 0, packet_differs = 0, embree8_differs = 0,
                        packets_disagree = 0;
            double max_rel = 0.0;
            for (std::size_t i = 0; i < set->size(); ++i) {
                if (packets) {
                    packet_differs += a4[i].hit != a[i].hit || a4[i].id != a[i].id ||
                                      std::memcmp(&a4[i].t, &a[i].t, sizeof(float)) != 0;
                    embree8_differs += b8[i].hit != b[i].hit;
                    packets_disagree += a4[i].hit != b8[i].hit;
                }
                if (a[i].hit != b[i].hit) {
                    ++bad_hit;
                    only_ours += a[i].hit;
                    continue;
                }
                if (!a[i].hit || (*set)[i].shadow) continue;
                if (a[i].id != b[i].id)
                    ++bad_obj;
                else
                    max_rel = std::max(max_rel, double(std::abs(a[i].t - b[i].t) / a[i].t));
            }
            // Where Embree alone sees a blocker: its closest hit along that shadow ray.
            std::size_t self_hits = 0;
            for (std::size_t i = 0; i < set->size(); ++i) {
                if (!(*set)[i].shadow || a[i].hit || !b[i].hit) continue;
                Result c;
                embree({(*set)[i].ray, (*set)[i].tmax, false}, c);
                self_hits += c.hit && c.t < 1.0f && spheres[4 * std::size_t(c.id) + 3] >= 1e4f;
            }
            if (self_hits)
                std::printf(
                    "       (%zu of Embree's extra blockers are huge spheres less than 1 unit from the ray's origin)\n",
                    self_hits);
            const double ma = double(set->size()) / ta / 1e6, mb = double(set->size()) / tb / 1e6;
            const double share = double(bad_hit + bad_obj) / double(std::max<std::size_t>(1, set->size()));
            std::printf(
                "%-6s rays %9zu, %d thread%s: ours %7.2f Mrays/s, Embree %7.2f Mrays/s, ours/Embree %.2f, disagreement "
                "%.3f %%; "
                "%zu hit/miss (%zu hit by ours only), %zu object, max relative t difference %.1e\n",
                kind, set->size(), threads, threads == 1 ? " " : "s", ma, mb, ma / mb, 100.0 * share, bad_hit,
                only_ours, bad_obj, max_rel);
            if (share > worst) worst = share, worst_line = std::string(kind) + " rays, one at a time";
            double ma4 = 0.0, mb8 = 0.0;
            if (packets) {
                ma4 = double(set->size()) / ta4 / 1e6, mb8 = double(set->size()) / tb8 / 1e6;
                const double pshare = double(packets_disagree) / double(std::max<std::size_t>(1, set->size()));
                std::printf(
                    "       packets  %d thread%s: ours x%d %7.2f Mrays/s, Embree x8 %7.2f Mrays/s, ours/Embree %.2f, "
                    "disagreement %.3f %%; "
                    "our packets %s our single rays (%zu differ), Embree's x8 and x1 differ in %zu hit/miss\n",
                    threads, threads == 1 ? " " : "s", int(P), ma4, mb8, ma4 / mb8, 100.0 * pshare,
                    packet_differs == 0 ? "equal" : "DIFFER from", packet_differs, embree8_differs);
                if (pshare > worst) worst = pshare, worst_line = std::string(kind) + " rays in packets";
            }
            if (csv)
                std::fprintf(
                    csv, "%zu,%s,%s,%s,%zu,%d,%.3f,%.3f,%.4f,%zu,%zu,%.3e,%.4f,%.4f,%.3f,%.3f,%.4f,%d,%.4f,%zu,%g\n",
                    scene.generated_count(), mode.c_str(), builder.c_str(), kind, set->size(), threads, ma, mb, ma / mb,
                    bad_hit, bad_obj, max_rel, our_build_ms, embree_build_ms, ma4, mb8, packets ? ma4 / mb8 : 0.0,
                    packets ? int(packet_differs == 0) : -1, embree_build1_ms, packets_disagree,
                    double(embree_tnear_scale));
        }
    }
    if (csv) std::fclose(csv);
    rtcReleaseScene(escene);
    rtcReleaseDevice(device);
    if (worst > max_disagreement) {
        std::fprintf(
            stderr,
            "rtpeer: ours and Embree disagree on %.2f %% of the %s (more than %.0f %%): the two did different work, "
            "so these ratios do not compare them\n",
            100.0 * worst, worst_line.c_str(), 100.0 * max_disagreement);
        return 3;
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "rtpeer: %s\n", e.what());
    return 1;
}
