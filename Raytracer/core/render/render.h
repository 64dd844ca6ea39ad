#pragma once
// The film loop: camera samples, tiles, worker threads and the passes of
// adaptive sampling, over whichever integrator the settings name
// (integrators/integrator.h). The job is an argument (RenderSettings: size, samples, light samples, seed),
// the accumulation buffers are the caller's, and the scene is only read.
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "base/stats.h"
#include "render/image.h"
#include "sampling/sampler.h"
#include "scene/scene.h"
#include "scene/settings.h"

namespace rt {

class Integrator;  // integrators/integrator.h

struct Tile {
    int x0, y0, x1, y1;  // pixel rectangle [x0, x1) x [y0, y1)
};

// Called once per finished tile, from the worker thread that rendered it, so
// possibly from several threads at once; the tile's pixels are final when it runs.
using TileCallback = std::function<void(const Tile&)>;

struct RenderResult {
    Image image;
    std::vector<std::uint32_t> samples;  // the samples each pixel took (row-major) where they differ; else empty
    RayStats stats;
    double seconds = 0.0;    // wall time of the render (not of prepare())
    bool cancelled = false;  // stopped early through the cancel flag; the image is incomplete
};

// Renders scene (prepared) as params say, on params.threads threads:
// render_samples over [0, params.spp); with params.noise > 0, adaptive passes
// (adaptive.h) until every pixel has converged or has spp samples, on_tile
// then called for every tile of every pass. Pixel values depend only on the
// scene and params (not their threads and tile), never on the order tiles finish.
RenderResult render(const Scene& scene, const RenderSettings& params, const TileCallback& on_tile = {},
                    const std::atomic<bool>* cancel = nullptr);

// The camera rays of pixel (x, y): sample s is jittered by the pixel's CMJ
// pattern of params.spp samples; key receives the path's random stream. What
// depends on the pixel alone (its hashes and pattern) is computed once here.
class PixelRays {
public:
    // draws: how many samples the caller will take (more than a few and the
    // pattern's permutations are tabulated once; the samples are the same).
    PixelRays(const RenderSettings& params, int x, int y, int draws = 1);
    Ray ray(const Camera& camera, int s, PathKey* key = nullptr) const;
    // ray(camera, first + k, keys + k) for k < count (at most packet_width), bit for bit.
    void rays_packet(const Camera& camera, int first, int count, Ray* rays, PathKey* keys) const;
    // Sample s's position on the film (what ray() hands the camera), and its key.
    glm::vec2 film(int s, PathKey* key) const;

private:
    const RenderSettings* params_;  // the caller's, alive while this is
    int x_, y_;
    std::uint64_t pixel_, path_;
    PixelSampler sampler_;
};

// PixelRays(params, x, y).ray(camera, s, key).
Ray camera_ray(const RenderSettings& params, const Camera& camera, int x, int y, int s, PathKey* key = nullptr);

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
RenderResult render_samples(const Scene& scene, const RenderSettings& params, int first, int last, Image& sums,
                            Image* image, const TileCallback& on_tile = {}, const std::atomic<bool>* cancel = nullptr,
                            const TileCallback& on_start = {}, const PassState& pass = {});
// The same with integrator in place of the one params.integrator names
// (make_integrator's): the film loop knows only the Integrator interface.
RenderResult render_samples(const Integrator& integrator, const Scene& scene, const RenderSettings& params, int first,
                            int last, Image& sums, Image* image, const TileCallback& on_tile = {},
                            const std::atomic<bool>* cancel = nullptr, const TileCallback& on_start = {},
                            const PassState& pass = {});

}  // namespace rt
