#include "render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

#include <glm/geometric.hpp>

#include "check.h"
#include "offset.h"
#include "sampler.h"

namespace rt {

glm::vec3 direct_light(const Scene& scene, const SurfacePoint& sp, RayStats& stats) {
    glm::vec3 sum(0.0f);
    const glm::vec3 origin = offset_origin(sp.p, sp.n);
    for (const PointLight& light : scene.lights) {
        const glm::vec3 to = light.position - sp.p;
        const float d2 = glm::dot(to, to);
        if (!(d2 > 0.0f)) continue;  // a light on the surface itself lights nothing
        const glm::vec3 wi = to / std::sqrt(d2);
        const float cos = glm::dot(sp.n, wi);
        if (cos <= 0.0f) continue;  // light behind the surface: Lambert's cosine clamps to 0
        RT_COUNT(stats, shadow, 1);
        const glm::vec3 to_light = light.position - origin;
        const float dist = glm::length(to_light);
        if (scene.occluded({origin, to_light / dist}, dist, stats)) continue;
        sum += light.color * (light.intensity * cos / (std::numbers::pi_v<float> * d2));
    }
    return sum;
}

glm::vec3 trace(const Scene& scene, const Ray& ray, int depth, RayStats& stats) {
    Hit hit;
    if (!scene.intersect(ray, hit, stats)) return scene.render.background;
    const SurfacePoint sp = scene.surface(ray, hit);
    const Material& m = scene.materials[sp.material];
    switch (m.kind) {
        case MaterialKind::Diffuse:
            return m.color * direct_light(scene, sp, stats);
        case MaterialKind::Reflective: {
            if (depth >= scene.render.max_depth) return glm::vec3(0.0f);
            RT_COUNT(stats, reflection, 1);
            const Ray r{offset_origin(sp.p, sp.n), glm::reflect(ray.dir, sp.n)};
            return m.color * trace(scene, r, depth + 1, stats);
        }
    }
    return glm::vec3(0.0f);
}

Ray camera_ray(const Scene& scene, const Camera& camera, int x, int y, int s) {
    const RenderSettings& rs = scene.render;
    const auto pattern = std::uint32_t(hash(rs.seed, std::uint64_t(y) * std::uint64_t(rs.width) + std::uint64_t(x)));
    const glm::vec2 j = cmj_sample(std::uint32_t(s), std::uint32_t(rs.spp), pattern);
    return camera.generate(float(x) + j.x, float(y) + j.y);
}

RenderResult render_samples(const Scene& scene, int first, int last, Image& sums, Image* image, const TileCallback& on_tile,
                            const std::atomic<bool>* cancel, const TileCallback& on_start) {
    const RenderSettings& rs = scene.render;
    const auto start = std::chrono::steady_clock::now();
    const Camera camera(scene.camera, rs.width, rs.height);
    RT_CHECK(sums.width == rs.width && sums.height == rs.height);
    RT_CHECK(!image || (image->width == rs.width && image->height == rs.height));
    RenderResult result;

    const int tile = std::max(1, rs.tile);
    const int tiles_x = (rs.width + tile - 1) / tile, tiles_y = (rs.height + tile - 1) / tile;
    const int tile_count = tiles_x * tiles_y;
    int threads = rs.threads > 0 ? rs.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::min(threads, tile_count);

    std::atomic<int> next{0};
    std::atomic<bool> stopped{false};
    struct alignas(64) Counters { RayStats s; };  // one cache line each: no false sharing
    std::vector<Counters> per_thread(std::size_t(threads), Counters{});
    auto cancelled = [&] { return cancel && cancel->load(std::memory_order_relaxed); };
    auto worker = [&](int id) {
        RayStats& stats = per_thread[std::size_t(id)].s;
        for (int t; (t = next.fetch_add(1, std::memory_order_relaxed)) < tile_count;) {
            const Tile r{(t % tiles_x) * tile, (t / tiles_x) * tile, std::min(rs.width, (t % tiles_x + 1) * tile),
                         std::min(rs.height, (t / tiles_x + 1) * tile)};
            if (on_start) on_start(r);
            for (int y = r.y0; y < r.y1; ++y) {
                if (cancelled()) {  // per row: a window closes within a row's time
                    stopped = true;
                    return;
                }
                for (int x = r.x0; x < r.x1; ++x) {
                    glm::vec3 sum = sums.at(x, y);
                    for (int k = first; k < last; ++k) {
                        RT_COUNT(stats, camera, 1);
                        sum += trace(scene, camera_ray(scene, camera, x, y, k), 0, stats);
                    }
                    sums.at(x, y) = sum;
                    if (image) image->at(x, y) = sum / float(last);
                }
            }
            if (on_tile) on_tile(r);
        }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(worker, i);
    worker(0);
    for (std::thread& th : pool) th.join();

    for (const Counters& c : per_thread) result.stats += c.s;
    result.cancelled = stopped;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

RenderResult render(const Scene& scene, const TileCallback& on_tile, const std::atomic<bool>* cancel) {
    Image sums(scene.render.width, scene.render.height), image(scene.render.width, scene.render.height);
    RenderResult result = render_samples(scene, 0, scene.render.spp, sums, &image, on_tile, cancel);
    result.image = std::move(image);
    return result;
}

}  // namespace rt
