// Rendering to a budget (render/budget.h): the choice is the seed's (the
// same inputs choose the same method and spp), a scene where Whitted is
// exact picks Whitted, cornell under a long budget picks path tracing (its
// Whitted bias is measured), a budget too small for any pass still renders
// one sample per pixel and says so, a pilot that missed its integrator's
// rare bright paths is not chosen for it, the pilots take their share of a
// time budget or an error target's render, the scene file's own method is
// weighed, a budget's image is one
// Sobol' stream (render()'s at its samples), an error target's render
// stops where its estimate meets the target and that estimate is its
// error, a render whose error misses the prediction switches
// to the method then predicted better, a path tracer's miss puts
// Whitted on trial against the render's image, a Whitted render's last
// pass ends at a power of two at a share of the pixels, and an error
// target's estimate counts the image's heaviest pixels and its bound
// follows its check. (The app's refusals of
// options that conflict with a budget: tests/app/test_app.cpp.)
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "helpers.h"
#include "render/budget.h"

using namespace rt;

namespace {

// One diffuse plane under a black sky, at 64 x 48: no interreflection, so
// Whitted's image is the full light transport. Under a point light
// (plane_scene), or a rectangular one (lit_plane_scene: Whitted's
// integrand, the pixel's and the light sample's dimensions with no
// shadows, is smooth, where Sobol' converges fastest).
const std::string plane_only = R"(
[render]
width = 64
height = 48
[camera]
position = [0, 2, -4]
look_at = [0, 0, 0]
[materials]
grey = { albedo = [0.5, 0.5, 0.5] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "grey"
)";
const std::string plane_scene = plane_only + R"(
[[light]]
position = [0, 3, 0]
intensity = 50
)";
const std::string lit_plane_scene = plane_only + R"(
[[light]]
type = "rect"
corner = [-1, 2, -1]
edge1 = [2, 0, 0]
edge2 = [0, 0, 2]
radiance = 5
)";

// The plane at 128 x 128 under a small, bright square light in view: the
// pixels on the light's edge (about 20, where a pixel's samples fall on
// and off it) make most of Whitted's variance, and a witness of 1 pixel in
// 32 holds few of them or none.
const std::string bright_edge_scene = plane_only + R"(
[[light]]
type = "rect"
corner = [-0.1, 0.5, 0]
edge1 = [0, 0.2, 0]
edge2 = [0.2, 0, 0]
radiance = 200
)";

// A time budget of `seconds`, or an error target, at a fixed cost scale
// (seconds per unit of work counted): the choice is the seed's.
BudgetSettings timed(float seconds) {
    BudgetSettings b;
    b.time = seconds;
    b.seconds_per_work = 1e-8;
    return b;
}
BudgetSettings targeted(float error) {
    BudgetSettings b;
    b.error = error;
    b.seconds_per_work = 1e-8;
    return b;
}

test::Loaded cornell() {
    test::Loaded s = load_scene(test::source_path("scenes/cornell.toml"));
    s.render.width = 64;
    s.render.height = 64;
    s.prepare(s.render);
    return s;
}

// The settings at 16 x 16 and spp samples with candidate c's method.
SceneSettings with_method(const SceneSettings& from, const BudgetCandidate& c, int spp) {
    SceneSettings out = test::sized(from, 16, 16, spp);
    out.integrator = c.integrator;
    out.light_samples = c.light_samples;
    out.light_strategy = c.light_strategy;
    return out;
}

// The plane at 16 x 16 in 16 tiles (both threads).
test::Loaded small_plane() {
    test::Loaded s = test::scene_from(plane_scene);
    s.render.width = s.render.height = 16;
    s.render.tile = 4;
    return s;
}

// The first Whitted candidate.
std::size_t first_whitted(const BudgetChoice& c) {
    const auto it = std::find_if(c.candidates.begin(), c.candidates.end(),
                                 [](const BudgetCandidate& k) { return k.integrator == IntegratorKind::Whitted; });
    return std::size_t(it - c.candidates.begin());
}

// The plane's choice with Whitted (its first candidate) chosen, every method's
// variance understated a hundredfold and its bias (the pilots' 0.09 %,
// their noise) set to 0: that bias would hold the prediction above what
// one Sobol' stream measures at 8 spp, which is far below the pilots' 1 /
// samples rate on the plane.
BudgetChoice understated_whitted(const test::Loaded& s, const BudgetSettings& b) {
    BudgetChoice c = choose_by_budget(s, s.render, b);
    c.chosen = first_whitted(c);
    for (BudgetCandidate& k : c.candidates) {
        k.variance /= 100.0;
        k.bias2 = 0.0;
    }
    return c;
}

// The plane's choice with Whitted (its first candidate) chosen and every
// bias set to 0: Whitted's variance times whitted_scale, at its pilots'
// cost; each path tracer's variance path_variance(its own, Whitted's), at
// path_cost times Whitted's cost (set by hand: the counts differ in a
// build without counters, where the pilots' costs are timed).
template <class F>
BudgetChoice plane_whitted_by_hand(const test::Loaded& s, const BudgetSettings& b, double whitted_scale,
                                   F path_variance, double path_cost) {
    BudgetChoice c = choose_by_budget(s, s.render, b);
    c.chosen = first_whitted(c);
    const BudgetCandidate w = c.candidates[c.chosen];
    for (BudgetCandidate& k : c.candidates) {
        k.bias2 = 0.0;
        const bool whitted = k.integrator == IntegratorKind::Whitted;
        k.variance = whitted ? whitted_scale * k.variance : path_variance(k.variance, w.variance);
        k.work_per_spp = (whitted ? 1.0 : path_cost) * w.work_per_spp;
    }
    return c;
}

// A budget's image is one Sobol' stream: render()'s of the same settings
// (the seed's scramble) at its samples per pixel. (The witness's stream
// only measures the error.)
void expect_one_stream(const Image& got, const Scene& s, const SceneSettings& one) {
    const RenderResult x = render(s, one);
    for (std::size_t i = 0; i < x.image.pixels.size(); ++i)
        for (int ch = 0; ch < 3; ++ch) {
            const float want = x.image.pixels[i][ch];
            ASSERT_NEAR(got.pixels[i][ch], want, 1e-5f * (1.0f + want)) << i;
        }
}

}  // namespace

TEST(Budget, TheChoiceIsTheSeeds) {
    const test::Loaded s = cornell();
    BudgetSettings b;
    b.error = 0.05f;
    b.seconds_per_work = 1e-8;  // a fixed cost scale: the pilots' counts alone decide
    const BudgetChoice one = choose_by_budget(s, s.render, b), two = choose_by_budget(s, s.render, b);
    ASSERT_EQ(one.candidates.size(), two.candidates.size());
    for (std::size_t k = 0; k < one.candidates.size(); ++k) {
        EXPECT_EQ(one.candidates[k].variance, two.candidates[k].variance) << k;
        EXPECT_EQ(one.candidates[k].bias2, two.candidates[k].bias2) << k;
    }
    // The cost is a count of the work where counters are compiled in; a
    // build without them (RT_STATS=OFF) times the pilots instead.
    if (RT_STATS) {
        EXPECT_EQ(one.chosen, two.chosen);
        EXPECT_EQ(one.settings.spp, two.settings.spp);
        for (std::size_t k = 0; k < one.candidates.size(); ++k)
            EXPECT_EQ(one.candidates[k].work_per_spp, two.candidates[k].work_per_spp) << k;
    }
    // Another seed measures other pilots.
    SceneSettings other = s.render;
    other.seed = 99;
    const BudgetChoice three = choose_by_budget(s, other, b);
    EXPECT_NE(three.candidates[0].variance, one.candidates[0].variance);
}

// Where Whitted's bias is near an error target, the pilots settle it with
// every pilot pixel only where that costs less than Whitted could save;
// else Whitted is not weighed. Default at 128 x 128 for 0.3: Whitted's
// bias is 30.3 % (its render at 2048 spp), every pilot pixel took 0.1 s
// where the path tracer's whole render takes 0.12 s (2.4 times the
// oracle's time in all).
TEST(Budget, ABiasNotWorthSettlingLeavesWhittedOut) {
    test::Loaded s = load_scene(test::source_path("scenes/default.toml"));
    s.render.width = s.render.height = 128;
    s.prepare(s.render);
    BudgetSettings b = targeted(0.3f);
    const BudgetChoice c = choose_by_budget(s, s.render, b);
    EXPECT_TRUE(c.whitted_out) << explain_text(c, b);
    EXPECT_EQ(c.candidates[c.chosen].integrator, IntegratorKind::Path) << explain_text(c, b);
    EXPECT_LT(c.pilot_pixels, b.pilot_pixels);
    for (const BudgetCandidate& k : c.candidates) EXPECT_TRUE(k.integrator == IntegratorKind::Path || !k.meets);
    EXPECT_NE(choice_line(c, b).find("not weighed"), std::string::npos) << choice_line(c, b);
    // Where the path tracers' render is long, settling it is worth every
    // pilot pixel: cornell at 128 x 128 for 0.3 (its path tracer's render
    // about 0.5 s, every pilot pixel about 0.15 s).
    test::Loaded box = load_scene(test::source_path("scenes/cornell.toml"));
    box.render.width = box.render.height = 128;
    box.prepare(box.render);
    const BudgetChoice d = choose_by_budget(box, box.render, b);
    EXPECT_FALSE(d.whitted_out) << explain_text(d, b);
    EXPECT_EQ(d.pilot_pixels, b.pilot_pixels) << explain_text(d, b);
}

TEST(Budget, WhereWhittedIsExactItIsChosen) {
    const test::Loaded s = test::scene_from(plane_scene);
    for (const bool by_time : {true, false}) {
        BudgetSettings b;
        (by_time ? b.time : b.error) = by_time ? 5.0f : 0.01f;
        b.seconds_per_work = 1e-8;
        const BudgetChoice c = choose_by_budget(s, s.render, b);
        EXPECT_EQ(c.settings.integrator, IntegratorKind::Whitted) << explain_text(c, b);
        for (const BudgetCandidate& k : c.candidates) {  // what it is sure of: under 0.1 %
            if (k.integrator == IntegratorKind::Whitted) {
                EXPECT_LT(std::sqrt(k.bias2), 1e-3) << explain_text(c, b);
            }
        }
    }
}

TEST(Budget, CornellUnderALongBudgetIsPathTraced) {
    const test::Loaded s = cornell();
    BudgetSettings b;
    b.time = 60.0f;
    const BudgetChoice c = choose_by_budget(s, s.render, b);
    EXPECT_EQ(c.settings.integrator, IntegratorKind::Path) << explain_text(c, b);
    // Whitted misses the interreflection: a bias the pilots are sure of.
    for (const BudgetCandidate& k : c.candidates) {
        if (k.integrator == IntegratorKind::Whitted) {
            EXPECT_GT(k.bias2, 0.01) << explain_text(c, b);
        }
    }
    EXPECT_NE(choice_line(c, b).find("Whitted's bias here is"), std::string::npos) << choice_line(c, b);
}

TEST(Budget, ABudgetTooSmallStillRendersOneSamplePerPixel) {
    const test::Loaded s = cornell();
    BudgetSettings b;
    b.time = 1e-6f;
    const BudgetChoice c = choose_by_budget(s, s.render, b);
    EXPECT_TRUE(c.too_small);
    EXPECT_EQ(c.settings.spp, 1);
    EXPECT_NE(choice_line(c, b).find("1 sample per pixel"), std::string::npos) << choice_line(c, b);
    const BudgetRender r = render_to_budget(s, c, b, 0.0, 65536);
    EXPECT_EQ(r.samples, 1);
    EXPECT_FALSE(r.switched);
    ASSERT_EQ(r.result.image.pixels.size(), std::size_t(64 * 64));
}

// A budget's image is one Sobol' stream of all its samples, not the mean
// of two independent streams of half as many: Sobol' converges faster
// than 1 / samples, and two streams of 8 gave original-next's Whitted an
// error of 0.59 where one of 16 gives 0.40.
TEST(Budget, ABudgetsImageIsOneSobolStream) {
    test::Loaded s = cornell();
    s.render.width = s.render.height = 16;
    BudgetSettings b;
    b.error = 1e-6f;  // out of reach: the render goes to its most samples
    b.seconds_per_work = 1e-8;
    const BudgetChoice c = choose_by_budget(s, s.render, b);
    const BudgetRender r = render_to_budget(s, c, b, 0.0, 16);
    EXPECT_FALSE(r.met);
    ASSERT_EQ(r.samples, 16);
    expect_one_stream(r.result.image, s, test::sized(c.settings, 16, 16, 16));
}

// Rare bright paths (cornell's caustics through its glass sphere) make
// most of a path tracer's variance, the same for each of its candidates:
// a pilot that missed them must not show a fraction of its siblings'
// figure, or it is chosen for the luck of its pilot. From the first
// round's 256 pixels each at this seed (a loose target takes no more),
// path tracing with 1 light sample by solid angle measured 0.05 where the
// others measured 1.2 to 4.1.
TEST(Budget, APilotThatMissedTheRarePathsIsNotChosenForIt) {
    const test::Loaded s = cornell();
    BudgetSettings b;
    b.error = 0.9f;
    const BudgetChoice c = choose_by_budget(s, s.render, b);
    ASSERT_EQ(c.pilot_pixels, b.pilot_first);
    std::vector<double> path;
    for (const BudgetCandidate& o : c.candidates)
        if (o.integrator == IntegratorKind::Path) path.push_back(o.variance);
    ASSERT_EQ(path.size(), 4u);
    std::sort(path.begin(), path.end());
    EXPECT_GT(path.front(), 0.25 * path[2]) << explain_text(c, b);
}

// The pilots' first round costs what it costs; the second takes only what
// pilot_share of a time budget holds (at a fixed cost scale, a count), or
// of the render time the first round predicts for an error target (its
// slowest candidate's): a loose target's render (a few spp) costs less than
// the first round, a tight one's (about 1600 spp) many times every pilot
// pixel's, and where Whitted's bias is near the target all of them run.
TEST(Budget, PilotsTakeTheirShareOfATimeBudget) {
    const test::Loaded s = cornell();
    BudgetSettings b;
    b.time = 1e-3f;  // a thousandth of a second: the first round (about 10 ms) is all
    const BudgetChoice small = choose_by_budget(s, s.render, b);
    EXPECT_EQ(small.pilot_pixels, b.pilot_first);
    b.time = 1e4f;
    const BudgetChoice large = choose_by_budget(s, s.render, b);
    EXPECT_EQ(large.pilot_pixels, b.pilot_pixels);
    b.time = 0.0f;
    b.error = 0.05f;
    const BudgetChoice tight = choose_by_budget(s, s.render, b);
    EXPECT_EQ(tight.pilot_pixels, b.pilot_pixels) << explain_text(tight, b);
    b.error = 0.9f;
    const BudgetChoice loose = choose_by_budget(s, s.render, b);
    EXPECT_EQ(loose.pilot_pixels, b.pilot_first) << explain_text(loose, b);
    // Whitted's bias (about 25 %) near the target: every pilot pixel
    // measures it, or (where they would cost more than Whitted could save)
    // Whitted is not weighed (ABiasNotWorthSettlingLeavesWhittedOut).
    b.error = 0.3f;
    const BudgetChoice near = choose_by_budget(s, s.render, b);
    EXPECT_TRUE(near.pilot_pixels == b.pilot_pixels || near.whitted_out) << explain_text(near, b);
    // In between, at a fixed cost scale (a count of the work, where
    // counters are compiled in): the second round takes what the share
    // leaves, twice the first round's cost here.
    if (!RT_STATS) return;
    b.seconds_per_work = 1e-8;
    b.error = 0.0f;
    b.time = 1e-3f;
    // The first round's counts (a measured scale weights each candidate's by its time).
    const BudgetChoice counted = choose_by_budget(s, s.render, b);
    double first_round = 0.0;
    for (const BudgetCandidate& c : counted.candidates)
        first_round += c.work_per_spp * b.pilot_spp * counted.pilot_pixels / (64.0 * 64.0) * b.seconds_per_work;
    b.time = float(3.0 * first_round / double(b.pilot_share));
    const BudgetChoice mid = choose_by_budget(s, s.render, b);
    EXPECT_NEAR(mid.pilot_pixels, 3 * b.pilot_first, 16) << explain_text(mid, b);
}

// The scene file's method is its starting point: cornell's 8 light samples
// (Whitted) are weighed beside the eight others, and marked.
TEST(Budget, TheScenesOwnMethodIsWeighed) {
    const test::Loaded s = cornell();
    ASSERT_EQ(s.render.light_samples, 8);
    BudgetSettings b = targeted(0.05f);
    const BudgetChoice c = choose_by_budget(s, s.render, b);
    ASSERT_EQ(c.candidates.size(), 9u);
    EXPECT_TRUE(c.candidates.back().own);
    EXPECT_EQ(c.candidates.back().light_samples, 8);
    EXPECT_EQ(c.candidates.back().integrator, s.render.integrator);
    for (std::size_t k = 0; k + 1 < c.candidates.size(); ++k) EXPECT_FALSE(c.candidates[k].own) << k;
    EXPECT_NE(explain_text(c, b).find("+Whitted, sobol, 8 light samples"), std::string::npos) << explain_text(c, b);
    // One of the eight when it is among them: no ninth.
    SceneSettings one = s.render;
    one.light_samples = 4;
    const BudgetChoice d = choose_by_budget(s, one, b);
    EXPECT_EQ(d.candidates.size(), 8u);
    EXPECT_EQ(std::count_if(d.candidates.begin(), d.candidates.end(), [](const BudgetCandidate& k) { return k.own; }),
              1);
}

// Only what the scene's lights tell apart is weighed: the light strategy
// places area lights' samples alone, light samples are taken of area
// lights and the environment alone. Under a point light (the plane) the
// eight variants are two methods, whose pilots render the pixels of the
// four each stands for (all 3072 here, where eight pilots had 2240 each);
// under materials' environment, four (1 and 4 light samples).
TEST(Budget, OnlyWhatTheScenesLightsTellApartIsWeighed) {
    BudgetSettings b = timed(1e4f);
    const test::Loaded plane = test::scene_from(plane_scene);
    const BudgetChoice c = choose_by_budget(plane, plane.render, b);
    ASSERT_EQ(c.candidates.size(), 2u) << explain_text(c, b);
    EXPECT_EQ(c.candidates[0].integrator, IntegratorKind::Path);
    EXPECT_EQ(c.candidates[1].integrator, IntegratorKind::Whitted);
    for (const BudgetCandidate& k : c.candidates) {
        EXPECT_TRUE(k.own || k.integrator != plane.render.integrator);
        EXPECT_EQ(k.light_samples, plane.render.light_samples);
        EXPECT_EQ(k.light_strategy, plane.render.light_strategy);
    }
    EXPECT_EQ(c.pilot_pixels, 64 * 48);
    test::Loaded sky = load_scene(test::source_path("scenes/materials.toml"));
    sky.render.width = sky.render.height = 16;
    sky.prepare(sky.render);
    b.time = 1e-3f;
    const BudgetChoice d = choose_by_budget(sky, sky.render, b);
    ASSERT_EQ(d.candidates.size(), 4u) << explain_text(d, b);
    for (const BudgetCandidate& k : d.candidates) EXPECT_EQ(k.light_strategy, sky.render.light_strategy);
    EXPECT_EQ(d.candidates[0].light_samples, 1);
    EXPECT_EQ(d.candidates[1].light_samples, 4);
}

// --error's render stops when its estimate (the witness's) meets the
// target, and that estimate is the error against a converged image.
TEST(Budget, AnErrorTargetStopsWhereItsEstimateMeetsIt) {
    test::Loaded s = cornell();
    s.render.width = s.render.height = 16;
    s.render.tile = 4;                           // 16 tiles: both threads
    s.render.integrator = IntegratorKind::Path;  // the truth
    BudgetSettings b = targeted(0.2f);
    const BudgetChoice c = choose_by_budget(s, s.render, b);
    const BudgetRender e = render_to_budget(s, c, b, 0.0, 8 * c.settings.spp);
    EXPECT_TRUE(e.met) << e.estimate;
    EXPECT_FALSE(e.switched) << switch_line(c, e, b);
    EXPECT_LE(e.estimate, b.error);
    EXPECT_GE(e.samples, 2);
    EXPECT_LE(e.samples, 8 * c.settings.spp);
    // The error against a reference of 1024 spp (its own error about a
    // fourteenth of the target's).
    SceneSettings ref = test::sized(s.render, 16, 16, 1024);
    ref.sampler = SamplerKind::Sobol;
    const RenderResult truth = render(s, ref);
    double sq = 0.0, mean = 0.0;
    for (std::size_t i = 0; i < truth.image.pixels.size(); ++i)
        for (int ch = 0; ch < 3; ++ch) {
            const double d = double(e.result.image.pixels[i][ch]) - double(truth.image.pixels[i][ch]);
            sq += d * d;
            mean += double(truth.image.pixels[i][ch]);
        }
    const double n = 3.0 * double(truth.image.pixels.size());
    const double achieved = std::sqrt(sq / n) / (mean / n);
    // Measured: 0.138 where 0.126 was estimated at 256 spp (the reference's own noise included).
    EXPECT_LT(achieved, 1.5 * b.error) << "estimated " << e.estimate << " at " << e.samples << " spp";
    EXPECT_GT(achieved, 0.5 * e.estimate) << "at " << e.samples << " spp";
    // Where Whitted's bias alone exceeds the target, the render goes to its
    // most samples and says the target is not met.
    BudgetChoice w = c;
    w.candidates[w.chosen].bias2 = 0.1 * 0.1;
    BudgetSettings tight = b;
    tight.error = 0.05f;
    const BudgetRender u = render_to_budget(s, w, tight, 0.0, 16);
    EXPECT_FALSE(u.met);
    EXPECT_EQ(u.samples, 16);
    EXPECT_GE(u.estimate, 0.1);
}

// Where the render's error is far above what the pilots predicted at
// their own samples, the render predicts every method again with what it
// measured, and switches to path tracing where it is now predicted better:
// for a target the least time to it, for a time the least error in the
// time left (far off here: the render stops at its most samples first).
// Here every method's variance is understated a hundredfold, on the plane
// where Whitted is exact and chosen; the miss scales the figures of
// Whitted's methods alone (its integrator's).
TEST(Budget, AMissedPredictionSwitchesToPathTracing) {
    const test::Loaded s = small_plane();
    for (const bool by_time : {false, true}) {
        BudgetSettings b;
        (by_time ? b.time : b.error) = by_time ? 1e4f : 0.001f;
        b.seconds_per_work = 1e-8;
        // Whitted, as the pilots choose it for the target where counters
        // count the costs (WhereWhittedIsExactItIsChosen), and for the time
        // as if (its bias 0.09 % loses to path tracing at 1e4 s).
        BudgetChoice c = understated_whitted(s, b);
        ASSERT_EQ(c.candidates[c.chosen].integrator, IntegratorKind::Whitted) << explain_text(c, b);
        c.settings.spp = 32;  // a first pass of the pilots' 8 samples, then the check
        const BudgetRender r = render_to_budget(s, c, b, by_time ? 1e4 : 0.0, by_time ? 64 : 4096);
        ASSERT_TRUE(r.switched) << by_time << " estimated " << r.estimate << " at " << r.samples << "\n"
                                << explain_text(c, b);
        EXPECT_EQ(c.candidates[r.method].integrator, IntegratorKind::Path);
        EXPECT_GT(r.missed_estimate, b.switch_factor * r.missed_predicted);
        const std::string line = switch_line(c, r, b);
        EXPECT_EQ(line.rfind("switched from Whitted", 0), 0u) << line;
        EXPECT_NE(line.find(" to path tracing"), std::string::npos) << line;
        // The image is the new method's alone: for the time, its 64 samples
        // (the most allowed); for the target, what meets it.
        if (by_time) {
            EXPECT_EQ(r.samples, 64);
        } else {
            EXPECT_TRUE(r.met) << r.estimate;
        }
        // With the pilots' own figures the same render keeps its method.
        const BudgetChoice honest = choose_by_budget(s, s.render, b);
        const BudgetRender kept = render_to_budget(s, honest, b, by_time ? 1e4 : 0.0, 64);
        EXPECT_FALSE(kept.switched) << switch_line(honest, kept, b);
    }
}

// The check comes at a pilot stream's samples (4 of the pilots' 8): the
// pilots measured streams of 4, the render's first 4 samples are one such.
// Checked at 8 only, a render of 6 spp (default's path tracer at its own
// 0.13 s) was never checked. The plane as above, at most 6 spp, Whitted's
// variance understated a hundredfold more, so that the path tracer's trial
// after 2 samples (Whitted's pilots' variance against the path tracer's:
// both are exact here) keeps Whitted.
TEST(Budget, TheCheckComesAtAPilotStreamsSamples) {
    const test::Loaded s = small_plane();
    BudgetSettings b = timed(1e4f);
    BudgetChoice c = understated_whitted(s, b);
    ASSERT_EQ(c.candidates[c.chosen].integrator, IntegratorKind::Whitted) << explain_text(c, b);
    for (BudgetCandidate& k : c.candidates)
        if (k.integrator == IntegratorKind::Whitted) k.variance /= 100.0;
    const BudgetRender r = render_to_budget(s, c, b, 1e4, 6);
    ASSERT_TRUE(r.switched) << r.estimate << " at " << r.samples << "\n" << explain_text(c, b);
    EXPECT_TRUE(r.missed);
    EXPECT_EQ(r.missed_at, 4);
    EXPECT_EQ(c.candidates[r.method].integrator, IntegratorKind::Path);
}

// A Whitted render whose error at the check is over the prediction by
// less than switch_factor still predicts every method again, and switches
// where a path tracer is then predicted better: Whitted's and a path
// tracer's variance per unit time can be close (materials: 81 at 1 unit
// against 30 at 2.6), and Whitted's pilots put its figure at 40 where the
// check measured 94, 1.48 times the error, under the factor (1.49 times
// the oracle's error at the scene's own time). The plane: Whitted's
// variance understated 3 times (1.7 times the error), the path tracers'
// set to half of Whitted's true figure, their cost to 1.5 times
// Whitted's (as counted: 1469 against 990 per sample; set by hand for
// builds without counters). The trial at 2 samples compares the two at
// the most samples allowed (64), the pilots' figures, and keeps Whitted
// (1 / 3 against 1 / 2); the check compares them per unit time, with
// Whitted's measured (1 against 0.75).
TEST(Budget, AWhittedRenderOverItsPredictionChoosesAgain) {
    const test::Loaded s = small_plane();
    BudgetSettings b = timed(1e4f);
    const BudgetChoice c = plane_whitted_by_hand(
        s, b, 1.0 / 3.0, [](double, double whitted) { return 0.5 * whitted; }, 1.5);
    const BudgetRender r = render_to_budget(s, c, b, 1e4, 64);
    ASSERT_TRUE(r.switched) << r.estimate << " at " << r.samples << "\n" << explain_text(c, b);
    EXPECT_FALSE(r.missed);
    EXPECT_TRUE(r.rechose);
    EXPECT_EQ(r.missed_at, 4);
    EXPECT_GT(r.missed_estimate, r.missed_predicted);
    EXPECT_LT(r.missed_estimate, b.switch_factor * r.missed_predicted);
    EXPECT_EQ(c.candidates[r.method].integrator, IntegratorKind::Path);
    const std::string line = switch_line(c, r, b);
    EXPECT_NE(line.find("a Whitted render chooses again at any excess"), std::string::npos) << line;
}

// A path tracer's trial over the whole image caps its pilots' variance,
// in the trial and at the check: the pilots' patches hold a share of the
// pixels, and on materials 4,608 of them put a path tracer's variance at
// 16 to 61 (about 30 in long renders), so Whitted was kept at 1.06 times
// the path tracer's error. On the plane the trial's 1 sample a stream
// measures the path tracer's variance M at about 27 times its pilots' P
// (Sobol's gain at 8 samples) and 32 times Whitted's W: here P is
// overstated a thousandfold (37 M), the path tracers' cost set to a
// hundredth of Whitted's (by hand: the counts differ without counters).
// With Whitted's figure W / 3, the trial keeps Whitted (both at the most
// samples, 64: the variances alone, M against W / 3) and its check (1.7
// times the prediction) chooses again, by variance times cost: a path
// tracer, by its trial's figure (M / 100 against W; the pilots' 12 W).
// With Whitted's figure 100 W, the trial itself switches (M against 100
// W; the pilots' 1200 W). Before, the pilots' figure stood, and Whitted
// was kept both ways.
TEST(Budget, APathTracersTrialCapsItsPilotsVariance) {
    const test::Loaded s = small_plane();
    for (const double whitted_scale : {1.0 / 3.0, 100.0}) {
        BudgetSettings b = timed(1e4f);
        const BudgetChoice c = plane_whitted_by_hand(
            s, b, whitted_scale, [](double own, double) { return 1000.0 * own; }, 0.01);
        const BudgetRender r = render_to_budget(s, c, b, 1e4, 64);
        ASSERT_TRUE(r.switched) << whitted_scale << ": " << switch_line(c, r, b) << "\n" << explain_text(c, b);
        EXPECT_EQ(c.candidates[r.method].integrator, IntegratorKind::Path);
        EXPECT_EQ(r.method, r.tried);  // the path tracer on trial
        EXPECT_GE(r.trial_variance, 0.0);
        EXPECT_LT(r.trial_variance, 0.1);  // measured: 0.027
        EXPECT_FALSE(r.missed);
        EXPECT_EQ(r.rechose, whitted_scale < 1.0);
        EXPECT_EQ(r.missed_at, whitted_scale < 1.0 ? 4 : 2);
        const std::string line = switch_line(c, r, b);
        EXPECT_NE(line.find("the path tracer's variance over the whole image"), std::string::npos) << line;
    }
}

// Whitted on trial: on cornell with path tracing's variance understated a
// hundredfold and a Whitted made exact by hand, the render tries Whitted,
// measures its bias against the render's image, and keeps path tracing.
// The pilots measure Whitted's bias against path tracing's pilots, and such
// a miss says they missed light (on glass they put it at 29 %, where
// Whitted's error came out at 100 %).
TEST(Budget, AWhittedOnTrialIsMeasuredAgainstTheRender) {
    test::Loaded s = cornell();
    s.render.width = s.render.height = 16;
    s.render.tile = 4;
    s.render.integrator = IntegratorKind::Path;
    BudgetSettings b = targeted(0.25f);
    BudgetChoice c = choose_by_budget(s, s.render, b);
    ASSERT_EQ(c.candidates[c.chosen].integrator, IntegratorKind::Path) << explain_text(c, b);
    c.candidates[c.chosen].variance /= 100.0;
    c.settings.spp = 64;
    // Whitted's cost set by hand to what counters give (6412 against 17657
    // per sample), so the trial runs in every build: without counters
    // (RT_STATS=OFF) the pilots' costs are timed.
    const double path_work = c.candidates[c.chosen].work_per_spp;
    for (BudgetCandidate& k : c.candidates)
        if (k.integrator == IntegratorKind::Whitted) {
            k.bias2 = 0.0;
            k.work_per_spp = 0.4 * path_work;
        }
    const BudgetRender r = render_to_budget(s, c, b, 0.0, 4096);
    EXPECT_EQ(c.candidates[r.method].integrator, IntegratorKind::Path) << switch_line(c, r, b);
    // Whitted's bias here is 32 % (its render at 1024 spp against path
    // tracing's at 16384); the trial found it where the pilots' figure was 0,
    // above the target.
    EXPECT_GT(r.trial_bias, 0.15);
}

// Where Whitted is exact (the plane) and a path tracer chosen by hand
// misses its prediction, the trial finds Whitted's bias near 0 and the
// render goes on with Whitted, the trial's samples kept: the image is
// Whitted's one stream.
TEST(Budget, AWhittedTrialCanTakeOver) {
    const test::Loaded s = small_plane();
    BudgetSettings b = targeted(0.002f);
    BudgetChoice c = choose_by_budget(s, s.render, b);
    c.chosen = 0;
    ASSERT_EQ(c.candidates[c.chosen].integrator, IntegratorKind::Path) << explain_text(c, b);
    // The costs set by hand, so the choice is the same in every build:
    // without counters (RT_STATS=OFF) the pilots' costs are timed, and which
    // path tracer came out fastest was the machine's noise. The other path
    // tracers are as noisy and twice as costly, so none is predicted better;
    // Whitted costs two thirds of the chosen one (as counted: 990 against
    // 1469 per sample), and its variance is a tenth of its pilots': the path
    // tracer's is measured on one Sobol' stream, which beats the pilots'
    // 1 / samples rate (4.6 times at 8 spp), Whitted's is not.
    const BudgetCandidate chosen = c.candidates[c.chosen];
    for (std::size_t k = 0; k < c.candidates.size(); ++k) {
        BudgetCandidate& o = c.candidates[k];
        if (o.integrator == IntegratorKind::Whitted) {
            o.work_per_spp = chosen.work_per_spp * 2.0 / 3.0;
            o.variance /= 10.0;
        } else {
            o.variance = chosen.variance / 100.0;
            if (k != c.chosen) o.work_per_spp = 2.0 * chosen.work_per_spp;
        }
    }
    c.settings.spp = 32;  // a first pass of the pilots' 8 samples, then the check
    const BudgetRender r = render_to_budget(s, c, b, 0.0, 4096);
    ASSERT_TRUE(r.switched) << r.estimate << " at " << r.samples << "\n" << explain_text(c, b);
    const BudgetCandidate& w = c.candidates[r.method];
    EXPECT_EQ(w.integrator, IntegratorKind::Whitted);
    EXPECT_GE(r.trial_bias, 0.0);
    EXPECT_LT(r.trial_bias, 0.01);
    EXPECT_TRUE(r.met) << r.estimate;
    const std::string line = switch_line(c, r, b);
    EXPECT_EQ(line.rfind("switched from path tracing", 0), 0u) << line;
    EXPECT_NE(line.find("on trial"), std::string::npos) << line;
    expect_one_stream(r.result.image, s, with_method(c.settings, w, r.samples));
}

// Whitted chosen with a bias the pilots understated (set to 0 by hand on
// cornell, where it is 32 %): its render does not miss its prediction, but
// a path tracer on trial at 2 samples per pixel measures the bias, and
// the render goes on with the path tracer, the trial's samples kept.
TEST(Budget, APathTracerOnTrialChecksWhittedsBias) {
    test::Loaded s = cornell();
    s.render.width = s.render.height = 16;
    s.render.tile = 4;
    BudgetSettings b = timed(1e4f);
    BudgetChoice c = choose_by_budget(s, s.render, b);
    c.chosen = 4;
    ASSERT_EQ(c.candidates[c.chosen].integrator, IntegratorKind::Whitted) << explain_text(c, b);
    for (BudgetCandidate& k : c.candidates)
        if (k.integrator == IntegratorKind::Whitted) k.bias2 = 0.0;
    const BudgetRender r = render_to_budget(s, c, b, 1e4, 64);
    ASSERT_TRUE(r.switched) << r.estimate << " at " << r.samples << ", trial " << r.trial_bias << "\n"
                            << explain_text(c, b);
    EXPECT_FALSE(r.missed);
    const BudgetCandidate& p = c.candidates[r.method];
    EXPECT_EQ(p.integrator, IntegratorKind::Path);
    // 26 % of the 29 % (4 x 4 patches; 33 % per pixel) at this seed, from
    // 2 samples of each on 16 patches (a floor before, 14 %).
    EXPECT_GT(r.trial_bias, 0.1);
    const std::string line = switch_line(c, r, b);
    EXPECT_NE(line.find("on trial, Whitted's bias against the path tracer's image was"), std::string::npos) << line;
    ASSERT_EQ(r.samples, 64);
    expect_one_stream(r.result.image, s, with_method(c.settings, p, 64));
}

// A Whitted image's error is relative to the path-traced mean, as every
// error here is (the truth's, from the choice), not to its own mean, which
// is low by its bias: relative to that, default's estimate at 200 spp was
// 37 % where its error came out at 30 %, and the render never met its
// target. On cornell with Whitted's bias set to 10 % by hand and a target
// out of reach, the estimate at the most samples is that 10 % and the
// noise left (against its own mean, over 15 %): 12.5 %, where its image
// against Whitted's at 8192 spp gives 13.4 %.
TEST(Budget, AWhittedEstimateIsRelativeToTheTruthsMean) {
    test::Loaded s = cornell();
    s.render.width = s.render.height = 32;
    s.render.tile = 8;
    BudgetSettings b = targeted(1e-3f);
    BudgetChoice c = choose_by_budget(s, s.render, b);
    c.chosen = 4;
    ASSERT_EQ(c.candidates[c.chosen].integrator, IntegratorKind::Whitted) << explain_text(c, b);
    c.candidates[c.chosen].bias2 = 0.1 * 0.1;
    c.settings.spp = 256;
    const BudgetRender r = render_to_budget(s, c, b, 0.0, 64);
    EXPECT_FALSE(r.met);
    EXPECT_EQ(r.samples, 64);
    EXPECT_GE(r.estimate, 0.1);
    EXPECT_LT(r.estimate, 0.145);
}

// An error target is met with a stated confidence: Whitted's bias counts
// two standard errors up. Cornell's Whitted bias (about 30 %) with a
// target a standard error of its square above it: counted as measured, it
// leaves a room of noise that a few hundred samples fill (default's 28 %
// against 30 % was chosen in one run of three, and its render went to 8
// times its plan); two standard errors up, no Whitted method meets it.
TEST(Budget, AnErrorTargetCountsWhittedsBiasTwoStandardErrorsUp) {
    const test::Loaded s = cornell();
    BudgetSettings b = targeted(0.3f);
    // Every pilot pixel in the first round, for both choices below: Whitted
    // is weighed wherever it could meet the target (no second round to
    // cost more than it could save).
    b.pilot_first = b.pilot_pixels;
    const BudgetChoice first = choose_by_budget(s, s.render, b);
    const BudgetCandidate& w = first.candidates[4];
    ASSERT_EQ(w.integrator, IntegratorKind::Whitted);
    ASSERT_GT(w.bias2, 0.0);
    ASSERT_GT(w.bias2_se, 0.0);
    b.error = float(std::sqrt(w.bias2 + w.bias2_se));
    const BudgetChoice c = choose_by_budget(s, s.render, b);
    ASSERT_EQ(c.pilot_pixels, first.pilot_pixels);
    ASSERT_FALSE(c.whitted_out) << explain_text(c, b);
    for (const BudgetCandidate& k : c.candidates) {
        if (k.integrator == IntegratorKind::Whitted) {
            EXPECT_FALSE(k.meets) << explain_text(c, b);
        }
    }
    EXPECT_EQ(c.candidates[c.chosen].integrator, IntegratorKind::Path) << explain_text(c, b);
}

// Glass at 64 x 64 for an error target, Whitted (its first candidate)
// chosen with its bias set to 0 by hand (the pilots missed it) and a plan
// of `plan` spp.
struct GlassWhitted {
    test::Loaded s = load_scene(test::source_path("scenes/glass.toml"));
    BudgetSettings b;
    BudgetChoice c;
    GlassWhitted(float error, int plan) {
        s.render.width = s.render.height = 64;
        s.render.tile = 16;
        s.prepare(s.render);
        b = targeted(error);
        c = choose_by_budget(s, s.render, b);
        c.chosen = first_whitted(c);
        c.candidates[c.chosen].bias2 = 0.0;
        c.settings.spp = plan;
    }
};

// An error target's Whitted render stops only after its trial: glass at
// 0.6 chose Whitted (the pilots' bias 27 %, its plan 1 spp) and stopped at
// its first sample, its estimate 56 %, where 116 % came out (Whitted's
// bias there is about 100 %). Here at 64 x 64, Whitted's bias set to 0 by
// hand: its estimate meets the target at once, the trial at 2 samples
// finds the bias, and the path tracer goes on, allowed 8 times its own
// plan (the caller's bound, 8 times Whitted's 1 spp, stopped it at 8).
TEST(Budget, AnErrorTargetsWhittedRenderIsTriedBeforeItStops) {
    const GlassWhitted g(0.6f, 1);
    const BudgetChoice& c = g.c;
    const BudgetSettings& b = g.b;
    const BudgetRender r = render_to_budget(g.s, c, b, 0.0, 8);
    ASSERT_TRUE(r.switched) << "estimated " << r.estimate << " at " << r.samples << "\n" << explain_text(c, b);
    EXPECT_EQ(c.candidates[r.method].integrator, IntegratorKind::Path);
    EXPECT_EQ(r.missed_at, 2);
    EXPECT_GT(r.trial_bias, 0.6);
    EXPECT_GT(r.most, 8);
    EXPECT_TRUE(r.met) << r.estimate << " at " << r.samples << " of " << r.most;
    EXPECT_GT(r.samples, 8);
}

// The same where the trial at its first pass was refused for its cost
// (2 path-traced samples, more than a tenth of Whitted's whole plan) and
// the target is met at a later pass: the trial runs then. Glass at 64 x
// 64, Whitted's bias zeroed and a plan of 3 spp (first pass 1), a target
// of 12 %, met at a later pass; the path tracers' samples set by
// hand to cost 20 of Whitted's (so 2 of them cost more than a tenth of
// anything up to the bound) and their variance understated a
// thousandfold, so the bound stays at 8 spp and the path tracer stops
// there, short of the target.
TEST(Budget, AWhittedRenderRefusedItsTrialAtFirstIsTriedWhenItMeets) {
    GlassWhitted g(0.12f, 3);
    const double whitted_work = g.c.candidates[g.c.chosen].work_per_spp;
    for (BudgetCandidate& k : g.c.candidates)
        if (k.integrator == IntegratorKind::Path) {
            k.variance /= 1000.0;
            k.work_per_spp = 20.0 * whitted_work;
        }
    const BudgetChoice& c = g.c;
    const BudgetSettings& b = g.b;
    const BudgetRender r = render_to_budget(g.s, c, b, 0.0, 8);
    ASSERT_TRUE(r.switched) << "estimated " << r.estimate << " at " << r.samples << "\n" << explain_text(c, b);
    EXPECT_EQ(c.candidates[r.method].integrator, IntegratorKind::Path);
    EXPECT_GT(r.tried_at, 2);  // where it met the target, after a trial refused at 2
    EXPECT_GT(r.trial_bias, 0.5);
    EXPECT_FALSE(r.met);
}

// After a switch the estimate counts the new method's bias: a path
// tracer's, none (it had counted Whitted's, and a path tracer that took
// over from a biased Whitted never met a target). The plane, every
// variance understated a hundredfold, Whitted's bias set to 50 % by hand,
// a target of 0.1 %: the trial costs more than a tenth of the time so far
// (a path tracer's samples cost more than Whitted's), the check chooses
// a path tracer, and it meets the target.
TEST(Budget, ASwitchCountsTheNewMethodsBias) {
    const test::Loaded s = small_plane();
    BudgetSettings b = targeted(0.001f);
    BudgetChoice c = understated_whitted(s, b);
    c.candidates[c.chosen].bias2 = 0.5 * 0.5;
    c.settings.spp = 32;
    const BudgetRender r = render_to_budget(s, c, b, 0.0, 4096);
    ASSERT_TRUE(r.switched) << switch_line(c, r, b);
    EXPECT_LT(r.trial_bias, 0.0) << switch_line(c, r, b);  // no trial
    EXPECT_EQ(c.candidates[r.method].integrator, IntegratorKind::Path);
    EXPECT_TRUE(r.met) << r.estimate << " at " << r.samples;
    EXPECT_LE(r.estimate, 0.001);
}

// A path tracer on trial measures a bias that a few pixels hold: glass's
// Whitted misses the caustics under its spheres, where 50 of 16384 pixels
// hold half its squared bias (94 % over 4 x 4 patches, 103 % per pixel, at
// 128 x 128 against the bench's reference). The path tracer's variance is
// there too, so its witness (512 pixels) misjudged it, and the bias, its
// squared difference from Whitted less that variance, came out at 36 % and
// 50 % at seeds 1 and 4 (1.03, 0.95 at 2 and 3): Whitted was kept at
// glass's own time, 2.45 times the oracle's error. The product of two
// independent images' differences needs no variance: 0.87 to 1.10.
TEST(Budget, ATrialMeasuresABiasAFewPixelsHold) {
    for (const std::uint64_t seed : {1u, 2u, 3u, 4u}) {
        test::Loaded s = load_scene(test::source_path("scenes/glass.toml"));
        s.render.width = s.render.height = 128;
        s.render.tile = 16;
        s.render.seed = seed;
        s.prepare(s.render);
        BudgetSettings b = timed(1e4f);
        b.pilot_pixels = b.pilot_first;  // the pilots' figures do not enter the trial's
        BudgetChoice c = choose_by_budget(s, s.render, b);
        c.chosen = 4;
        ASSERT_EQ(c.candidates[c.chosen].integrator, IntegratorKind::Whitted) << explain_text(c, b);
        const BudgetRender r = render_to_budget(s, c, b, 1e4, 8);
        EXPECT_GT(r.trial_bias, 0.7) << "seed " << seed;
        EXPECT_LT(r.trial_bias, 1.3) << "seed " << seed;
    }
}

// A time budget's last pass that the time cuts short of the next power of
// two: a Whitted render takes it to that power of two at a share of the
// pixels (Sobol' gains little between powers of two, and can lose), the
// other pixels staying at the power below. At the same cost, that image is
// nearer the truth than one with the samples spread over every pixel. The
// clock is the fixed cost scale's (the work counted), so the passes are the
// seed's; a build without counters (RT_STATS=OFF) times them.
TEST(Budget, AWhittedRendersLastPassEndsAtAPowerOfTwo) {
    if (!RT_STATS) GTEST_SKIP() << "the passes are timed without counters";
    test::Loaded s = test::scene_from(lit_plane_scene);
    s.render.width = s.render.height = 32;
    const BudgetSettings b = timed(1.0f);
    BudgetChoice c = choose_by_budget(s, s.render, b);
    c.chosen = first_whitted(c);
    for (BudgetCandidate& k : c.candidates) k.bias2 = 0.0;  // no trial takes over
    // The time 16 spp take, then 30 % more: the last pass holds about 5 of 16.
    const double at16 = render_to_budget(s, c, b, 1e9, 16).result.seconds;
    const BudgetRender r = render_to_budget(s, c, b, 1.3 * at16, 65536);
    ASSERT_EQ(c.candidates[r.method].integrator, IntegratorKind::Whitted) << switch_line(c, r, b);
    ASSERT_EQ(r.samples, 16);
    ASSERT_GT(r.doubled_share, 0.1);
    ASSERT_LT(r.doubled_share, 0.6);
    SceneSettings ws = with_method(c.settings, c.candidates[r.method], 16);
    ws.width = ws.height = 32;
    const Image at_16 = render(s, ws).image;
    ws.spp = 32;
    const Image at_32 = render(s, ws).image;
    // Each pixel is one stream at 16 or 32 samples (counted where the two differ).
    // The result's samples say which (as adaptive sampling's do; --stats).
    std::size_t doubled = 0, told = 0;
    auto near = [](float a, float b) { return std::fabs(a - b) <= 1e-5f * (1.0f + b); };
    ASSERT_EQ(r.result.samples.size(), at_16.pixels.size());
    for (std::size_t i = 0; i < at_16.pixels.size(); ++i) {
        const float got = r.result.image.pixels[i].x, a = at_16.pixels[i].x, b = at_32.pixels[i].x;
        ASSERT_TRUE(r.result.samples[i] == 16u || r.result.samples[i] == 32u) << i;
        ASSERT_TRUE(near(got, r.result.samples[i] == 32u ? b : a))
            << i << ": " << got << " against " << a << " and " << b;
        if (near(a, b)) continue;
        ++told;
        doubled += near(got, b);
    }
    ASSERT_GT(told, at_16.pixels.size() / 2);
    EXPECT_NEAR(double(doubled) / double(told), r.doubled_share, 0.05);
    // Against the truth (Whitted at 1024 spp), at the same samples in all.
    ws.spp = 1024;
    const Image truth = render(s, ws).image;
    ws.spp = int(std::lround(16.0 * (1.0 + r.doubled_share)));
    const Image spread = render(s, ws).image;
    auto error = [&](const Image& x) {
        double e = 0.0;
        for (std::size_t i = 0; i < x.pixels.size(); ++i) {
            const glm::vec3 d = x.pixels[i] - truth.pixels[i];
            e += double(glm::dot(d, d));
        }
        return std::sqrt(e);
    };
    EXPECT_LT(error(r.result.image), error(spread)) << ws.spp << " spp at every pixel";
}

// An error target's bound on samples follows the plan its check measured:
// the plane with Whitted chosen, every Whitted variance understated a
// hundredfold (a plan of 1 spp, so the caller's bound is 8) and the path
// tracers' made a thousandfold worse (never predicted better). Before,
// the render stopped at that bound, short of a target its check had shown
// needs more (materials' path tracer, planned at 6 spp from a first round
// of pilots that missed its rare bright paths, stopped unmet at 48).
TEST(Budget, AnErrorTargetsBoundFollowsItsCheck) {
    const test::Loaded s = small_plane();
    const BudgetSettings b = targeted(0.002f);
    BudgetChoice c = understated_whitted(s, b);
    for (BudgetCandidate& k : c.candidates)
        if (k.integrator == IntegratorKind::Path) k.variance *= 1e5;
    c.settings.spp = 1;
    const BudgetRender r = render_to_budget(s, c, b, 0.0, 8);
    ASSERT_EQ(c.candidates[r.method].integrator, IntegratorKind::Whitted) << switch_line(c, r, b);
    EXPECT_GT(r.most, 8);
    EXPECT_TRUE(r.met) << r.estimate << " at " << r.samples << " of " << r.most;
    EXPECT_GT(r.samples, 8);
}

// An error target's estimate counts the image's heaviest pixels: a few on
// a bright light's edge make most of the variance, which the witness's
// grid (1 pixel in 32) misses. Original-next at a target of 1.0 chose
// Whitted, met it at 2 spp by the witness's 21.8 %, and 197 % came out.
// Here the estimate at the render's stop is set against the variance of
// its image (its difference from an image of another seed at the same
// samples, over every pixel).
TEST(Budget, AnErrorTargetsEstimateCountsTheHeaviestPixels) {
    test::Loaded s = test::scene_from(bright_edge_scene);
    s.render.width = s.render.height = 128;
    const BudgetSettings b = targeted(0.1f);
    BudgetChoice c = choose_by_budget(s, s.render, b);
    c.chosen = first_whitted(c);
    for (BudgetCandidate& k : c.candidates) {
        k.bias2 = 0.0;
        if (k.integrator == IntegratorKind::Path) k.variance = 1e6;  // never predicted better
    }
    const BudgetRender r = render_to_budget(s, c, b, 0.0, 256);
    ASSERT_EQ(c.candidates[r.method].integrator, IntegratorKind::Whitted) << switch_line(c, r, b);
    SceneSettings other = with_method(c.settings, c.candidates[r.method], r.samples);
    other.width = other.height = 128;
    other.seed = c.settings.seed + 17;
    const Image b_image = render(s, other).image;
    double var = 0.0, mean = 0.0;
    for (std::size_t i = 0; i < b_image.pixels.size(); ++i) {
        const glm::vec3 d = r.result.image.pixels[i] - b_image.pixels[i];
        var += double(glm::dot(d, d)) / 6.0;  // (A - B)^2 / 2, the channels' mean
        mean += double(b_image.pixels[i].x + b_image.pixels[i].y + b_image.pixels[i].z) / 3.0;
    }
    const double n = double(b_image.pixels.size()), error = std::sqrt(var / n) / (mean / n);
    EXPECT_GT(r.estimate, 0.7 * error) << "at " << r.samples << " spp";
    EXPECT_LT(r.estimate, 1.5 * error) << "at " << r.samples << " spp";
}
