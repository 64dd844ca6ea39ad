#include "render/progressive.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "base/check.h"

namespace rt {

int samples_in_time(int done, int next, double spent, double left) {
    const double rate = done > 0 ? std::max(spent / done, 1e-12) : 0.0;
    if (!(rate * (next - done) > left)) return next;
    return done + int(std::min(double(next - done), std::floor(std::max(0.0, left) / rate)));
}

ProgressiveRender::ProgressiveRender(const RenderSettings& params, Schedule schedule, int first, Image sums)
    : params_(params),
      schedule_(schedule),
      adaptive_(params.noise > 0.0f),
      first_(first),
      end_(params.spp),
      sums_(sums.width > 0 ? std::move(sums) : Image(params.width, params.height)),
      state_(adaptive_ ? params.width : 0, adaptive_ ? params.height : 0) {
    RT_CHECK(!adaptive_ || progressive(params.sampler));  // the loader and the options refuse the others
    RT_CHECK(!adaptive_ || first == 0);
    RT_CHECK(sums_.width == params.width && sums_.height == params.height);
}

int ProgressiveRender::next(int first, int spp, bool adaptive, Schedule schedule) {
    if (adaptive) return adaptive_next(first, spp);
    if (schedule == Schedule::Whole) return spp;
    return std::min(spp, std::max(first + 1, 2 * first));
}

bool ProgressiveRender::done() const { return first_ >= end_ || (adaptive_ && state_.active_count == 0); }

int ProgressiveRender::next_last() const { return next(first_, end_, adaptive_, schedule_); }

RenderResult ProgressiveRender::next_pass(const Scene& scene, Image& image, const TileCallback& on_tile,
                                          const std::atomic<bool>* cancel, const TileCallback& on_start) {
    RT_CHECK(!done());
    const int last = next_last();
    RenderResult r = render_samples(scene, params_, first_, last, adaptive_ ? state_.sums : sums_, &image, on_tile,
                                    cancel, on_start, adaptive_ ? PassState{&state_.odd, &state_.active} : PassState{});
    if (r.cancelled) return r;
    if (adaptive_) adaptive_update(state_, last, params_.noise, params_.noise_floor);
    first_ = last;
    return r;
}

void ProgressiveRender::stop_at(int spp) {
    RT_CHECK(spp >= first_ && spp <= end_);
    end_ = spp;  // params_ keep their spp: a sampler's patterns may depend on it
}

double ProgressiveRender::converged() const {
    if (!adaptive_) return done() ? 1.0 : 0.0;
    return 1.0 - double(state_.active_count) / double(std::max<std::size_t>(1, state_.active.size()));
}

int ProgressiveRender::pass_count(const RenderSettings& params, Schedule schedule) {
    int n = 0;
    for (int done = 0; done < params.spp; done = next(done, params.spp, params.noise > 0.0f, schedule)) ++n;
    return n;
}

}  // namespace rt
