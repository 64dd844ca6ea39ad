#pragma once
// The passes of a render and their state (yocto-gl's trace_state): which
// samples each pass adds, the pixels' sums, and adaptive sampling's
// half-buffers and mask. render(), the window and main's progress line all
// take their passes from here, so the three cannot drift apart.
#include <atomic>
#include <vector>

#include "render/adaptive.h"
#include "render/render.h"

namespace rt {

enum class Schedule {
    Whole,     // one pass of every sample (headless); adaptive: adaptive_next's passes
    Doubling,  // 1, 1, 2, 4, ... samples a pass, doubling up to spp (the window); adaptive: the same as Whole
};

// Where a pass from `done` samples toward `next` may end with `left`
// seconds to go, at the rate so far (`spent` seconds for `done` samples):
// next where it fits, else what fits, at the least done (nothing fits). A
// time budget's last pass, cut (render_to_budget, the window).
int samples_in_time(int done, int next, double spent, double left);

class ProgressiveRender {
public:
    // A render of params (size, samples, noise) by schedule, from sample
    // `first` on with the sums of the samples before it (an empty image:
    // from 0). Adaptive when params.noise > 0, which needs a progressive
    // sampler, and then from 0 only.
    ProgressiveRender(const RenderSettings& params, Schedule schedule, int first = 0, Image sums = {});

    bool done() const;                           // every pixel has its samples, or has converged
    int samples_done() const { return first_; }  // of every active pixel
    int next_last() const;                       // the sample count once the next pass is done
    // The next pass: samples [samples_done(), next_last()) of every pixel
    // still active, added to the sums, image set to their means (tile by
    // tile: on_start when a worker takes one, on_tile when done). A
    // cancelled pass is not counted (samples_done() stays), but tiles it
    // finished hold its samples: go on only after a pass that completed,
    // or one cancelled before any tile ran.
    RenderResult next_pass(const Scene& scene, Image& image, const TileCallback& on_tile = {},
                           const std::atomic<bool>* cancel = nullptr, const TileCallback& on_start = {});

    // The render ends at spp samples (from samples_done() up to the planned
    // count): a time budget's last pass cut to what the time left holds.
    void stop_at(int spp);

    const Image& sums() const { return adaptive_ ? state_.sums : sums_; }
    bool adaptive() const { return adaptive_; }
    // Adaptive: the share of pixels that have converged, and the samples each took.
    double converged() const;
    std::vector<std::uint32_t> take_samples() { return std::move(state_.samples); }

    // How many passes a render of params by schedule takes at most (every
    // pixel active to the end): what a progress count plans for.
    static int pass_count(const RenderSettings& params, Schedule schedule);

private:
    static int next(int first, int spp, bool adaptive, Schedule schedule);

    RenderSettings params_;
    Schedule schedule_;
    bool adaptive_;
    int first_;
    int end_;  // the samples it ends at: params_.spp unless stop_at cut it
    Image sums_;
    AdaptiveState state_;
};

}  // namespace rt
