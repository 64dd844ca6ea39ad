#include "report.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include "base/memory.h"
#include "base/parallel.h"
#include "io/names.h"
#include "isa.h"
#include "scene_text.h"

namespace rt::app {

namespace {

const char* isa_how = "";  // set_isa_choice's

// 1234567 as "1.235 M".
std::string si(double v) {
    char buf[32];
    if (v >= 1e9)
        std::snprintf(buf, sizeof buf, "%.3f G", v / 1e9);
    else if (v >= 1e6)
        std::snprintf(buf, sizeof buf, "%.3f M", v / 1e6);
    else
        std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
}

}  // namespace

ProgressFigures progress_figures(int tiles_done, int tiles, double elapsed, double deadline, bool open_ended) {
    constexpr double most_open = 0.99;  // an open-ended render's share until it ends
    if (deadline > 0.0) return {std::clamp(elapsed / deadline, 0.0, most_open), std::max(0.0, deadline - elapsed)};
    const double share = tiles > 0 ? std::min(1.0, double(tiles_done) / double(tiles)) : 0.0;
    const double left = tiles_done > 0 ? std::max(0.0, elapsed * double(tiles - tiles_done) / double(tiles_done)) : 0.0;
    return {open_ended ? std::min(share, most_open) : share, left};
}

const char* instruction_set() {
    if (compiled_isa() != Isa::sse2) return isa_names[int(compiled_isa())];  // a wide copy, or RT_NATIVE's
#if defined(__AVX__)
    return "avx";
#elif defined(__SSE4_2__)
    return "sse4.2";
#elif defined(__SSE2__) || defined(_M_X64)
    return "sse2";
#else
    return "scalar";
#endif
}

void set_isa_choice(const char* how) { isa_how = how; }
const char* isa_choice() { return isa_how; }

std::string isa_text() {
    const std::string how = isa_choice();
    if (how.empty()) return instruction_set();
    return std::string(instruction_set()) +
           (how == "widest" ? " (the widest copy this CPU runs)" : " (from " + how + ")");
}

void print_stats(const rt::Scene& scene, const rt::SceneSettings& rs, const rt::RayStats& s, double seconds,
                 double load_ms, double build_ms, const std::vector<std::uint32_t>& samples) {
    const int threads = rt::worker_count(rs.threads);
    std::printf("scene          %s: %zu objects (%zu random spheres), %zu point lights, %zu area lights\n",
                scene.name.c_str(), scene.aggregate().primitive_count(), scene.generated_count(),
                scene.point_lights.size(), scene.area_lights.size());
    // The integrator's depth is on its own line below (Whitted's mirror and
    // glass depth, or the path tracer's bounces).
    std::printf("image          %d x %d, %d spp (%s sampler), seed %llu, %s camera\n", rs.width, rs.height, rs.spp,
                rt::name(rs.sampler), (unsigned long long)rs.seed, rt::name(scene.camera.projection));
    if (const auto meshes = scene.meshes(); !meshes.empty()) {
        std::size_t vertices = 0, triangles = 0, bytes = 0;
        for (const rt::TriangleMesh* m : meshes) {
            vertices += m->positions.size();
            triangles += m->triangle_count();
            bytes += m->memory_bytes();
        }
        const std::size_t instances = scene.mesh_instances();
        std::printf(
            "meshes         %zu file%s, %zu instance%s: %zu triangles, %zu vertices, %.1f MB (triangles, their BVH), "
            "%.1f KB of instances\n",
            meshes.size(), meshes.size() == 1 ? "" : "s", instances, instances == 1 ? "" : "s", triangles, vertices,
            double(bytes) / 1e6, double(instances * sizeof(rt::MeshInstance)) / 1e3);
        // Each file's size and where its instances are: a model's units and
        // origin are whatever its author chose (the bunny is 0.16 tall).
        for (const rt::Scene::MeshPlacement& p : scene.mesh_placements())
            std::printf("mesh           %s\n", rt::app::mesh_bounds_text(p).c_str());
    }
    if (!scene.area_lights.empty())
        std::printf("area lights    %d samples each, %s sampling, %s shadows\n", rs.light_samples,
                    rt::name(rs.light_strategy), rs.transmissive_shadows ? "transmissive" : "opaque");
    double mean_spp = rs.spp;
    if (!samples.empty()) {
        double sum = 0.0;
        std::size_t early = 0;
        for (std::uint32_t n : samples) {
            sum += n;
            early += n < std::uint32_t(rs.spp);
        }
        mean_spp = sum / double(samples.size());
        const unsigned least = *std::min_element(samples.begin(), samples.end()),
                       most = *std::max_element(samples.begin(), samples.end());
        if (rs.noise > 0.0f)
            std::printf(
                "adaptive       noise %g: %.1f samples per pixel on average (%u to %u), %.1f %% of pixels stopped "
                "before %d\n",
                double(rs.noise), mean_spp, least, most, 100.0 * double(early) / double(samples.size()), rs.spp);
        else  // a time budget's last pass at a share of the pixels
            std::printf("samples        %.1f per pixel on average (%u to %u)\n", mean_spp, least, most);
    }
    if (rs.integrator == rt::IntegratorKind::Path)
        std::printf("integrator     path (at most %d bounces, roulette from bounce %d)\n", rs.max_bounces,
                    rs.roulette_from);
    else
        std::printf("integrator     whitted (mirror and glass depth %d)\n", rs.max_depth);
    std::printf("structure      %s", rt::name(rs.structure));
    if (rs.structure != rt::Structure::None)
        std::printf(
            ", %s builder, leaves <= %d, %zu nodes, depth %d, SAH cost %.2f, %zu objects direct, %.1f bytes/object",
            rt::name(rs.bvh.builder), rs.bvh.max_leaf, scene.aggregate().bvh().nodes().size(),
            scene.aggregate().bvh().depth(), scene.aggregate().bvh().sah_cost(rs.bvh.traversal_cost),
            scene.aggregate().direct_count(),
            double(scene.aggregate().structure_bytes()) /
                double(std::max<std::size_t>(1, scene.aggregate().primitive_count())));
    std::printf("\n");
    std::printf("threads        %d (%s, denormals %s)\n", threads, isa_text().c_str(),
                rs.flush_denormals ? "flushed to zero" : "kept");
    std::printf("load ms        %.2f (parse and generate)\n", load_ms);
    std::printf("build ms       %.3f\n", build_ms);
    std::printf("render ms      %.1f\n", seconds * 1e3);
    if (RT_STATS) {
        std::printf("rays           %s (camera %s, shadow %s, bounce %s, reflection %s, refraction %s)\n",
                    si(double(s.rays())).c_str(), si(double(s.camera)).c_str(), si(double(s.shadow)).c_str(),
                    si(double(s.bounce)).c_str(), si(double(s.reflection)).c_str(), si(double(s.refraction)).c_str());
        std::printf("box tests      %s\n", si(double(s.box_tests)).c_str());
        std::printf("object tests   %s\n", si(double(s.object_tests)).c_str());
        std::printf("Mrays/s        %.2f\n", double(s.rays()) / seconds / 1e6);
    } else {
        std::printf("counters       compiled out (RT_STATS=OFF)\n");
    }
    // One line of exact figures for scripts (bench/sweep.py reads it).
    std::printf(
        "raw            objects=%zu random=%zu direct=%zu nodes=%zu depth=%d sah=%.4f structure_bytes=%zu "
        "load_ms=%.4f build_ms=%.4f render_ms=%.3f camera=%llu shadow=%llu bounce=%llu reflection=%llu refraction=%llu "
        "box_tests=%llu object_tests=%llu threads=%d stats=%d peak_rss_kb=%llu isa=%s ftz=%d mean_spp=%.4f "
        "integrator=%s\n",
        scene.aggregate().primitive_count(), scene.generated_count(), scene.aggregate().direct_count(),
        scene.aggregate().bvh().nodes().size(), scene.aggregate().bvh().depth(),
        scene.aggregate().bvh().sah_cost(rs.bvh.traversal_cost), scene.aggregate().structure_bytes(), load_ms, build_ms,
        seconds * 1e3, (unsigned long long)s.camera, (unsigned long long)s.shadow, (unsigned long long)s.bounce,
        (unsigned long long)s.reflection, (unsigned long long)s.refraction, (unsigned long long)s.box_tests,
        (unsigned long long)s.object_tests, threads, int(RT_STATS),
        (unsigned long long)(rt::peak_resident_bytes() / 1024), instruction_set(), int(rs.flush_denormals), mean_spp,
        rt::name(rs.integrator));
}

}  // namespace rt::app
