#include "render/render.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "base/check.h"
#include "base/parallel.h"
#include "base/platform.h"
#include "integrators/integrator.h"
#include "render/progressive.h"
#include "sampling/sampler.h"

namespace rt {

PixelRays::PixelRays(const RenderSettings& params, int x, int y, int draws)
    : params_(&params),
      x_(x),
      y_(y),
      pixel_(hash(params.seed, std::uint64_t(y) * std::uint64_t(params.width) + std::uint64_t(x))),
      path_(hash(pixel_, 0x70617468ull)),  // "path"
      sampler_(params.sampler, std::uint32_t(params.spp), pixel_, std::uint32_t(draws)) {}

glm::vec2 PixelRays::film(int s, PathKey* key) const {
    if (key) *key = {path_, std::uint32_t(s)};
    const glm::vec2 j = sampler_(std::uint32_t(s));
    return {float(x_) + j.x, float(y_) + j.y};
}

namespace {

// The thin lens's sample for each ray (Camera::through_lens): a pattern over
// the pixel's params.spp camera samples, as a bounce's is (light_sample in
// sampler.h), in its own dimension of the path's stream ("lens"). A pinhole
// camera leaves the rays alone.
void focus_rays(const RenderSettings& params, const Camera& camera, Ray* rays, const PathKey* keys, int count) {
    if (!camera.has_lens()) return;
    const LightGrid one(1, std::uint32_t(std::max(1, params.spp)), params.sampler);
    for (int k = 0; k < count; ++k)
        camera.through_lens(rays[k], light_sample(one, 0, keys[k].sample, hash(keys[k].stream, 0x6c656e73ull)));
}

}  // namespace

Ray PixelRays::ray(const Camera& camera, int s, PathKey* key) const {
    PathKey k;
    const glm::vec2 f = film(s, &k);
    if (key) *key = k;
    Ray r = camera.generate(f.x, f.y);
    focus_rays(*params_, camera, &r, &k, 1);
    return r;
}

void PixelRays::rays_packet(const Camera& camera, int first, int count, Ray* rays, PathKey* keys) const {
    glm::vec2 f[packet_width];
    for (int k = 0; k < count; ++k) f[k] = film(first + k, &keys[k]);
    camera.generate_packet(f, count, rays);
    focus_rays(*params_, camera, rays, keys, count);
}

Ray camera_ray(const RenderSettings& params, const Camera& camera, int x, int y, int s, PathKey* key) {
    return PixelRays(params, x, y).ray(camera, s, key);
}

namespace {

constexpr int P = packet_width;  // camera rays per packet (math/simd.h)

// The pixels (xs[j], y) for j < count; the slots past count repeat the last.
template <std::size_t... J>
std::array<PixelRays, sizeof...(J)> row_pixels(const RenderSettings& params, const int* xs, int count, int y,
                                               std::index_sequence<J...>) {
    return {PixelRays(params, xs[std::min(int(J), count - 1)], y)...};
}

// Samples [first, last) of tile r's pixels; false when cancelled (polled per
// row: a window closes within a row's time). Everything read per sample is
// this call's own copy, on its worker's stack: read through references into
// the first worker's frame, beside locals it writes per sample, the same
// values share cache lines with those writes (false sharing).
bool render_tile(const Integrator& integrator, const RenderSettings params, const Camera cam, const Tile r,
                 const int first, const int last, Image& sums, Image* const image, const PassState pass,
                 const std::atomic<bool>* const cancel, RayStats& stats) {
    auto active = [&](int x, int y) {
        return !pass.active || (*pass.active)[std::size_t(y) * std::size_t(params.width) + std::size_t(x)];
    };
    for (int y = r.y0; y < r.y1; ++y) {
        if (cancel && cancel->load(std::memory_order_relaxed)) return false;
        if (last - first < P) {
            // Fewer samples in this pass than a packet holds (1 spp, the
            // window's first passes): a packet holds the same sample of
            // neighbouring (active) pixels of the row instead. Each pixel's
            // samples still add in order.
            int xs[P], count = 0;
            for (int x = r.x0; x < r.x1 || count > 0; ++x) {
                if (x < r.x1) {
                    if (!active(x, y)) continue;
                    xs[count++] = x;
                    if (count < P && x + 1 < r.x1) continue;
                }
                const auto pixel = row_pixels(params, xs, count, y, std::make_index_sequence<P>());
                glm::vec3 sum[P], odd[P];
                for (int j = 0; j < count; ++j) {
                    sum[j] = sums.at(xs[j], y);
                    if (pass.odd) odd[j] = pass.odd->at(xs[j], y);
                }
                for (int k = first; k < last; ++k) {
                    Ray rays[P];
                    PathKey keys[P];
                    glm::vec2 f[P];
                    for (int j = 0; j < count; ++j) f[j] = pixel[j].film(k, &keys[j]);
                    cam.generate_packet(f, count, rays);
                    focus_rays(params, cam, rays, keys, count);
                    RT_COUNT(stats, camera, count);
                    glm::vec3 radiance[P];
                    integrator.radiance(rays, keys, count, radiance, stats);
                    for (int j = 0; j < count; ++j) {
                        sum[j] += radiance[j];
                        if (pass.odd && (k & 1)) odd[j] += radiance[j];
                    }
                }
                for (int j = 0; j < count; ++j) {
                    sums.at(xs[j], y) = sum[j];
                    if (pass.odd) pass.odd->at(xs[j], y) = odd[j];
                    if (image) image->at(xs[j], y) = sum[j] / float(last);
                }
                count = 0;
                if (x >= r.x1) break;
            }
            continue;
        }
        for (int x = r.x0; x < r.x1; ++x) {
            if (!active(x, y)) continue;
            glm::vec3 sum = sums.at(x, y);
            glm::vec3 odd = pass.odd ? pass.odd->at(x, y) : glm::vec3(0.0f);
            const PixelRays pixel(params, x, y, last - first);
            for (int k = first; k < last; k += P) {
                // A packet of the pixel's samples at a time; added to the
                // sum in sample order.
                const int count = std::min(P, last - k);
                Ray rays[P];
                PathKey keys[P];
                pixel.rays_packet(cam, k, count, rays, keys);
                RT_COUNT(stats, camera, count);
                glm::vec3 radiance[P];
                integrator.radiance(rays, keys, count, radiance, stats);
                for (int j = 0; j < count; ++j) {
                    sum += radiance[j];
                    if ((k + j) & 1) odd += radiance[j];
                }
            }
            sums.at(x, y) = sum;
            if (pass.odd) pass.odd->at(x, y) = odd;
            if (image) image->at(x, y) = sum / float(last);
        }
    }
    // Raised during the last row, the flag may have cut branches short: the tile is not done.
    return !(cancel && cancel->load(std::memory_order_relaxed));
}

}  // namespace

RenderResult render_samples(const Scene& scene, const RenderSettings& rs, int first, int last, Image& sums,
                            Image* image, const TileCallback& on_tile, const std::atomic<bool>* cancel,
                            const TileCallback& on_start, const PassState& pass) {
    const std::unique_ptr<Integrator> integrator = make_integrator(scene, rs, cancel);
    return render_samples(*integrator, scene, rs, first, last, sums, image, on_tile, cancel, on_start, pass);
}

RenderResult render_samples(const Integrator& integrator, const Scene& scene, const RenderSettings& rs, int first,
                            int last, Image& sums, Image* image, const TileCallback& on_tile,
                            const std::atomic<bool>* cancel, const TileCallback& on_start, const PassState& pass) {
    const auto start = std::chrono::steady_clock::now();
    const Camera camera(scene.camera, rs.width, rs.height);
    RT_CHECK(sums.width == rs.width && sums.height == rs.height);
    RT_CHECK(!image || (image->width == rs.width && image->height == rs.height));
    RT_CHECK(!pass.odd || (pass.odd->width == rs.width && pass.odd->height == rs.height));
    RT_CHECK(!pass.active || pass.active->size() == std::size_t(rs.width) * std::size_t(rs.height));
    RenderResult result;

    const int tile = std::max(1, rs.tile);
    const int tiles_x = (rs.width + tile - 1) / tile, tiles_y = (rs.height + tile - 1) / tile;
    const int tile_count = tiles_x * tiles_y;
    const int threads = std::min(worker_count(rs.threads), tile_count);

    std::atomic<int> next{0};
    std::atomic<bool> stopped{false};
    struct alignas(64) Counters {
        RayStats s;
    };  // one cache line each: no false sharing
    std::vector<Counters> per_thread(std::size_t(threads), Counters{});
    auto worker = [&](int id) {
        const FloatMode mode(rs.flush_denormals);
        RayStats& stats = per_thread[std::size_t(id)].s;
        for (int t; (t = next.fetch_add(1, std::memory_order_relaxed)) < tile_count;) {
            const Tile r{(t % tiles_x) * tile, (t / tiles_x) * tile, std::min(rs.width, (t % tiles_x + 1) * tile),
                         std::min(rs.height, (t / tiles_x + 1) * tile)};
            if (on_start) on_start(r);
            if (!render_tile(integrator, rs, camera, r, first, last, sums, image, pass, cancel, stats)) {
                stopped = true;
                return;
            }
            if (on_tile) on_tile(r);
        }
    };
    run_workers(threads, worker);

    for (const Counters& c : per_thread) result.stats += c.s;
    result.cancelled = stopped;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

RenderResult render(const Scene& scene, const RenderSettings& params, const TileCallback& on_tile,
                    const std::atomic<bool>* cancel) {
    ProgressiveRender passes(params, Schedule::Whole);
    RenderResult result;
    result.image = Image(params.width, params.height);
    while (!passes.done()) {
        const RenderResult r = passes.next_pass(scene, result.image, on_tile, cancel);
        result.stats += r.stats;
        result.seconds += r.seconds;
        if (r.cancelled) {
            result.cancelled = true;
            break;
        }
    }
    if (passes.adaptive()) result.samples = passes.take_samples();
    return result;
}

}  // namespace rt
