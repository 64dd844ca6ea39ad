#pragma once
// Rendering to a budget (--time T, --error E): the renderer chooses the
// method (integrator, light samples, light strategy) and the sample count
// from short pilot renders of the scene, instead of the user reading the
// accuracy charts.
//
// The candidates: Whitted and path tracing, each with 1 and 4 light samples
// by either light strategy, and the scene file's own method where it is
// none of these (without area lights one strategy, the file's; without
// area lights or an environment one count of light samples, the file's:
// the others would render the same method). Each renders a pilot: pixels of the image at its
// own resolution (patches of 4 x 4 on a jittered grid, in an order the seed
// shuffles, the same for every candidate), pilot_spp Sobol' samples as two
// independent streams (two scrambles), a seed of its own; the render uses
// Sobol' too. The pilots run in two rounds: pilot_first pixels each, then
// as many more (up to pilot_pixels) as the first round's time says fit in
// pilot_share of a time budget, or of the render time the first round
// predicts for an error target (the chosen one's cost per sample times
// the most samples a candidate of its integrator needs, Whitted's variance
// falling as samples^-1.5; every pilot
// pixel where Whitted's bias is near the target, unless they cost more
// than Whitted could save with its bias two standard errors down, and
// then Whitted is not weighed). Its
// noise: the two streams' difference estimates the variance of the pixel's
// mean at pilot_spp samples (independent replicates of a randomized
// quasi-Monte Carlo estimate); times pilot_spp it is taken as the variance
// of one sample, so the error after N samples is predicted as variance / N
// (Sobol' often converges faster, so this overstates the
// error of long renders). Of a pilot's n pixels, the n / 64 of the most
// variance count as the mean of those of its integrator's candidates:
// rare bright paths, the same for each of them, make most of it, and a
// pilot that missed them would be chosen for its luck. Its bias: the path-traced pilots
// together are an unbiased image of the full light transport, the Whitted
// pilots together Whitted's; their squared difference per patch mean, less
// both means' variance, estimates Whitted's squared bias (counted where it
// stands a standard error above 0, at least the square of what the images'
// mean difference is sure of; path tracing's is 0). Its cost: the
// pilot's work (box and object tests plus rays, a deterministic count)
// per sample per pixel, scaled to the full image, in seconds by the ratio
// of all pilots' wall time to their work, each candidate's weighted by its
// own pilot's seconds per work against that (within 0.7 to 1.4 of it).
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
    float time = 0.0f;        // seconds (wall clock, this machine) for pilots and render; 0 = no time budget
    float error = 0.0f;       // target relative RMSE (0.01 = 1 %); 0 = no error target
    int pilot_pixels = 2304;  // the most pixels each pilot renders (times the variants it stands for), in 4 x 4 patches
    int pilot_first = 256;    // the pixels of the first round of pilots, whose time says how many more fit
    float pilot_share =
        0.1f;  // the share of the budget (--error: the predicted render) pilots may take after their first round
    int pilot_spp = 8;              // pilot samples per pixel, even (the half-buffers)
    double seconds_per_work = 0.0;  // the cost scale; 0 = measured from the pilots (tests fix it; not without counters)
    float switch_factor = 2.0f;     // re-choose at this many times the predicted error (a Whitted render: any excess)
    float witness_share = 1.0f / 32.0f;  // the image's share (at least pilot_first pixels) the witness renders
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
    bool whitted_out = false;  // --error: Whitted's bias near the target, not worth settling: Whitted not weighed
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

// What a budget's render did (render_to_budget).
struct BudgetRender {
    RenderResult result;            // the image: one Sobol' stream (the seed's scramble)
    int samples = 0;                // its samples per pixel (twice that at doubled_share of the pixels)
    double doubled_share = 0.0;     // a time budget's last pass: the share of the pixels it took to 2 x samples
    double estimate = 0.0;          // the last estimated relative error (0 where only 1 sample per pixel ran)
    bool met = false;               // an error target: estimate <= the target
    std::size_t method = 0;         // the candidate that made the image: choice.chosen unless it switched
    bool switched = false;          // another method took over: after a miss, or a trial (below)
    bool missed = false;            // the check found the estimate over switch_factor times the prediction
    bool rechose = false;           // a Whitted render's estimate was over it, under that factor, and it switched
    int missed_at = 0;              // where it switched: the first method's samples per pixel,
    double missed_estimate = 0.0;   // its estimated error there,
    double missed_predicted = 0.0;  // and what the pilots had predicted at those samples
    double trial_bias =
        -1.0;               // Whitted's bias measured on a trial (Whitted's image against a path tracer's); < 0: none
    std::size_t tried = 0;  // the candidate on trial,
    int tried_at = 0;       // at the render's samples per pixel then
    double trial_variance =
        -1.0;      // a path tracer on trial: its variance over the whole image against its pilots' (< 0: none)
    int most = 0;  // the most samples per pixel allowed: max_spp, scaled by the plans after an error target's switch
};

// The render of a budget's choice in passes: the image is one Sobol'
// stream (the seed's scramble), render()'s at the same samples; the
// witness, an independent scramble of the same samples at
// budget.witness_share of the pixels (at least pilot_first; one per cell of
// a jittered grid), measures its error. At those pixels the two streams'
// difference estimates the variance of one stream's mean (independent
// replicates of a randomized quasi-Monte Carlo estimate; Owen 1997,
// L'Ecuyer and Lemieux 2002), which one stream's half-buffers overstate
// (its even and odd samples fall in different strata), and the mean of two
// streams of half the samples would give away Sobol's convergence (on
// original-next at 16 spp: 0.59 where one stream gives 0.40). The
// estimated error after a pass is sqrt(bias^2 + variance) / mean, the bias
// from the pilots, the mean the image's own.
// - A time budget (budget.time > 0): passes of 2, 2, 4, 8, ... samples
//   (1, 1, 2, ... where the plan is under 4) until deadline seconds from
//   the call; the pass the rate so far says
//   would end later is cut to what fits (the image's first sample always
//   runs: at least 1 sample per pixel), and the render stops at max_spp.
//   A Whitted render's cut pass from a power of two d instead takes d
//   more samples at the share of the pixels that fits (a hash of the seed
//   and the pixel picks them; samples says d, doubled_share the share):
//   Sobol' gains little between powers of two, and on Whitted's smooth
//   integrand it can lose (a lit plane: 23 spp at every pixel gave 2.3
//   times the error of 16 with 32 at 46 % of the pixels). The witness does
//   not run in that pass.
// - An error target: the first pass is the largest power of two within a
//   quarter of choice.settings.spp (the pilots' plan); each next one is
//   what the estimate says the target needs, 5 % more, at most doubling
//   the samples so far; the render stops when the estimate meets
//   budget.error (a Whitted render only after its trial, below), or at
//   max_spp times the plan of the method rendering over the first one's
//   (or of the plan its check measured, where more). A Whitted render's
//   estimate counts its heaviest pixels too: after each pass the 1/256
//   of the pixels with the most variance by the image stream's halves
//   join a set where the witness's stream runs as well (its samples
//   caught up), each counted at its own figure, the rest as the witness
//   grid's mean (a bright light's edge seen directly can hold most of
//   the variance in a few pixels the grid misses).
// - The check: after the first pass of budget.pilot_spp / 2 samples (a
//   pilot stream's) or more that ends at a power of two (between them, and
//   below that count, Sobol's variance is above the pilots' 1 / samples
//   extrapolation by design), where the estimate exceeds the pilots' prediction at those
//   samples by more than budget.switch_factor (a Whitted render: by any
//   factor), every candidate is predicted again with what the render
//   measured. The miss scales the
//   variances of the chosen method's integrator (light paths its pilots'
//   samples missed); the costs scale by the render's measured rate. For a time: the least error in
//   the time left (the samples so far kept for the method itself); for a
//   target: the least time to it. Where a path tracer wins, the render
//   starts again with it (once), its samples discarded: the two methods'
//   images have different means. The pilots' figures never switch to
//   Whitted: they measured its bias against path tracing's pilots, shown by
//   such a miss to have missed light.
// - Trials, once: the other integrator's candidate with the least
//   variance times cost renders the same image, and Whitted's bias is
//   measured between the two over the whole image (patches of 4 x 4
//   pixels, as the pilots'). A path tracer that missed at the check, with
//   no better path tracer, tries Whitted at its own samples, where Whitted's
//   pilots' bias (a floor) and variance could still win; the bias is taken
//   two standard errors up. A Whitted render, after its first pass of 2
//   samples or more, tries a path tracer at 2 samples per pixel (both its
//   streams at every pixel, 1 sample each: the product of their
//   differences from Whitted's image estimates the squared bias with no
//   variance to subtract), where that costs at most a tenth of the time
//   left and 5 % more predicted error (a tenth of the time for a target,
//   and always before a target's Whitted render stops, from 2 samples,
//   though refused at its first pass):
//   nothing else checks the bias the pilots measured. That path tracer's
//   variance over the whole image (its two streams' difference) caps its
//   pilots' figure, in the trial and at the check: the pilots' patches
//   hold a share of the pixels. Where the method on
//   trial is then predicted better, it goes on with the trial's samples
//   kept (the seed's stream; the witness's at the witness pixels);
//   otherwise the trial's time is lost (and not counted in the method's
//   rate), and a Whitted kept counts the larger of its pilots' bias and
//   the trial's. After any switch, the estimate counts the new method's
//   bias (a path tracer's: none).
BudgetRender render_to_budget(const Scene& scene, const BudgetChoice& choice, const BudgetSettings& budget,
                              double deadline, int max_spp, const TileCallback& on_tile = {},
                              const std::atomic<bool>* cancel = nullptr);

// The log's line for a switch ("switched from A to B after N spp: ...") or
// a trial that kept the method ("kept A after a trial of B ..."), empty
// without either.
std::string switch_line(const BudgetChoice& choice, const BudgetRender& r, const BudgetSettings& budget);

// One line: what was chosen and why ("path tracing, sobol, 1 light sample,
// solid angle, 512 spp: estimated error 0.8 % at 4.1 s; Whitted's bias
// here is 6.5 %").
std::string choice_line(const BudgetChoice& c, const BudgetSettings& budget);

// --explain: a table of every candidate with its measured and predicted figures.
std::string explain_text(const BudgetChoice& c, const BudgetSettings& budget);

}  // namespace rt
