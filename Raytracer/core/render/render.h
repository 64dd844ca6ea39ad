#pragma once
// Whitted-style light transport (path tracing: path.h) and the tiled,
// multi-threaded image loop.
// The job is an argument (RenderParams: size, samples, light samples, seed),
// the accumulation buffers are the caller's, and the scene is only read.
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "integrators/dielectric.h"
#include "render/image.h"
#include "sampling/sampler.h"
#include "scene/scene.h"
#include "scene/settings.h"
#include "base/stats.h"

namespace rt {

struct Tile {
    int x0, y0, x1, y1;  // pixel rectangle [x0, x1) x [y0, y1)
};

// Called once per finished tile, from the worker thread that rendered it, so
// possibly from several threads at once; the tile's pixels are final when it runs.
using TileCallback = std::function<void(const Tile&)>;

struct RenderResult {
    Image image;
    std::vector<std::uint32_t> samples;  // adaptive sampling: the samples each pixel took (row-major); else empty
    RayStats stats;
    double seconds = 0.0;    // wall time of the render (not of prepare())
    bool cancelled = false;  // stopped early through the cancel flag; the image is incomplete
};

// Renders scene (prepared) as params say, on params.threads threads:
// render_samples over [0, params.spp); with params.noise > 0, adaptive passes
// (adaptive.h) until every pixel has converged or has spp samples, on_tile
// then called for every tile of every pass. Pixel values depend only on the
// scene and params (not their threads and tile), never on the order tiles finish.
RenderResult render(const Scene& scene, const RenderParams& params, const TileCallback& on_tile = {},
                    const std::atomic<bool>* cancel = nullptr);

// Radiance arriving along ray. depth: bounces taken before this ray (mirror
// and glass together, up to params.max_depth); weight: the share of its
// pixel this ray carries (branches below params.min_weight are not traced);
// media: what the ray travels in; key: the path's random stream (each branch
// hashes its own; see PathKey).
glm::vec3 trace(const Scene& scene, const RenderParams& params, const Ray& ray, int depth, float weight,
                const Media& media, PathKey key, RayStats& stats);
// Camera rays' radiance, count (1 to 4) of them traced together: radiance[k]
// is bit for bit trace(scene, params, rays[k], keys[k], stats) (with
// params.integrator path: trace_path(), path.h, one by one). Their first
// hits are one packet (Scene::intersect4), and so are the shadow rays toward
// each point light from those that land on diffuse surfaces; the rest
// continue one by one.
void trace4(const Scene& scene, const RenderParams& params, const Ray* rays, const PathKey* keys, int count,
            glm::vec3* radiance, RayStats& stats);
// A camera ray's radiance: depth 0, weight 1, in vacuum.
inline glm::vec3 trace(const Scene& scene, const RenderParams& params, const Ray& ray, PathKey key, RayStats& stats) {
    return trace(scene, params, ray, 0, 1.0f, Media{}, key, stats);
}

// The camera rays of pixel (x, y): sample s is jittered by the pixel's CMJ
// pattern of params.spp samples; key receives the path's random stream. What
// depends on the pixel alone (its hashes and pattern) is computed once here.
class PixelRays {
public:
    // draws: how many samples the caller will take (more than a few and the
    // pattern's permutations are tabulated once; the samples are the same).
    PixelRays(const RenderParams& params, int x, int y, int draws = 1);
    Ray ray(const Camera& camera, int s, PathKey* key = nullptr) const;
    // ray(camera, first + k, keys + k) for k < count (at most 4), bit for bit.
    void rays4(const Camera& camera, int first, int count, Ray* rays, PathKey* keys) const;
    // Sample s's position on the film (what ray() hands the camera), and its key.
    glm::vec2 film(int s, PathKey* key) const;

private:
    int x_, y_;
    std::uint64_t pixel_, path_;
    PixelSampler sampler_;
};

// PixelRays(params, x, y).ray(camera, s, key).
Ray camera_ray(const RenderParams& params, const Camera& camera, int x, int y, int s, PathKey* key = nullptr);

// Progressive rendering: adds samples [first, last) of every pixel to sums
// (the caller's state: linear radiance sums, params' size), tile by tile,
// and when image is given writes sums / last into it. A pixel's samples are
// added in index order, so passes [0, a), [a, b), ... leave the same sums,
// bit for bit, as one pass [0, b): the last pass of a progressive render
// equals render(). on_start runs when a worker takes a tile, on_tile when it
// is done; both may run concurrently on several workers. cancel is polled per row.
// pass (adaptive sampling, adaptive.h): with active, only the pixels marked
// 1 take this pass's samples (the others keep their sums and image); with
// odd, the odd-numbered samples are also added to it (the half-buffer whose
// difference from the even half estimates a pixel's error).
struct PassState {
    Image* odd = nullptr;
    const std::vector<std::uint8_t>* active = nullptr;
};
RenderResult render_samples(const Scene& scene, const RenderParams& params, int first, int last, Image& sums,
                            Image* image, const TileCallback& on_tile = {}, const std::atomic<bool>* cancel = nullptr,
                            const TileCallback& on_start = {}, const PassState& pass = {});

}  // namespace rt
