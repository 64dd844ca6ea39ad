#pragma once
// Adaptive sampling (--noise T): passes of samples until each pixel's
// estimated relative error is below T or it has params.spp samples.
//
// The estimate: each pixel keeps two half-buffers, the sums of its even and
// of its odd samples; with n samples, half their means' difference, d =
// (mean_even - mean_odd) / 2, estimates the error of the pixel's mean (one
// degree of freedom per pixel, so it is pooled: the per-sample variance
// n d^2, averaged over channels and over the 3 x 3 pixels around, divided by
// the pixel's own n). A pixel has converged when that error over
// max(its mean, floor) is below T, where floor is the radiance of one 8-bit
// step of the output's tone map, so black pixels neither divide by zero nor
// sample forever. The per-sample (Welford) variance would overstate the
// error of a stratified estimator; the half-buffers measure the estimator
// itself. Decisions depend on the buffers alone, so the image is the same
// for any thread count and tile order.
#include <cstdint>
#include <vector>

#include "render/image.h"
#include "scene/settings.h"

namespace rt {

// Pixels decide from this many samples on. Measured (bench/accuracy.py,
// docs/benchmarks.md): from 16 on, pixels whose first samples all missed a small bright
// feature stopped with a large error, and the image's RMSE stopped falling
// (cornell: 0.0060 at a mean of 538 samples, where 64 gives 0.0008 at 597).
constexpr int adaptive_min_samples = 64;

// The samples of the pass after the first `done`: 1, 1, 2, 4, ... doubling,
// never past spp. Pixels stop at powers of two, where a Sobol' pixel's samples
// are a complete net (stopping at 1.5 times instead measured 1.2 to 1.8 times
// the RMSE at the same threshold).
int adaptive_next(int done, int spp);

struct AdaptiveState {
    Image sums, odd;                     // all samples' and odd samples' radiance sums
    std::vector<std::uint8_t> active;    // 1: the pixel still takes samples
    std::vector<std::uint32_t> samples;  // the samples each pixel has taken
    std::size_t active_count = 0;
    AdaptiveState(int width, int height);
};

// After a pass that brought every active pixel to done samples: marks those
// whose estimate is below params.noise as converged (none below
// adaptive_min_samples). floor: the radiance of one 8-bit output step.
void adaptive_update(AdaptiveState& state, int done, float noise, float floor);

// The radiance of one 8-bit step above black under the tone map (white, gamma).
float one_step_radiance(float white, float gamma);

// Where the samples went: each pixel's count on a log scale from 1 (black)
// through purple, red and orange to spp (pale yellow), as colours to write
// with ToneMap{1, 1} (linear = encoded). Images at least heat_map_legend_min
// wide get a legend below them (heat_map_legend rows more): the colour bar
// from 1 to spp, labelled at its ends.
Image samples_heat_map(const std::vector<std::uint32_t>& samples, int width, int height, int spp);
constexpr int heat_map_legend = 13;
constexpr int heat_map_legend_min = 48;

}  // namespace rt
