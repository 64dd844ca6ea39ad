// Whole renders: determinism across threads, tiles and seeds; no NaN; and a
// small golden image per shipped scene.
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>
#include <stb_image.h>  // its implementation, where stb is headers only, is core/io/texture_file.cpp's
#include <zlib.h>
#include <glm/geometric.hpp>

#include "base/error.h"
#include "geometry/sphere.h"
#include "helpers.h"
#include "io/image_file.h"
#include "io/names.h"
#include "math/offset.h"

using namespace rt;

namespace {

test::Loaded small_original(int spheres) {
    test::Loaded s = load_scene(test::source_path("scenes/original.toml"));
    s.random_spheres[0].count = spheres;
    s.render.width = 48;
    s.render.height = 40;
    s.render.spp = 4;
    s.prepare(s.render);
    return s;
}

}  // namespace

TEST(Render, ThreadsAndTilesDoNotChangeAPixel) {
    test::Loaded s = small_original(60);
    SceneSettings rs = s.render;  // what this test renders: the scene keeps its own
    rs.threads = 1;
    const RenderResult one = render(s, rs);
    rs.threads = 2;
    const RenderResult two = render(s, rs);
    rs.threads = 3;
    rs.tile = 7;
    const RenderResult odd = render(s, rs);
    EXPECT_TRUE(test::same_bits(one.image, two.image));
    EXPECT_TRUE(test::same_bits(one.image, odd.image));
    EXPECT_EQ(one.stats.rays(), two.stats.rays());
    EXPECT_EQ(one.stats.rays(), odd.stats.rays());
    // The work too, for the same tiles. (Other tiles may group other pixels
    // into a packet when spp is below the packet width, as it is here in
    // the 8-lane copies, and a packet's node and leaf tests count per packet.)
    EXPECT_EQ(one.stats.object_tests, two.stats.object_tests);
    EXPECT_EQ(one.stats.box_tests, two.stats.box_tests);
}

TEST(Render, SameSeedSameImageOtherSeedOtherImage) {
    test::Loaded s = small_original(60);
    SceneSettings rs = s.render;  // what this test renders: the scene keeps its own
    const RenderResult a = render(s, rs);
    const RenderResult b = render(s, rs);
    EXPECT_TRUE(test::same_bits(a.image, b.image));
    rs.seed = 2;
    const RenderResult c = render(s, rs);
    EXPECT_FALSE(test::same_bits(a.image, c.image));
    // Only the jitter moved: the images agree on average.
    double mean_a = 0, mean_c = 0;
    for (std::size_t i = 0; i < a.image.pixels.size(); ++i) {
        mean_a += a.image.pixels[i].g;
        mean_c += c.image.pixels[i].g;
    }
    EXPECT_NEAR(mean_a / mean_c, 1.0, 0.02);
}

TEST(Render, CountsRaysByKind) {
    test::Loaded s = small_original(0);
    SceneSettings rs = s.render;  // what this test renders: the scene keeps its own
    rs.structure = Structure::None;
    s.prepare(rs);
    const RenderResult r = render(s, rs);
    if (!RT_STATS) GTEST_SKIP() << "counters compiled out";
    EXPECT_EQ(r.stats.camera, std::uint64_t(48 * 40 * 4));
    EXPECT_GT(r.stats.shadow, r.stats.camera);  // up to three lights per diffuse hit
    // Reflection rays counted independently: follow every camera ray's chain
    // of mirrors up to max_depth bounces.
    std::uint64_t mirrors = 0;
    const Camera cam(s.camera, rs.width, rs.height);
    RayStats scratch;
    for (int y = 0; y < rs.height; ++y)
        for (int x = 0; x < rs.width; ++x)
            for (int k = 0; k < rs.spp; ++k) {
                Ray ray = camera_ray(rs, cam, x, y, k);
                for (int depth = 0;; ++depth) {
                    Hit h;
                    if (!s.intersect(ray, h, scratch)) break;
                    const SurfacePoint sp = s.surface(ray, h);
                    if (s.materials[sp.material].kind != MaterialKind::Reflective || depth >= rs.max_depth) break;
                    ++mirrors;
                    ray = {offset_origin(sp.p, sp.n, sp.err), glm::reflect(ray.dir, sp.n)};
                }
            }
    EXPECT_GT(mirrors, 0u);
    EXPECT_EQ(r.stats.reflection, mirrors);
    EXPECT_EQ(r.stats.rays(), r.stats.camera + r.stats.shadow + r.stats.reflection);
    EXPECT_EQ(r.stats.box_tests, 0u);                     // no structure
    EXPECT_GE(r.stats.object_tests, r.stats.camera * 8);  // every camera ray tests all 8 objects
}

TEST(Render, NoNaNOrNegativeRadianceReachesTheImage) {
    for (const char* name :
         {"scenes/original.toml", "scenes/default.toml", "scenes/original-next.toml", "scenes/cornell.toml"}) {
        test::Loaded s = load_scene(test::source_path(name));
        SceneSettings rs = test::sized(s.render, 64, 48, 2);
        s.prepare(rs);
        for (Projection p : {Projection::Perspective, Projection::Orthographic}) {
            s.camera.projection = p;
            const RenderResult r = render(s, rs);
            for (const glm::vec3& px : r.image.pixels)
                for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(px[c]) && px[c] >= 0.0f) << name;
        }
    }
}

TEST(Render, CancelStopsEarly) {
    test::Loaded s = small_original(0);
    SceneSettings rs = s.render;  // what this test renders: the scene keeps its own
    rs.threads = 1;
    rs.tile = 8;
    std::atomic<bool> cancel{false};
    int tiles = 0;
    const RenderResult r = render(
        s, rs,
        [&](const Tile&) {
            if (++tiles == 2) cancel = true;
        },
        &cancel);
    EXPECT_TRUE(r.cancelled);
    EXPECT_EQ(tiles, 2);
}

// Golden images: tests/golden/NAME.png was rendered by tests/golden/regenerate.sh
// at these settings. Tolerance: compilers may contract float expressions
// differently, so a few pixels on edges may move by a step or two.
class Golden : public ::testing::TestWithParam<const char*> {};

TEST_P(Golden, MatchesTheStoredImage) {
    const std::string name = GetParam();
    test::Loaded s = load_scene(test::source_path("scenes/" + name + ".toml"));
    SceneSettings rs = test::sized(s.render, 96, 72, 4);
    s.prepare(rs);
    const RenderResult r = render(s, rs);
    int w = 0, h = 0, n = 0;
    const std::string golden = test::source_path("tests/golden/" + name + ".png");
    unsigned char* ref = stbi_load(golden.c_str(), &w, &h, &n, 3);
    ASSERT_NE(ref, nullptr) << golden;
    ASSERT_EQ(w, 96);
    ASSERT_EQ(h, 72);
    const ToneMap tm{rs.white, rs.gamma};
    int off_by_more_than_2 = 0;
    double sum_abs = 0;
    for (int i = 0; i < w * h; ++i)
        for (int c = 0; c < 3; ++c) {
            const int d = std::abs(int(encode_channel(r.image.pixels[std::size_t(i)][c], tm)) - int(ref[3 * i + c]));
            sum_abs += d;
            off_by_more_than_2 += d > 2;
        }
    stbi_image_free(ref);
    EXPECT_LE(off_by_more_than_2, w * h * 3 / 200) << "more than 0.5 % of channels differ by > 2";
    EXPECT_LT(sum_abs / (w * h * 3), 0.25) << "mean difference in 8-bit steps";

    // And the exact bits: FNV-1a over the linear floats' bytes (little-endian,
    // top row first), as regenerate.sh computes them into bits.txt. Every
    // build must give them, whatever its instruction set (RT_NATIVE=ON is
    // one CI job): the core compiles with -ffp-contract=off, and every lane
    // of the SIMD code computes what the scalar code computes.
    std::uint64_t v = 0xcbf29ce484222325ull;
    for (const glm::vec3& px : r.image.pixels)
        for (int c = 0; c < 3; ++c) {
            const auto u = std::bit_cast<std::uint32_t>(px[c]);
            for (int byte = 0; byte < 4; ++byte) v = (v ^ ((u >> (8 * byte)) & 0xffu)) * 0x100000001b3ull;
        }
    std::ifstream bits(test::source_path("tests/golden/bits.txt"));
    std::string want;
    for (std::string scene, hex; bits >> scene >> hex;)
        if (scene == name) want = hex;
    char got[17];
    std::snprintf(got, sizeof got, "%016llx", static_cast<unsigned long long>(v));
    EXPECT_EQ(std::string(got), want) << "the image's bits differ from tests/golden/bits.txt";
}

INSTANTIATE_TEST_SUITE_P(Scenes, Golden, ::testing::Values("default", "original", "original-next", "cornell"));

// Progressive passes (1, 1, 2, 4 samples...) leave the same sums as one pass,
// so the preview's last pass is the headless image bit for bit.
TEST(Render, ProgressivePassesEqualOneRender) {
    test::Loaded s = small_original(40);
    SceneSettings rs = s.render;  // what this test renders: the scene keeps its own
    rs.spp = 7;
    const RenderResult whole = render(s, rs);
    Image sums(rs.width, rs.height), image(rs.width, rs.height);
    int tiles = 0, starts = 0;
    for (auto [a, b] : {std::pair{0, 1}, std::pair{1, 2}, std::pair{2, 4}, std::pair{4, 7}}) {
        const RenderResult r = render_samples(
            s, rs, a, b, sums, &image, [&](const Tile&) { ++tiles; }, nullptr, [&](const Tile&) { ++starts; });
        EXPECT_FALSE(r.cancelled);
    }
    EXPECT_TRUE(test::same_bits(whole.image, image));
    EXPECT_EQ(tiles, starts);
    EXPECT_GT(tiles, 0);
}

// Every sampler keeps images bit-identical across thread counts and tile
// sizes; and a progressive sampler (random, sobol) continues: samples [0, 4)
// of a 4-spp render followed by samples [4, 8) of an 8-spp render leave the
// 8-spp render's sums, bit for bit (the window's + goes on from them). CMJ
// and stratified patterns depend on spp: for them the same two passes differ.
TEST(Render, EverySamplerIsBitIdenticalAndProgressiveOnesContinue) {
    test::Loaded s = load_scene(test::source_path("scenes/default.toml"));
    for (SamplerKind kind : {SamplerKind::Random, SamplerKind::Stratified, SamplerKind::Cmj, SamplerKind::Sobol}) {
        SceneSettings rs = test::sized(s.render, 40, 30, 8);
        rs.sampler = kind;
        rs.light_samples = 2;
        rs.threads = 1;
        s.prepare(rs);
        const RenderResult one = render(s, rs);
        SceneSettings two = rs;
        two.threads = 2;
        two.tile = 7;
        EXPECT_TRUE(test::same_bits(one.image, render(s, two).image)) << name(kind);
        Image sums(rs.width, rs.height), image(rs.width, rs.height);
        SceneSettings half = rs;
        half.spp = 4;
        render_samples(s, half, 0, 4, sums, nullptr);
        render_samples(s, rs, 4, 8, sums, &image);
        EXPECT_EQ(test::same_bits(one.image, image), progressive(kind)) << name(kind);
    }
}

// Area lights and glass keep the images bit-identical across thread counts,
// tile sizes, structures and builders, with every sampler and both
// integrators: every random number comes from the pixel, the sample, the
// branch (or bounce) and the light, never from the order of work. And no
// NaN, infinity or negative value in any.
TEST(Render, NewScenesAreBitIdenticalAcrossThreadsTilesStructuresAndBuilders) {
    // A quarter of the pixels in the sanitizer job (scripts/test.sh), where
    // this test took 38 s; two tiles still cut the image on 2 threads.
    const bool fewer = std::getenv("RT_TEST_FEWER_RAYS") != nullptr;
    for (const char* name :
         {"scenes/default.toml", "scenes/original-next.toml", "scenes/cornell.toml", "scenes/glass.toml"}) {
        test::Loaded s = load_scene(test::source_path(name));
        for (IntegratorKind integrator : {IntegratorKind::Whitted, IntegratorKind::Path})
            for (SamplerKind kind :
                 {SamplerKind::Random, SamplerKind::Stratified, SamplerKind::Cmj, SamplerKind::Sobol}) {
                SceneSettings rs = test::sized(s.render, fewer ? 16 : 32, fewer ? 12 : 24, 2);
                rs.integrator = integrator;
                rs.sampler = kind;
                rs.threads = 1;
                rs.structure = Structure::None;
                s.prepare(rs);
                const RenderResult ref = render(s, rs);
                for (const glm::vec3& p : ref.image.pixels)
                    ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && p.x >= 0 &&
                                p.y >= 0 && p.z >= 0)
                        << name << " " << rt::name(integrator) << " " << rt::name(kind);
                for (Structure mode : {Structure::None, Structure::Bvh, Structure::Mix})
                    for (BvhBuilder b : {BvhBuilder::Median, BvhBuilder::Sah})
                        for (int threads : {1, 2}) {
                            SceneSettings other = rs;
                            other.structure = mode;
                            other.bvh.builder = b;
                            other.threads = threads;
                            other.tile = threads == 2 ? 7 : 32;
                            s.prepare(other);
                            const RenderResult r = render(s, other);
                            EXPECT_EQ(std::memcmp(ref.image.pixels.data(), r.image.pixels.data(),
                                                  ref.image.pixels.size() * sizeof(glm::vec3)),
                                      0)
                                << name << ": " << rt::name(integrator) << " " << rt::name(kind) << " " << int(mode)
                                << " " << int(b) << " " << threads << " threads";
                        }
            }
    }
}

// Flush-to-zero and denormals-are-zero in the render threads change no image
// bit of the shipped scenes (they are on by default: some CPUs take microcode
// assists on denormal operands), and the caller's float mode is put back.
TEST(Render, FlushingDenormalsChangesNoImageBit) {
    for (const char* name :
         {"scenes/default.toml", "scenes/original.toml", "scenes/original-next.toml", "scenes/cornell.toml"}) {
        const test::Loaded s = [&] {
            test::Loaded x = load_scene(test::source_path(name));
            x.prepare(x.render);
            return x;
        }();
        SceneSettings rs = test::sized(s.render, 64, 48, 2);
        rs.flush_denormals = false;
        const RenderResult ieee = render(s, rs);
        rs.flush_denormals = true;
#if RT_SSE
        const unsigned before = _mm_getcsr() & 0x8040u;
#endif
        const RenderResult flushed = render(s, rs);
#if RT_SSE
        EXPECT_EQ(_mm_getcsr() & 0x8040u, before) << "the caller's float mode was not restored";
#endif
        EXPECT_EQ(std::memcmp(ieee.image.pixels.data(), flushed.image.pixels.data(),
                              ieee.image.pixels.size() * sizeof(glm::vec3)),
                  0)
            << name;
    }
}

namespace {

const char* degenerate_base = R"(
[render]
width = 24
height = 16
spp = 2
max_depth = 4
light_samples = 2
background = [0, 0, 0]
[camera]
position = [0, 1, -6]
look_at = [0, 0.5, 0]
[materials]
white = { type = "diffuse", albedo = [0.8, 0.8, 0.8] }
[[plane]]
point = [0, -1, 0]
normal = [0, 1, 0]
material = "white"
)";

// Every value finite and non-negative; returns the image's sum.
double finite_sum(const Image& img) {
    double sum = 0;
    for (const glm::vec3& p : img.pixels)
        for (int c = 0; c < 3; ++c) {
            EXPECT_TRUE(std::isfinite(p[c]) && p[c] >= 0.0f) << p[c];
            sum += p[c];
        }
    return sum;
}

test::Loaded degenerate(const std::string& extra, int copies = 0, Structure structure = Structure::Bvh) {
    test::Loaded s = parse_scene(std::string(degenerate_base) + extra, "degenerate.toml");
    for (int i = 0; i < copies; ++i) s.add(std::make_unique<Sphere>(glm::vec3(0.0f, 0.5f, 0.0f), 1.0f));
    StructureSettings sp = s.render;
    sp.structure = structure;
    s.prepare(sp);
    return s;
}

}  // namespace

// Degenerate scenes render, finite, with the answer they must give:
// 100,000 identical spheres (every centroid and box equal: no split
// separates them) and 1,000 at one point give the one sphere's image bit for
// bit, with every structure; zero objects give the background; extreme
// aspect ratios render every pixel; a camera inside an opaque sphere sees
// its unlit inside (black); a light inside an opaque sphere lights nothing
// outside it; zero-intensity lights light nothing.
TEST(Render, DegenerateScenes) {
    const std::string light = "[[light]]\nposition = [2, 4, -3]\nintensity = 60\n";
    const std::string ball = "[[sphere]]\ncenter = [0, 0.5, 0]\nradius = 1\nmaterial = \"white\"\n";
    const RenderResult one = render(degenerate(ball + light), degenerate(ball + light).render);
    const double lit = finite_sum(one.image);
    EXPECT_GT(lit, 1.0);
    for (Structure st : {Structure::None, Structure::Bvh, Structure::Mix}) {
        for (int copies : {999, 99999}) {
            if (st == Structure::None && copies > 1000) continue;  // brute force over 1e5 spheres: minutes, same answer
            const test::Loaded many = degenerate(ball + light, copies, st);
            const RenderResult r = render(many, many.render);
            EXPECT_EQ(0, std::memcmp(r.image.pixels.data(), one.image.pixels.data(),
                                     one.image.pixels.size() * sizeof(glm::vec3)))
                << copies + 1 << " identical spheres, structure " << int(st);
        }
    }
    // No objects at all (the plane removed): the background, and a warning-free render.
    {
        test::Loaded s = parse_scene(R"(
[render]
width = 8
height = 8
spp = 1
background = [0.25, 0.5, 1]
[camera]
position = [0, 0, -5]
look_at = [0, 0, 0]
)",
                                     "empty.toml");
        s.prepare(s.render);
        const RenderResult r = render(s, s.render);
        for (const glm::vec3& p : r.image.pixels) EXPECT_EQ(p, glm::vec3(0.25f, 0.5f, 1.0f));
    }
    // Extreme aspect ratios: 4096 x 1 and 1 x 4096.
    for (auto [w, h] : {std::pair{4096, 1}, std::pair{1, 4096}}) {
        test::Loaded s = degenerate(ball + light);
        RenderSettings p = s.render;
        p.width = w;
        p.height = h;
        const RenderResult r = render(s, p);
        ASSERT_EQ(r.image.pixels.size(), 4096u);
        EXPECT_GT(finite_sum(r.image), 0.0);
    }
    // The camera inside an opaque sphere: the light outside cannot reach its inside.
    {
        const test::Loaded s =
            degenerate("[[sphere]]\ncenter = [0, 1, -6]\nradius = 2\nmaterial = \"white\"\n" + light);
        EXPECT_EQ(finite_sum(render(s, s.render).image), 0.0);
    }
    // A light inside an opaque sphere: nothing outside it is lit.
    {
        const test::Loaded s = degenerate(ball + "[[light]]\nposition = [0, 0.5, 0]\nintensity = 60\n");
        EXPECT_EQ(finite_sum(render(s, s.render).image), 0.0);
    }
    // Zero-intensity point and area lights.
    {
        const test::Loaded s =
            degenerate(ball +
                       "[[light]]\nposition = [2, 4, -3]\nintensity = 0\n"
                       "[[light]]\ntype = \"sphere\"\ncenter = [-2, 3, -2]\nradius = 0.5\nradiance = 0\n");
        EXPECT_EQ(finite_sum(render(s, s.render).image), 0.0);
    }
}

// Issue 22, items 11 and 12: the first scene is in scenes/README.md whole
// (the block there is scenes/first.toml byte for byte), and it shows the
// convention it states: the camera looks along -z, so the red sphere at
// x = -1.2 is on the left of the image and the mirror at +1.2 on the right.
TEST(Render, TheFirstSceneIsTheReadmesAndShowsMinusXOnTheLeft) {
    const std::string file = rt::test::read_text(rt::test::source_path("scenes/first.toml"));
    const std::string readme = rt::test::read_text(rt::test::source_path("scenes/README.md"));
    ASSERT_FALSE(file.empty());
    EXPECT_NE(readme.find("```toml\n" + file + "```"), std::string::npos)
        << "scenes/README.md's first scene is not scenes/first.toml";
    test::Loaded s = load_scene(rt::test::source_path("scenes/first.toml"));
    SceneSettings rs = s.render;
    rs.width = 64;
    rs.height = 36;
    rs.spp = 1;
    s.prepare(rs);
    const Image img = render(s, rs).image;
    // Redness (r - g) summed over each half at the spheres' height.
    double left = 0.0, right = 0.0;
    for (int y = 10; y < 26; ++y)
        for (int x = 0; x < 64; ++x) (x < 32 ? left : right) += img.at(x, y).r - img.at(x, y).g;
    EXPECT_GT(left, 4.0 * std::max(right, 0.01)) << "left " << left << ", right " << right;
}
