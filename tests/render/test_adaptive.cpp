// Adaptive sampling (--noise): the error estimate from the even and odd
// half-buffers stops pixels that need no more samples and keeps those that
// do, deterministically; with a tiny threshold it is the uniform render.
#include <algorithm>
#include <cstring>

#include <gtest/gtest.h>

#include "base/error.h"
#include "helpers.h"
#include "render/adaptive.h"

using namespace rt;

namespace {

// A black sphere (no light reaches it) in front of a sky of radiance 1: every
// sample inside the silhouette is exactly 0, outside exactly 1. Only pixels
// on the silhouette see both.
const char* silhouette = R"(
[render]
width = 32
height = 32
spp = 256
sampler = "sobol"
noise = 0.01
background = [1, 1, 1]
[camera]
position = [0, 0, -5]
look_at = [0, 0, 0]
fov = 30
[materials]
black = { type = "diffuse", albedo = [0, 0, 0] }
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "black"
)";

}  // namespace

// Flat pixels (one value in every sample) stop at the first decision; pixels
// on the edge, and their 3 x 3 neighbours through the pooled estimate, go on.
// The value of a stopped flat pixel is exact (0 or 1).
TEST(Adaptive, FlatPixelsStopEarlyAndEdgesContinue) {
    const test::Loaded s = test::scene_from(silhouette);
    const RenderResult r = render(s, s.render);
    ASSERT_EQ(r.samples.size(), std::size_t(32 * 32));
    auto n = [&](int x, int y) {
        return r.samples[std::size_t(std::clamp(y, 0, 31)) * 32 + std::size_t(std::clamp(x, 0, 31))];
    };
    int early = 0, late = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            EXPECT_GE(n(x, y), std::uint32_t(adaptive_min_samples));
            if (n(x, y) > std::uint32_t(adaptive_min_samples)) {
                ++late;
                continue;
            }
            ++early;
            // A pixel that stopped among neighbours that all stopped is flat: exactly sky or sphere.
            bool alone = true;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    alone = alone && n(x + dx, y + dy) == std::uint32_t(adaptive_min_samples);
            const float c = r.image.at(x, y).x;
            if (alone) {
                EXPECT_TRUE(c == 0.0f || c == 1.0f) << x << "," << y << ": " << c;
            }
        }
    // The corners are sky, the centre is the sphere: both flat.
    EXPECT_EQ(r.samples[0], std::uint32_t(adaptive_min_samples));
    EXPECT_EQ(r.samples[16 * 32 + 16], std::uint32_t(adaptive_min_samples));
    EXPECT_EQ(r.image.at(0, 0), glm::vec3(1.0f));
    EXPECT_EQ(r.image.at(16, 16), glm::vec3(0.0f));
    EXPECT_GT(early, 600);  // most of the image is flat
    EXPECT_GT(late, 40);    // the silhouette's ring is not
}

// Decisions depend on the buffers alone: the same image and the same counts
// on 1 and 2 threads and any tile size, for both progressive samplers.
TEST(Adaptive, BitIdenticalAcrossThreadsAndTiles) {
    test::Loaded s = load_scene(test::source_path("scenes/cornell.toml"));
    for (SamplerKind kind : {SamplerKind::Sobol, SamplerKind::Random}) {
        SceneSettings rs = test::sized(s.render, 40, 40, 128);
        rs.sampler = kind;
        rs.noise = 0.05f;
        rs.light_samples = 1;
        rs.threads = 1;
        s.prepare(rs);
        const RenderResult a = render(s, rs);
        rs.threads = 2;
        rs.tile = 7;
        const RenderResult b = render(s, rs);
        EXPECT_EQ(std::memcmp(a.image.pixels.data(), b.image.pixels.data(), a.image.pixels.size() * sizeof(glm::vec3)),
                  0);
        EXPECT_EQ(a.samples, b.samples);
        std::uint32_t lo = ~0u, hi = 0;
        for (std::uint32_t n : a.samples) {
            lo = std::min(lo, n);
            hi = std::max(hi, n);
        }
        EXPECT_EQ(lo, std::uint32_t(adaptive_min_samples));  // the flat walls
        EXPECT_EQ(hi, 128u);                                 // edges and glass run to spp
    }
}

// A threshold no pixel meets is the uniform render: every pixel that took
// spp samples has the uniform render's bits (the same samples, added in the
// same order); only pixels whose samples were all equal stopped (their mean
// is then that value, within rounding of the sums).
TEST(Adaptive, TinyThresholdIsTheUniformRender) {
    test::Loaded s = load_scene(test::source_path("scenes/cornell.toml"));
    SceneSettings rs = test::sized(s.render, 24, 24, 256);
    rs.sampler = SamplerKind::Sobol;
    rs.light_samples = 1;
    s.prepare(rs);
    const RenderResult uniform = render(s, rs);
    rs.noise = 1e-30f;
    const RenderResult adaptive = render(s, rs);
    int full = 0;
    for (std::size_t i = 0; i < adaptive.samples.size(); ++i) {
        if (adaptive.samples[i] == 256u) {
            ++full;
            EXPECT_EQ(adaptive.image.pixels[i], uniform.image.pixels[i]) << i;
        } else {
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(adaptive.image.pixels[i][c], uniform.image.pixels[i][c], 1e-6f) << i;
        }
    }
    EXPECT_GT(full, 24 * 24 / 2);
}

// Passes double (pixels stop at powers of two: complete Sobol' nets), never
// past spp; and the floor is one 8-bit step.
TEST(Adaptive, PassScheduleAndFloor) {
    std::vector<int> done;
    for (int n = 0; n < 1024; n = adaptive_next(n, 1024)) done.push_back(n);
    const std::vector<int> start = {0, 1, 2, 4, 8, 16, 32, 64, 128, 256, 512};
    EXPECT_EQ(done, start);
    EXPECT_EQ(adaptive_next(512, 1024), 1024);
    EXPECT_EQ(adaptive_next(4, 6), 6);
    EXPECT_EQ(adaptive_next(64, 100), 100);
    EXPECT_FLOAT_EQ(one_step_radiance(1.0f, 1.0f), 1.0f / 255.0f);
    EXPECT_NEAR(one_step_radiance(1.0f, 2.2f), 5.07e-6f, 1e-8f);
    // A stopped pixel's value encodes as its 8-bit step would: the floor is that step.
    EXPECT_EQ(encode_channel(one_step_radiance(2.0f, 2.2f), {2.0f, 2.2f}), 1);
}

// Refused at the program's edge: adaptive sampling with a pattern that
// depends on spp (cmj, stratified), and a negative threshold.
TEST(Adaptive, NeedsAProgressiveSampler) {
    try {
        parse_scene("[render]\nnoise = 0.1\n", "t.toml");
        FAIL() << "cmj with noise was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("t.toml:2:9"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("needs a progressive sampler"), std::string::npos) << e.what();
    }
    EXPECT_THROW(parse_scene("[render]\nnoise = -1\nsampler = \"sobol\"\n", "t.toml"), InputError);
    EXPECT_EQ(parse_scene("[render]\nnoise = 0.1\nsampler = \"sobol\"\n", "t.toml").render.noise, 0.1f);
}

// Issue 22, item 19: the samples map had no colour legend. Below a map at
// least heat_map_legend_min wide: grey, the digits "1" and spp in white,
// and a bar from the colour of 1 sample to the colour of spp.
TEST(Adaptive, TheSamplesMapCarriesItsLegend) {
    const int w = 64, h = 8, spp = 256;
    std::vector<std::uint32_t> samples(std::size_t(w) * h, 1u);
    samples[0] = spp;
    const Image map = samples_heat_map(samples, w, h, spp);
    ASSERT_EQ(map.width, w);
    ASSERT_EQ(map.height, h + heat_map_legend);
    const glm::vec3 one = map.at(1, 0), full = map.at(0, 0);
    EXPECT_NE(one, full);
    int white = 0;
    for (int y = h; y < map.height; ++y)
        for (int x = 0; x < 8; ++x) white += map.at(x, y) == glm::vec3(1.0f);
    EXPECT_GT(white, 4) << "no '1' label";
    // The bar's ends: the colours of 1 and of spp samples, on the row through its middle.
    const int y = h + 6;
    int first = -1, last = -1;
    for (int x = 0; x < w; ++x)
        if (map.at(x, y) != glm::vec3(0.15f) && map.at(x, y) != glm::vec3(1.0f)) {
            if (first < 0) first = x;
            last = x;
        }
    ASSERT_GE(first, 0);
    EXPECT_EQ(map.at(first, y), one);
    EXPECT_EQ(map.at(last, y), full);
    // Narrow maps stay as they were: no legend.
    EXPECT_EQ(samples_heat_map(std::vector<std::uint32_t>(16, 1u), 4, 4, spp).height, 4);
}
