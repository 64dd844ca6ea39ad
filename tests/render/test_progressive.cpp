// The passes of a render (render/progressive.h): the schedules, that any
// schedule ends in render()'s image bit for bit, that a pass cancelled
// before it starts is not counted, and that a render stopped short (a time
// budget's) ends at the samples it was cut to.
#include <atomic>
#include <cstring>

#include <gtest/gtest.h>

#include "helpers.h"
#include "io/names.h"
#include "render/progressive.h"

using namespace rt;

TEST(Progressive, SchedulesCountTheirPasses) {
    RenderSettings p;
    p.spp = 8;
    EXPECT_EQ(ProgressiveRender::pass_count(p, Schedule::Whole), 1);
    EXPECT_EQ(ProgressiveRender::pass_count(p, Schedule::Doubling), 4);  // 1, 1, 2, 4
    p.spp = 9;
    EXPECT_EQ(ProgressiveRender::pass_count(p, Schedule::Doubling), 5);  // 1, 1, 2, 4, 1
    p.spp = 256;
    p.sampler = SamplerKind::Sobol;
    p.noise = 0.01f;
    int adaptive = 0;
    for (int done = 0; done < p.spp; done = adaptive_next(done, p.spp)) ++adaptive;
    EXPECT_EQ(ProgressiveRender::pass_count(p, Schedule::Whole), adaptive);
    EXPECT_EQ(ProgressiveRender::pass_count(p, Schedule::Doubling), adaptive);
}

TEST(Progressive, EverySchedulesLastPassIsTheRender) {
    test::Loaded s = load_scene(test::source_path("scenes/cornell.toml"));
    for (SamplerKind sampler : {SamplerKind::Sobol, SamplerKind::Random}) {
        SceneSettings rs = test::sized(s.render, 24, 24, 8);
        rs.sampler = sampler;
        s.prepare(rs);
        const RenderResult whole = render(s, rs);
        ProgressiveRender passes(rs, Schedule::Doubling);
        Image image(rs.width, rs.height);
        int count = 0;
        while (!passes.done()) {
            EXPECT_FALSE(passes.next_pass(s, image).cancelled);
            ++count;
        }
        EXPECT_EQ(count, 4);
        EXPECT_EQ(passes.samples_done(), 8);
        EXPECT_TRUE(test::same_bits(image, whole.image)) << name(sampler);
    }
}

TEST(Progressive, APassCancelledBeforeItStartsIsNotCounted) {
    test::Loaded s = load_scene(test::source_path("scenes/cornell.toml"));
    const SceneSettings rs = test::sized(s.render, 16, 16, 4);
    s.prepare(rs);
    ProgressiveRender passes(rs, Schedule::Doubling);
    Image image(rs.width, rs.height);
    ASSERT_FALSE(passes.next_pass(s, image).cancelled);
    const Image before = passes.sums();
    const std::atomic<bool> cancel{true};
    EXPECT_TRUE(passes.next_pass(s, image, {}, &cancel).cancelled);
    EXPECT_EQ(passes.samples_done(), 1);
    EXPECT_EQ(passes.next_last(), 2);
    EXPECT_TRUE(test::same_bits(passes.sums(), before));
    // The pass is taken again in full: the render's image at the end.
    while (!passes.done()) ASSERT_FALSE(passes.next_pass(s, image).cancelled);
    EXPECT_TRUE(test::same_bits(image, render(s, rs).image));
}

// A time budget cuts the last pass: stopped at 5 of 16 samples after two
// passes, the passes go on to 4 and 5 and end there, with the image of
// samples 0 to 5 (a progressive sampler: any prefix is a sample set).
TEST(Progressive, ARenderStoppedShortEndsAtItsCut) {
    test::Loaded s = load_scene(test::source_path("scenes/cornell.toml"));
    SceneSettings rs = test::sized(s.render, 16, 16, 16);
    rs.sampler = SamplerKind::Sobol;
    s.prepare(rs);
    ProgressiveRender passes(rs, Schedule::Doubling);
    Image image(rs.width, rs.height);
    for (int k = 0; k < 2; ++k) ASSERT_FALSE(passes.next_pass(s, image).cancelled);
    passes.stop_at(5);
    EXPECT_EQ(passes.next_last(), 4);
    ASSERT_FALSE(passes.next_pass(s, image).cancelled);
    EXPECT_EQ(passes.next_last(), 5);
    ASSERT_FALSE(passes.next_pass(s, image).cancelled);
    EXPECT_TRUE(passes.done());
    EXPECT_EQ(passes.samples_done(), 5);
    Image sums(rs.width, rs.height);
    ASSERT_FALSE(render_samples(s, rs, 0, 5, sums, nullptr).cancelled);
    for (std::size_t i = 0; i < sums.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(image.pixels[i][c], sums.pixels[i][c] / 5.0f, 1e-6f) << i;
}

// The cut itself: 4 samples took 1 s (0.25 s each); a pass to 8 fits in 2 s,
// in 0.5 s only 2 more fit, and with the time gone none does.
TEST(Progressive, ATimedPassIsCutToWhatFits) {
    EXPECT_EQ(samples_in_time(4, 8, 1.0, 2.0), 8);
    EXPECT_EQ(samples_in_time(4, 8, 1.0, 0.5), 6);
    EXPECT_EQ(samples_in_time(4, 8, 1.0, -1.0), 4);
    EXPECT_EQ(samples_in_time(4, 8, 0.0, -1.0), 4);  // no time measured yet: no division by zero
}
