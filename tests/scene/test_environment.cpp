// The environment light (scene/environment.h): its sampling follows the
// map's luminance times sin(theta) (chi-square over the texels), the density
// it reports is the one it samples with and integrates to 1 over the
// sphere, a constant map renders as the same constant background does, a
// small bright patch is found by its light samples with far less variance
// than by cosine-weighted bounces, and Whitted lights a diffuse point by it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "base/error.h"
#include "helpers.h"
#include "integrators/testing.h"
#include "io/image_file.h"
#include "scene/environment.h"

namespace fs = std::filesystem;
using namespace rt;

namespace {

using test::pi;

std::shared_ptr<TextureImage> map_of(int w, int h, std::uint32_t seed) {
    auto im = std::make_shared<TextureImage>();
    im->width = w;
    im->height = h;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (int i = 0; i < w * h; ++i) im->texels.push_back({unit(rng), unit(rng), unit(rng)});
    return im;
}

// The texel a direction of the map's frame falls in (no rotation).
std::size_t texel_of(const glm::vec3& d, int w, int h) {
    double phi = std::atan2(double(d.z), double(d.x));
    if (phi < 0) phi += 2 * pi;
    const double theta = std::acos(std::clamp(double(d.y), -1.0, 1.0));
    const int x = std::min(w - 1, int(phi / (2 * pi) * w)), y = std::min(h - 1, int(theta / pi * h));
    return std::size_t(y) * std::size_t(w) + std::size_t(x);
}

fs::path env_dir() { return test::fresh_dir("rt_env_"); }

}  // namespace

TEST(Environment, SamplingFollowsLuminanceTimesSinTheta) {
    const int w = 16, h = 8;
    auto im = map_of(w, h, 4);
    im->texels[std::size_t(3 * w + 5)] = glm::vec3(40.0f);  // a bright texel
    im->texels[std::size_t(6 * w + 1)] = glm::vec3(0.0f);   // a black one: never sampled
    const Environment env(im, 2.0f, 0.0f);
    std::vector<double> want(std::size_t(w * h)), got(std::size_t(w * h), 0.0);
    double total = 0.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const glm::vec3 c = im->at(x, y);
            const double lum = 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
            total += want[std::size_t(y * w + x)] = lum * std::sin(pi * (y + 0.5) / h);
        }
    const int n = 400000;
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    int disagree = 0;  // pdf() of the sampled direction off the sampled density
    double worst_pdf = 0.0;
    for (int k = 0; k < n; ++k) {
        glm::vec3 dir;
        float pdf = 0.0f;
        ASSERT_TRUE(env.sample({unit(rng), unit(rng)}, dir, pdf));
        EXPECT_NEAR(glm::length(dir), 1.0f, 1e-5f);
        got[texel_of(dir, w, h)] += 1;
        // Near a pole sin(theta) of the float direction is off by its own
        // rounding; at a texel's edge the rounded direction may land next
        // door. Elsewhere the two agree.
        const double off = std::fabs(double(env.pdf(dir)) - pdf) / pdf;
        if (std::fabs(dir.y) < 0.999f && off <= 1e-3) worst_pdf = std::max(worst_pdf, off);
        disagree += off > 1e-3 && std::fabs(dir.y) < 0.9999f;
    }
    EXPECT_LT(disagree, n / 10000) << "the density sample() returns against pdf()";
    EXPECT_LT(worst_pdf, 1e-4);
    EXPECT_EQ(got[std::size_t(6 * w + 1)], 0.0);
    double chi2 = 0.0;
    int dof = -1;
    for (std::size_t i = 0; i < want.size(); ++i) {
        const double e = want[i] / total * n;
        if (e < 5.0) continue;
        chi2 += (got[i] - e) * (got[i] - e) / e;
        ++dof;
    }
    std::printf("  chi2 %.1f on %d dof\n", chi2, dof);
    EXPECT_LT(chi2, dof + 6.0 * std::sqrt(2.0 * dof));
}

// pdf() integrates to 1 over the sphere, for a rotated map too, and the
// rotation moves the map: +z of the map is seen toward +x at 90 degrees.
TEST(Environment, DensityIntegratesToOneAndRotationTurnsTheMap) {
    auto im = map_of(12, 6, 7);
    for (const float rotate : {0.0f, 90.0f, 33.0f}) {
        const Environment env(im, 1.0f, rotate);
        double sum = 0.0;
        const int nt = 600, np = 1200;
        for (int i = 0; i < nt; ++i)
            for (int j = 0; j < np; ++j) {
                const double theta = pi * (i + 0.5) / nt, phi = 2 * pi * (j + 0.5) / np;
                const glm::vec3 d(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                                  float(std::sin(theta) * std::sin(phi)));
                sum += env.pdf(d) * std::sin(theta) * (pi / nt) * (2 * pi / np);
            }
        EXPECT_NEAR(sum, 1.0, 2e-3) << rotate;
    }
    const Environment turned(im, 1.0f, 90.0f), still(im, 1.0f, 0.0f);
    const glm::vec3 a = turned.radiance(glm::normalize(glm::vec3(1.0f, 0.1f, 0.02f)));
    const glm::vec3 b = still.radiance(glm::normalize(glm::vec3(-0.02f, 0.1f, 1.0f)));
    EXPECT_EQ(a, b);
}

// A constant map of radiance c renders as background = c does, within the
// noise of the two images (path tracing, light samples and bounces MIS-weighted).
TEST(Environment, AConstantMapEqualsTheBackground) {
    const fs::path d = env_dir();
    Image sky(8, 4);
    for (glm::vec3& p : sky.pixels) p = {0.6f, 0.7f, 0.9f};
    write_image((d / "sky.pfm").string(), sky, {});
    const std::string body = R"(
[camera]
position = [0, 1.5, -5]
look_at = [0, 0.8, 0]
[materials]
floor = { type = "diffuse", albedo = [0.5, 0.5, 0.5] }
red = { type = "diffuse", albedo = [0.8, 0.2, 0.2] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
[[sphere]]
center = [0, 1, 0]
radius = 1
material = "red"
)";
    const std::string size = "[render]\nwidth = 48\nheight = 36\nspp = 64\nintegrator = \"path\"\n";
    std::ofstream(d / "bg.toml") << size << "background = [0.6, 0.7, 0.9]\n" << body;
    std::ofstream(d / "env.toml") << size << body << "[environment]\nfile = \"sky.pfm\"\n";
    Image img[2];
    for (int k = 0; k < 2; ++k) {
        test::Loaded s = load_scene((d / (k == 0 ? "bg.toml" : "env.toml")).string());
        SceneSettings rs = s.render;
        rs.seed = 11 + std::uint64_t(k);
        s.prepare(rs);
        img[k] = render(s, rs).image;
    }
    double sum = 0.0, sum2 = 0.0, mean0 = 0.0;
    const std::size_t n = img[0].pixels.size();
    for (std::size_t i = 0; i < n; ++i) {
        const double diff = double(img[1].pixels[i].x) - img[0].pixels[i].x;
        sum += diff;
        sum2 += diff * diff;
        mean0 += img[0].pixels[i].x / double(n);
    }
    const double mean = sum / double(n), se = std::sqrt((sum2 / double(n) - mean * mean) / double(n));
    std::printf("  image mean %.5f; environment - background %.6f +- %.6f\n", mean0, mean, se);
    EXPECT_LT(std::fabs(mean), 4.0 * se + 1e-5);
    EXPECT_GT(se, 0.0);
}

// A black map with one bright texel over a diffuse floor: the environment's
// light samples (MIS) find it with far less variance than bounce rays alone,
// both with the same mean.
TEST(Environment, ASmallBrightPatchIsFoundByItsLightSamples) {
    auto im = std::make_shared<TextureImage>();
    im->width = 64;
    im->height = 32;
    im->texels.assign(64 * 32, glm::vec3(0.0f));
    im->texels[std::size_t(6 * 64 + 20)] = glm::vec3(500.0f);  // theta about 0.65 rad from +y
    test::Loaded s = test::scene_from(R"(
[materials]
floor = { type = "diffuse", albedo = [0.5, 0.5, 0.5] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
)");
    s.environment = std::make_shared<Environment>(im, 1.0f, 0.0f);
    RenderSettings p = s.render;
    p.integrator = IntegratorKind::Path;
    p.max_bounces = 1;
    p.spp = 20000;
    const PathTracer path(s, p);
    const Ray ray{{0.0f, 1.0f, -1.0f}, glm::normalize(glm::vec3(0.0f, -1.0f, 1.0f))};
    double mean[2], var[2];
    for (int which = 0; which < 2; ++which) {
        double sum = 0.0, sum2 = 0.0;
        RayStats st;
        for (int k = 0; k < p.spp; ++k) {
            PathDebug dbg;
            dbg.sampling = which == 0 ? PathSampling::Mis : PathSampling::BounceOnly;
            const double v = trace_path_debug(path, ray, PathKey{3, std::uint32_t(k)}, st, dbg).x;
            sum += v;
            sum2 += v * v;
        }
        mean[which] = sum / p.spp;
        var[which] = sum2 / p.spp - mean[which] * mean[which];
    }
    const double se = std::sqrt(var[0] / p.spp + var[1] / p.spp);
    std::printf("  MIS %.5f (variance %.4g), bounce only %.5f (variance %.4g): %.0f times less\n", mean[0], var[0],
                mean[1], var[1], var[1] / var[0]);
    EXPECT_NEAR(mean[0], mean[1], 4.0 * se);
    EXPECT_GT(var[1], 20.0 * var[0]);
}

// Whitted lights a diffuse point by the environment's light samples: under a
// constant map of c with nothing in the way, the radiance is albedo x c.
TEST(Environment, WhittedLightsADiffusePointByIt) {
    auto im = std::make_shared<TextureImage>();
    im->width = 8;
    im->height = 4;
    im->texels.assign(32, glm::vec3(0.5f, 1.0f, 2.0f));
    test::Loaded s = test::scene_from(R"(
[render]
light_samples = 4096
[materials]
floor = { type = "diffuse", albedo = [0.5, 0.5, 0.5] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
)");
    s.environment = std::make_shared<Environment>(im, 1.0f, 0.0f);
    const Ray ray{{0.0f, 1.0f, -1.0f}, glm::normalize(glm::vec3(0.0f, -1.0f, 1.0f))};
    const glm::vec3 L = test::radiance(s, ray);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(L[c], 0.5f * im->texels[0][c], 0.01f * im->texels[0][c]) << c;
    // A ray that leaves sees the map, times strength.
    const glm::vec3 up = test::radiance(s, Ray{{0.0f, 1.0f, 0.0f}, {0.0f, 1.0f, 0.0f}});
    EXPECT_EQ(up, im->texels[0]);
}

TEST(Environment, LoaderKeysAndRefusals) {
    const fs::path d = env_dir();
    Image sky(4, 2);
    for (glm::vec3& p : sky.pixels) p = glm::vec3(1.0f);
    write_image((d / "sky.pfm").string(), sky, {});
    std::ofstream(d / "ok.toml") << "[environment]\nfile = \"sky.pfm\"\nstrength = 2\nrotate = 45\n";
    const test::Loaded s = load_scene((d / "ok.toml").string());
    ASSERT_TRUE(s.environment);
    EXPECT_EQ(s.environment->strength(), 2.0f);
    auto error_of = [&](const std::string& text) {
        std::ofstream(d / "bad.toml") << text;
        try {
            load_scene((d / "bad.toml").string());
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(error_of("[render]\nbackground = [1, 1, 1]\n[environment]\nfile = \"sky.pfm\"\n")
                  .find("remove 'background' from [render]"),
              std::string::npos);
    EXPECT_NE(error_of("[environment]\nfile = \"none.hdr\"\n").find("bad.toml:2:"), std::string::npos);
    EXPECT_NE(error_of("[environment]\nfile = \"sky.pfm\"\nstrength = 0\n").find("must be > 0"), std::string::npos);
    EXPECT_NE(error_of("[environment]\nfile = \"sky.pfm\"\nsize = 3\n").find("'size'"), std::string::npos);
}
