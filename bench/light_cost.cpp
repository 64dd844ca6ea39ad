// rtlightcost: what one area-light sample costs to generate, beside the
// shadow ray it feeds, and a point light's, on the shading points of a real
// scene (default: original-next). The diffuse points that 1-spp camera rays
// hit are collected first; then, each phase in its own function (so that
// valgrind --tool=callgrind counts its instructions apart):
//   generate  the renderer's light pattern, the strategy's setup per point
//             and the mapping to the light, with the shadow ray's end points
//   shadow    those shadow rays (any-hit queries)
//   point     a point light's direction and distance per shading point
//   point_shadow its shadow rays
// prints ns per sample (median of 5 runs, 1 thread) and the counts that
// callgrind's totals are divided by.
//   build/rtlightcost [SCENE] [--size N] [--light-samples N] [--light-strategy S]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/geometric.hpp>

#include "base/error.h"
#include "integrators/direct_light.h"
#include "io/names.h"
#include "io/scene_loader.h"
#include "math/offset.h"
#include "options.h"
#include "render/render.h"

using namespace rt;
using Clock = std::chrono::steady_clock;

namespace {

struct Segment {
    Ray ray;
    float tmax;
};

[[gnu::noinline]] std::size_t generate(const Scene& s, const std::vector<SurfacePoint>& points, int n, LightStrategy st,
                                       std::vector<Segment>& out) {
    out.clear();
    const LightGrid grid(std::uint32_t(n), 1);
    for (std::size_t i = 0; i < points.size(); ++i) {
        const SurfacePoint& sp = points[i];
        const glm::vec3 origin = offset_origin(sp.p, sp.n, sp.err);
        for (std::size_t l = 0; l < s.area_lights.size(); ++l) {
            const LightView view(s.area_lights[l], sp.p, st);
            const std::uint64_t pattern = hash(i, l);
            for (int j = 0; j < n; ++j) {
                const ShapeSample x = view.sample(light_sample(grid, std::uint32_t(j), 0, pattern));
                if (!(x.pdf > 0.0f)) continue;
                Segment seg;
                if (light_shadow_ray(origin, x, -glm::dot(x.n, x.p - sp.p), seg.ray, seg.tmax)) out.push_back(seg);
            }
        }
    }
    return out.size();
}

[[gnu::noinline]] std::size_t shadow(const Scene& s, const std::vector<Segment>& rays) {
    RayStats st;
    std::size_t blocked = 0;
    for (const Segment& r : rays) blocked += s.occluded(r.ray, r.tmax, st);
    return blocked;
}

[[gnu::noinline]] std::size_t point_shadow(const Scene& s, const std::vector<Segment>& rays) { return shadow(s, rays); }

[[gnu::noinline]] std::size_t point(const std::vector<SurfacePoint>& points, const glm::vec3& light,
                                    std::vector<Segment>& out) {
    out.clear();
    for (const SurfacePoint& sp : points) {
        const glm::vec3 origin = offset_origin(sp.p, sp.n, sp.err);
        const glm::vec3 to = light - origin;
        const float dist = glm::length(to);
        out.push_back({{origin, to / dist}, dist});
    }
    return out.size();
}

template <class F>
double median_ns(F&& f, std::size_t count) {
    std::vector<double> t;
    for (int i = 0; i < 5; ++i) {
        const auto a = Clock::now();
        f();
        t.push_back(std::chrono::duration<double, std::nano>(Clock::now() - a).count() /
                    double(std::max<std::size_t>(1, count)));
    }
    std::sort(t.begin(), t.end());
    return t[2];
}

}  // namespace

int main(int argc, char** argv) try {
    CLI::App cli{
        "rtlightcost: the cost of generating an area-light sample beside its shadow ray's, and a point light's"};
    std::string scene_name = "original-next", strategy_name;
    int size = 128, n = 4;
    cli.add_option("scene", scene_name, "scene file, or the name of one in scenes/ (default: original-next)");
    cli.add_option("--size", size, "camera rays per side for the shading points (default 128)")
        ->check(CLI::Range(1, 4096));
    cli.add_option("--light-samples", n, "samples per light per shading point (default 4)")->check(CLI::Range(1, 4096));
    cli.add_option("--light-strategy", strategy_name, "area or solid-angle (default: the scene's)")
        ->check(CLI::IsMember(all_names<LightStrategy>()));
    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return cli.exit(e);
    }
    SceneFile file = load_scene(app::resolve_scene(scene_name, argv[0]));
    Scene& s = file.scene;
    SceneSettings& settings = file.render;
    const LightStrategy strategy =
        strategy_name.empty() ? settings.light_strategy : *from_name<LightStrategy>(strategy_name);
    s.prepare(settings);
    if (s.area_lights.empty()) throw InputError({scene_name}, "the scene has no area light");

    // The diffuse points the camera sees.
    const Camera cam(s.camera, size, size);
    std::vector<SurfacePoint> points;
    RayStats st;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const Ray r = cam.generate(float(x) + 0.5f, float(y) + 0.5f);
            Hit h;
            if (!s.intersect(r, h, st) || s.objects()[h.object]->light != Object::no_light) continue;
            const SurfacePoint sp = s.surface(r, h);
            if (s.materials[sp.material].kind == MaterialKind::Diffuse) points.push_back(sp);
        }
    std::vector<Segment> area_rays, point_rays;
    const std::size_t samples = generate(s, points, n, strategy, area_rays);
    const glm::vec3 light = s.point_lights.empty() ? s.area_lights[0].sphere() ? s.area_lights[0].sphere()->center
                                                                               : s.area_lights[0].rect()->corner
                                                   : s.point_lights[0].position;
    point(points, light, point_rays);
    const double gen = median_ns([&] { generate(s, points, n, strategy, area_rays); }, samples);
    const double sh = median_ns([&] { shadow(s, area_rays); }, samples);
    const double pt = median_ns([&] { point(points, light, point_rays); }, point_rays.size());
    const double pt_sh = median_ns([&] { point_shadow(s, point_rays); }, point_rays.size());
    std::printf("scene %s: %zu shading points, %zu area lights, %d samples each, %s strategy\n", scene_name.c_str(),
                points.size(), s.area_lights.size(), n, name(strategy));
    std::printf("area sample: generate %.1f ns, its shadow ray %.1f ns (generation %.1f %% of the ray), %zu samples\n",
                gen, sh, 100.0 * gen / sh, samples);
    std::printf("point light: generate %.1f ns, its shadow ray %.1f ns, %zu rays\n", pt, pt_sh, point_rays.size());
    return 0;
} catch (const InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
}
