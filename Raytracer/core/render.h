#pragma once
// Whitted-style light transport and the tiled, multi-threaded image loop.
#include <atomic>
#include <functional>

#include <glm/vec3.hpp>

#include "image.h"
#include "scene.h"
#include "stats.h"

namespace rt {

struct Tile {
    int x0, y0, x1, y1;  // pixel rectangle [x0, x1) x [y0, y1)
};

// Called once per finished tile, from the worker thread that rendered it, so
// possibly from several threads at once; the tile's pixels are final when it runs.
using TileCallback = std::function<void(const Tile&)>;

struct RenderResult {
    Image image;
    RayStats stats;
    double seconds = 0.0;    // wall time of the render (not of prepare())
    bool cancelled = false;  // stopped early through the cancel flag; the image is incomplete
};

// Renders scene (prepared) with scene.render's settings on scene.render.threads
// threads: render_samples over [0, spp). Pixel values depend only on the scene
// and settings, never on the thread count or the order in which tiles finish.
RenderResult render(const Scene& scene, const TileCallback& on_tile = {}, const std::atomic<bool>* cancel = nullptr);

// What the point lights give a diffuse surface at sp, before its albedo:
// the sum over unoccluded lights of intensity * color * max(0, cos) / (pi d^2).
// A light behind the surface (cos <= 0) adds exactly 0 and casts no shadow ray.
glm::vec3 direct_light(const Scene& scene, const SurfacePoint& sp, RayStats& stats);

// Radiance arriving along ray; depth = bounces taken before this ray.
glm::vec3 trace(const Scene& scene, const Ray& ray, int depth, RayStats& stats);

// Camera ray of sample s of pixel (x, y): jittered by the pixel's CMJ pattern.
Ray camera_ray(const Scene& scene, const Camera& camera, int x, int y, int s);

// Progressive rendering: adds samples [first, last) of every pixel to sums
// (linear radiance sums, the image's size), tile by tile, and when image is
// given writes sums / last into it. A pixel's samples are added in index order,
// so passes [0, a), [a, b), ... leave the same sums, bit for bit, as one pass
// [0, b): the last pass of a progressive render equals render(). on_start runs
// when a worker takes a tile, on_tile when it is done; both may run
// concurrently on several workers. cancel is polled per row.
RenderResult render_samples(const Scene& scene, int first, int last, Image& sums, Image* image,
                            const TileCallback& on_tile = {}, const std::atomic<bool>* cancel = nullptr,
                            const TileCallback& on_start = {});

}  // namespace rt
