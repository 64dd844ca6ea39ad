#pragma once
// Rendering to a budget (--time T, --error E): the renderer chooses the
// method (integrator, light samples, light strategy) and the sample count
// from short pilot renders of the scene, instead of the user reading the
// accuracy charts.
//
// The candidates: Whitted and path tracing, each with 1 and 4 light samples
// by either light strategy, and the scene file's own method where it is
// none of these. Each renders a pilot: pixels of the image at its
// own resolution (patches of 4 x 4 on a jittered grid, in an order the seed
// shuffles, the same for every candidate), pilot_spp Sobol' samples as two
// independent streams (two scrambles), a seed of its own; the render uses
// Sobol' too. The pilots run in two rounds: pilot_first pixels each, then
// as many more (up to pilot_pixels) as the first round's time says fit in
// pilot_share of a time budget (all of them for an error target). Its
// noise: the two streams' difference estimates the variance of the pixel's
// mean at pilot_spp samples (independent replicates of a randomized
// quasi-Monte Carlo estimate); times pilot_spp it is taken as the variance
// of one sample, so the error after N samples is predicted as variance / N
// (Sobol' often converges faster, so this overstates the
// error of long renders). Its bias: the path-traced pilots
// together are an unbiased image of the full light transport, the Whitted
// pilots together Whitted's; their squared difference per patch mean, less
// both means' variance, estimates Whitted's squared bias (counted where it
// stands a standard error above 0, at least the square of what the images'
// mean difference is sure of; path tracing's is 0). Its cost: the
// pilot's work (box and object tests plus rays, a deterministic count)
// per sample per pixel, scaled to the full image, in seconds by the ratio
// of all pilots' wall time to their work.
//
// Errors are relative: the RMSE over pixels and channels divided by the
// image's mean radiance, from a path-traced render of the whole image at a
// quarter of its size and 4 samples per pixel. Predicted error after N
// samples: sqrt(bias^2 + variance / N). --time picks the least predicted
// error in the time left after the pilots; --error the least time whose
// predicted error meets the target.
#include <atomic>
#include <string>
#include <vector>

#include "render/render.h"
#include "scene/scene.h"
#include "scene/settings.h"

namespace rt {

struct BudgetSettings {
    float time = 0.0f;              // seconds (wall clock, this machine) for pilots and render; 0 = no time budget
    float error = 0.0f;             // target relative RMSE (0.01 = 1 %); 0 = no error target
    int pilot_pixels = 2304;        // the most pixels each pilot renders, in 4 x 4 patches spread over the image
    int pilot_first = 256;          // the pixels of the first round of pilots, whose time says how many more fit
    float pilot_share = 0.1f;       // --time: the share of the budget the pilots may take after their first round
    int pilot_spp = 8;              // pilot samples per pixel, even (the half-buffers)
    double seconds_per_work = 0.0;  // the cost scale; 0 = measured from the pilots (tests fix it; not without counters)
};

// One method the renderer weighed, with what its pilot measured.
struct BudgetCandidate {
    IntegratorKind integrator = IntegratorKind::Path;
    int light_samples = 1;
    LightStrategy light_strategy = LightStrategy::SolidAngle;
    bool own = false;             // the scene file's own method (weighed too when not among the others)
    double variance = 0.0;        // relative variance of one sample per pixel (error^2 x samples)
    double bias2 = 0.0;           // relative squared bias counted (0 unless significant)
    double bias2_measured = 0.0;  // its estimate as measured, and that estimate's standard error
    double bias2_se = 0.0;
    double work_per_spp = 0.0;     // the full image's work per sample per pixel
    double pilot_seconds = 0.0;    // the pilot's wall time
    int spp = 0;                   // the samples per pixel chosen for it
    double predicted_error = 0.0;  // relative RMSE predicted at spp
    double predicted_seconds = 0.0;
    bool meets = false;  // --error: predicted_error <= the target at some spp up to the most allowed
};

struct BudgetChoice {
    SceneSettings settings;                   // the scene's settings with the chosen method and spp
    std::vector<BudgetCandidate> candidates;  // in the order weighed
    std::size_t chosen = 0;                   // index into candidates
    double pilot_seconds = 0.0;               // all pilots' wall time
    int pilot_pixels = 0;                     // the pixels each pilot rendered (pilot_first and what the budget held)
    double mean = 0.0;                        // the path-traced pilots' mean radiance: errors are relative to it
    double seconds_per_work = 0.0;            // the cost scale used
    bool too_small = false;                   // --time: the time left after the pilots holds less than 1 spp
    bool unmet = false;                       // --error: no candidate meets the target; the least error is chosen
};

// The method's name as --stats and the window say it ("path tracing, sobol,
// 1 light sample, solid angle").
std::string method_text(const BudgetCandidate& c);

// Renders the pilots of every candidate on scene (prepared) and chooses.
// base: the scene's settings, the starting point (its size, seed, depths,
// clamp and threads are kept). Exactly one of budget.time and budget.error
// is > 0. Throws Cancelled when cancel is raised.
BudgetChoice choose_by_budget(const Scene& scene, const SceneSettings& base, const BudgetSettings& budget,
                              const std::atomic<bool>* cancel = nullptr);

// Renders settings.spp samples (a progressive sampler: any prefix of a
// pixel's samples is a sample set) in passes of doubling length; the pass
// that the measured rate says would end after deadline seconds from the
// call is cut to what fits, and the render stops there; at least one
// sample per pixel. The result's image is the
// mean of the samples taken; samples_done says how many.
RenderResult render_until(const Scene& scene, const RenderSettings& settings, double deadline, int& samples_done,
                          const TileCallback& on_tile = {}, const std::atomic<bool>* cancel = nullptr);

// --error's render: the chosen method as two independent Sobol' streams
// (scrambled by the seed and by another), in passes, until the estimated
// error meets target or each stream has max_spp / 2 samples per pixel. The
// two streams' difference estimates the variance of their mean (independent
// replicates of a randomized quasi-Monte Carlo estimate; Owen 1997,
// L'Ecuyer and Lemieux 2002), which one Sobol' render's half-buffers
// overstate: its even and odd samples fall in different strata. The
// estimate is sqrt(bias^2 + variance) / mean, with the bias from the
// pilots (choice) and the mean the render's own. The first pass is a quarter of settings.spp (the
// pilots' plan); each next one is what the estimate says the target needs,
// 5 % more, at most doubling the samples so far.
struct ErrorRender {
    RenderResult result;    // the image: the mean of both streams' samples
    int samples = 0;        // samples per pixel taken (both streams)
    double estimate = 0.0;  // the last estimated relative error
    bool met = false;       // estimate <= target
};
ErrorRender render_to_error(const Scene& scene, const RenderSettings& settings, const BudgetChoice& choice,
                            double target, int max_spp, const TileCallback& on_tile = {},
                            const std::atomic<bool>* cancel = nullptr);

// One line: what was chosen and why ("path tracing, sobol, 1 light sample,
// solid angle, 512 spp: estimated error 0.8 % at 4.1 s; Whitted's bias
// here is 6.5 %").
std::string choice_line(const BudgetChoice& c, const BudgetSettings& budget);

// --explain: a table of every candidate with its measured and predicted figures.
std::string explain_text(const BudgetChoice& c, const BudgetSettings& budget);

}  // namespace rt
