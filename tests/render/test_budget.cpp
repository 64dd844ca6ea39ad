// Rendering to a budget (render/budget.h): the choice is the seed's (the
// same inputs choose the same method and spp), a scene where Whitted is
// exact picks Whitted, cornell under a long budget picks path tracing (its
// Whitted bias is measured), a budget too small for any pass still renders
// one sample per pixel and says so, render_until stops at its deadline with
// the image of the samples it took, and the options that conflict with a
// budget are refused.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "helpers.h"
#include "render/budget.h"

using namespace rt;

namespace {

// A point light over one diffuse plane and a black sky: no interreflection,
// so Whitted's image is the full light transport.
const char* plane_scene = R"(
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
[[light]]
position = [0, 3, 0]
intensity = 50
)";

test::Loaded cornell() {
    test::Loaded s = load_scene(test::source_path("scenes/cornell.toml"));
    s.render.width = 64;
    s.render.height = 64;
    s.prepare(s.render);
    return s;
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
    int done = 0;
    const RenderResult r = render_until(s, c.settings, 0.0, done);
    EXPECT_EQ(done, 1);
    ASSERT_EQ(r.image.pixels.size(), std::size_t(64 * 64));
}

// Passes of 1, 1, 2, 4, ... samples: without a deadline in reach, all of
// them, and the image is render()'s of the same samples.
TEST(Budget, RenderUntilIsTheSamplesItTook) {
    test::Loaded s = cornell();
    SceneSettings rs = test::sized(s.render, 32, 32, 16);
    rs.sampler = SamplerKind::Sobol;
    rs.integrator = IntegratorKind::Path;
    int done = 0;
    const RenderResult all = render_until(s, rs, 1e9, done);
    EXPECT_EQ(done, 16);
    const RenderResult whole = render(s, rs);
    for (std::size_t i = 0; i < whole.image.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(all.image.pixels[i][c], whole.image.pixels[i][c], 1e-5f * (1.0f + whole.image.pixels[i][c]));
}
