// The path tracer against analytic answers: the white furnace (every path
// ends in the sky or at the bounce bound, carrying throughput 1), Russian
// roulette on a sphere of albedo 0.8 (0.8 in expectation), Whitted's direct
// light when no bounce follows the first hit, multiple importance sampling
// against either strategy alone, and no NaN or infinity where glass and
// lights make them easy.
#include <cmath>
#include <cstdio>
#include <cstring>

#include <gtest/gtest.h>

#include "helpers.h"
#include "integrators/testing.h"
#include "integrators/whitted.h"
#include "io/names.h"

using namespace rt;

namespace {

// Mean and standard error of values.
struct Stats {
    double sum = 0, sum2 = 0;
    std::size_t n = 0;
    void add(double x) {
        sum += x;
        sum2 += x * x;
        ++n;
    }
    double mean() const { return sum / double(n); }
    double variance() const { return n > 1 ? std::max(0.0, (sum2 - sum * sum / double(n)) / double(n - 1)) : 0.0; }
    double se() const { return std::sqrt(variance() / double(n)); }
};

double mean3(const glm::vec3& v) { return (double(v.x) + v.y + v.z) / 3.0; }

// The furnace: albedos and mirror tints 1, no absorption, no lights, a sky
// of radiance 1.
void make_furnace(Scene& s) {
    for (Material& m : s.materials) {
        if (m.kind != MaterialKind::Dielectric) m.color = glm::vec3(1.0f);
        m.absorption = glm::vec3(0.0f);
    }
    s.point_lights.clear();
    s.background = glm::vec3(1.0f);
}

// The Cornell box without its light.
const char* cornell_dark = R"(
[render]
width = 24
height = 24
spp = 16
[camera]
position = [2.75, 2.75, -8.0]
look_at = [2.75, 2.75, 0]
fov = 38
[materials]
white = { type = "diffuse", albedo = [0.73, 0.73, 0.73] }
red = { type = "diffuse", albedo = [0.63, 0.065, 0.05] }
glass = { type = "dielectric", ior = 1.5 }
mirror = { type = "reflective", tint = [0.95, 0.95, 0.95] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "white"
[[plane]]
point = [0, 5.5, 0]
normal = [0, -1, 0]
material = "white"
[[plane]]
point = [0, 0, 5.5]
normal = [0, 0, -1]
material = "white"
[[plane]]
point = [5.5, 0, 0]
normal = [-1, 0, 0]
material = "red"
[[plane]]
point = [0, 0, 0]
normal = [1, 0, 0]
material = "white"
[[sphere]]
center = [3.9, 1.0, 3.6]
radius = 1.0
material = "mirror"
[[sphere]]
center = [1.6, 1.0, 2.2]
radius = 1.0
material = "glass"
)";

// Glass in glass in water, on a mirror floor, open to the sky.
const char* nested_glass = R"(
[render]
width = 24
height = 24
spp = 16
[camera]
position = [0, 1, -6]
look_at = [0, 0.8, 0]
fov = 40
[materials]
floor = { type = "reflective", tint = [0.5, 0.5, 0.5] }
glass = { type = "dielectric", ior = 1.5, priority = 2 }
water = { type = "dielectric", ior = 1.33, absorption = [0.2, 0.1, 0.05], priority = 1 }
wall = { type = "diffuse", albedo = [0.5, 0.5, 0.5] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
[[plane]]
point = [0, 0, 4]
normal = [0, 0, -1]
material = "wall"
[[sphere]]
center = [0, 1, 0]
radius = 1
material = "water"
[[sphere]]
center = [0, 1, 0]
radius = 0.6
material = "glass"
[[sphere]]
center = [0.3, 1.2, 0]
radius = 0.2
material = "glass"
)";

struct Furnace {
    Stats value, cut, sum;
    std::size_t not_one = 0;  // paths whose value + cut is not exactly 1
    double bounces = 0;       // mean bounce rays per path
    double whitted = 0;       // Whitted's image mean, for the record
};

Furnace furnace(Scene& s, const RenderSettings& params) {
    Furnace f;
    RayStats st;
    const Camera cam(s.camera, params.width, params.height);
    for (int y = 0; y < params.height; ++y)
        for (int x = 0; x < params.width; ++x) {
            const PixelRays pixel(params, x, y);
            for (int k = 0; k < params.spp; ++k) {
                PathKey key;
                const Ray r = pixel.ray(cam, k, &key);
                PathDebug debug;
                const glm::vec3 v = trace_path_debug(PathTracer(s, params), r, key, st, debug);
                f.value.add(mean3(v));
                f.cut.add(mean3(debug.cut));
                f.sum.add(mean3(v + debug.cut));
                if (v + debug.cut != glm::vec3(1.0f)) ++f.not_one;
                f.whitted += mean3(Whitted(s, params).trace(r, key, st));
            }
        }
    f.bounces = double(st.bounce + st.reflection + st.refraction) / double(f.value.n);
    f.whitted /= double(f.value.n);
    return f;
}

}  // namespace

// In a white furnace every path ends in the sky or at the bounce bound with
// throughput exactly 1 (albedo 1: cosine-weighted bounces carry the albedo;
// glass's Fresnel choice carries 1; roulette never fires at throughput 1),
// so value + cut = 1 for every path, whatever the geometry: the Cornell box
// without its light, the original's open box (most of its paths are cut by
// the bound: they need dozens of bounces to find the open side) and nested
// glass. Whitted renders these black where it sees a diffuse surface (its
// diffuse light is direct light only, and there are no lights).
TEST(Path, WhiteFurnaceValuePlusCutIsOne) {
    struct Case {
        const char* what;
        test::Loaded scene;
    };
    std::vector<Case> cases;
    cases.push_back({"cornell without its light", parse_scene(cornell_dark, "cornell-dark.toml")});
    {
        test::Loaded s = load_scene(test::source_path("scenes/original.toml"));
        s.random_spheres[0].count = 100;
        cases.push_back({"the original's open box", std::move(s)});
    }
    cases.push_back({"nested glass", parse_scene(nested_glass, "nested.toml")});
    for (Case& c : cases) {
        make_furnace(c.scene);
        SceneSettings rs = test::sized(c.scene.render, 24, 24, 16);
        rs.integrator = IntegratorKind::Path;
        c.scene.prepare(rs);
        const Furnace f = furnace(c.scene, rs);
        std::printf(
            "  furnace, %s: value %.4f, cut %.4f, value + cut %.6f +- %.1e; %zu of %zu paths not 1; %.1f bounces a "
            "path; "
            "Whitted's mean %.3f\n",
            c.what, f.value.mean(), f.cut.mean(), f.sum.mean(), f.sum.se(), f.not_one, f.value.n, f.bounces, f.whitted);
        EXPECT_EQ(f.not_one, 0u) << c.what;
        EXPECT_NEAR(f.sum.mean(), 1.0, 3.0 * f.sum.se() + 1e-12) << c.what;
        EXPECT_LT(f.whitted, 0.9) << c.what << ": Whitted is wrong here (black diffuse surfaces)";
    }
}

// Roulette fires below throughput 1: a convex diffuse sphere of albedo 0.8
// under a sky of 1 renders 0.8 exactly without roulette (every bounce
// escapes, carrying 0.8), and 0.8 in expectation with it from the first
// hit (survival 0.8, the survivors carrying 1).
TEST(Path, RussianRouletteKeepsTheExpectation) {
    test::Loaded s = test::scene_from(R"(
[render]
width = 16
height = 16
spp = 64
background = [1, 1, 1]
[camera]
position = [0, 0, -3]
look_at = [0, 0, 0]
fov = 30
[materials]
grey = { type = "diffuse", albedo = [0.8, 0.8, 0.8] }
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "grey"
)");
    RenderSettings rs = s.render;
    rs.integrator = IntegratorKind::Path;
    const Camera cam(s.camera, rs.width, rs.height);
    for (int from : {1000, 0}) {
        rs.roulette_from = from;
        Stats hits;
        std::size_t killed = 0;
        RayStats st;
        for (int y = 0; y < rs.height; ++y)
            for (int x = 0; x < rs.width; ++x) {
                const PixelRays pixel(rs, x, y);
                for (int k = 0; k < rs.spp; ++k) {
                    PathKey key;
                    const Ray r = pixel.ray(cam, k, &key);
                    Hit h;
                    if (!s.intersect(r, h, st)) continue;
                    const double v = mean3(PathTracer(s, rs).trace(r, key, st));
                    hits.add(v);
                    killed += v == 0.0;
                    if (from == 1000) {
                        EXPECT_EQ(v, double(0.8f)) << x << " " << y << " " << k;
                    }
                }
            }
        std::printf(
            "  albedo 0.8, roulette from bounce %d: mean %.4f +- %.4f over %zu hits, %zu paths ended by roulette\n",
            from, hits.mean(), hits.se(), hits.n, killed);
        ASSERT_GT(hits.n, 1000u);
        EXPECT_NEAR(hits.mean(), double(0.8f), 3.0 * hits.se() + 1e-9) << from;
        if (from == 0)
            EXPECT_GT(killed, hits.n / 10) << "roulette did not fire";
        else
            EXPECT_EQ(killed, 0u);
    }
}

// The bounce bound cuts scattering, not what the last vertex sees. With
// max_bounces 0 (no bounce after the first hit), under a sky of 1: a convex
// diffuse sphere of albedo 0.8 reads 0.8 (its final ray always escapes) and
// a mirror of tint 0.8 reads 0.8 (it sees the sky); a mirror facing a
// two-sided rectangle light of radiance 2 reads 1.6 where its ray comes
// straight back. So Mitsuba 3 renders them at max_depth 2. Before, the last
// vertex took light samples only, and all three read 0.
TEST(Path, TheBounceBoundKeepsWhatTheLastVertexSees) {
    const std::string head = R"(
[render]
width = 9
height = 9
spp = 16
max_bounces = 0
integrator = "path"
[camera]
position = [0, 0, -5]
look_at = [0, 0, 0]
fov = 30
[materials]
grey = { type = "diffuse", albedo = [0.8, 0.8, 0.8] }
mirror = { type = "reflective", tint = [0.8, 0.8, 0.8] }
)";
    struct Case {
        const char* what;
        std::string scene;
        float expect;
        bool centre_only;  // the pixel whose ray meets the sphere head-on
    };
    const Case cases[] = {
        {"a diffuse sphere under the sky", head + "[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"grey\"\n",
         0.8f, false},
        {"a mirror under the sky", head + "[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"mirror\"\n", 0.8f,
         false},
        {"a mirror facing a light",
         head + "[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"mirror\"\n[[light]]\ntype = \"rect\"\n"
                "corner = [-20, -20, -10]\nedge1 = [40, 0, 0]\nedge2 = [0, 40, 0]\nradiance = 2\ntwo_sided = true\n",
         0.8f * 2.0f, true},
    };
    for (const Case& c : cases) {
        std::string text = c.scene;
        if (!c.centre_only) text.insert(text.find("[camera]"), "background = [1, 1, 1]\n");
        test::Loaded s = test::scene_from(text);
        const RenderSettings rs = s.render;
        const Camera cam(s.camera, rs.width, rs.height);
        const PathTracer path(s, rs);
        RayStats st;
        int checked = 0;
        for (int y = 0; y < rs.height; ++y)
            for (int x = 0; x < rs.width; ++x) {
                if (c.centre_only && (x != rs.width / 2 || y != rs.height / 2)) continue;
                const PixelRays pixel(rs, x, y);
                for (int k = 0; k < rs.spp; ++k) {
                    PathKey key;
                    const Ray r = pixel.ray(cam, k, &key);
                    Hit h;
                    if (!s.intersect(r, h, st)) continue;
                    const glm::vec3 v = path.trace(r, key, st);
                    EXPECT_EQ(v, glm::vec3(c.expect)) << c.what << ": pixel " << x << " " << y << " sample " << k;
                    ++checked;
                }
            }
        EXPECT_GT(checked, c.centre_only ? rs.spp - 1 : 200) << c.what;
    }
}

namespace {

// Per pixel, the path tracer's and Whitted's means over spp samples each,
// and the standard error of their difference.
struct Compare {
    double max_z = 0;  // largest |difference| / its standard error over pixels
    double mean_path = 0, mean_whitted = 0;
    int pixels = 0;
    struct {
        int x = 0, y = 0;
        double path = 0, whitted = 0, se_path = 0, se_whitted = 0;
    } worst;  // the pixel of max_z
};

Compare compare(const Scene& s, RenderSettings path, RenderSettings whitted) {
    Compare c;
    RayStats st;
    const Camera cam(s.camera, path.width, path.height);
    for (int y = 0; y < path.height; ++y)
        for (int x = 0; x < path.width; ++x) {
            const PixelRays pp(path, x, y), pw(whitted, x, y);
            Stats a, b;
            for (int k = 0; k < path.spp; ++k) {
                PathKey key;
                const Ray r = pp.ray(cam, k, &key);
                a.add(mean3(PathTracer(s, path).trace(r, key, st)));
                PathKey kw;
                const Ray rw = pw.ray(cam, k, &kw);
                b.add(mean3(Whitted(s, whitted).trace(rw, kw, st)));
            }
            const double se = std::sqrt(a.se() * a.se() + b.se() * b.se());
            const double d = std::fabs(a.mean() - b.mean());
            // Pixels where both are exact (black, or the same constant) need no error.
            const double z = se > 0 ? d / se : (d < 1e-6 ? 0.0 : INFINITY);
            if (z > c.max_z) {
                c.max_z = z;
                c.worst = {x, y, a.mean(), b.mean(), a.se(), b.se()};
            }
            c.mean_path += a.mean();
            c.mean_whitted += b.mean();
            ++c.pixels;
        }
    c.mean_path /= c.pixels;
    c.mean_whitted /= c.pixels;
    return c;
}

}  // namespace

// With no bounce after the first hit (max_bounces 0: light sampled in full
// at the one diffuse vertex), the path tracer's expected image is Whitted's
// on a scene without mirrors or glass (point lights, a rectangle and a
// sphere light, the light chosen by power instead of every light sampled).
// With a mirror the camera sees everything through, one bounce (the
// mirror's) makes the two count depth alike, and the same holds. (4 light
// samples a vertex: with 1, a light of 8 % of the power is picked for 3 of a
// pixel's 256 samples, and a pixel it alone lights reads 0 with an
// estimated error of 0.)
TEST(Path, NoBounceEqualsWhittedDirectLight) {
    const std::string lights = R"(
[[light]]
position = [-2, 4, -2]
intensity = 60
color = [1, 0.8, 0.6]
[[light]]
type = "rect"
corner = [0.5, 3, -0.5]
edge1 = [1, 0, 0]
edge2 = [0, 0, 1]
radiance = 6
[[light]]
type = "sphere"
center = [-1.5, 1.5, 1.5]
radius = 0.3
radiance = 20
color = [0.6, 0.8, 1]
)";
    const std::string diffuse = R"(
[render]
width = 12
height = 12
spp = 256
light_samples = 4
[camera]
position = [0, 2, -5]
look_at = [0, 0.5, 0]
fov = 50
[materials]
white = { type = "diffuse", albedo = [0.7, 0.7, 0.7] }
red = { type = "diffuse", albedo = [0.7, 0.2, 0.1] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "white"
[[sphere]]
center = [0, 0.7, 0.5]
radius = 0.7
material = "red"
)" + lights;
    // The camera looks down at a mirror floor, which shows the red sphere
    // and a white wall standing behind the camera.
    const std::string mirror = R"(
[render]
width = 12
height = 12
spp = 256
light_samples = 4
max_depth = 1
[camera]
position = [0, 3, -1]
look_at = [0, 0, 0.5]
fov = 30
[materials]
white = { type = "diffuse", albedo = [0.7, 0.7, 0.7] }
red = { type = "diffuse", albedo = [0.7, 0.2, 0.1] }
mirror = { type = "reflective", tint = [0.9, 0.9, 0.9] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "mirror"
[[plane]]
point = [0, 0, -6]
normal = [0, 0, 1]
material = "white"
[[sphere]]
center = [0, 4, 2.5]
radius = 0.8
material = "red"
)" + lights;
    for (const auto& [what, text, bounces] :
         {std::tuple{"diffuse", diffuse, 0}, std::tuple{"through a mirror", mirror, 1}}) {
        test::Loaded s = test::scene_from(text);
        RenderSettings path = s.render, whitted = s.render;
        path.integrator = IntegratorKind::Path;
        path.max_bounces = bounces;
        path.roulette_from = 1000;
        const Compare c = compare(s, path, whitted);
        std::printf(
            "  %s: image means path %.5f, Whitted %.5f; largest |difference| %.2f standard errors over %d pixels (at "
            "%d, %d: "
            "%.5f +- %.5f against %.5f +- %.5f)\n",
            what, c.mean_path, c.mean_whitted, c.max_z, c.pixels, c.worst.x, c.worst.y, c.worst.path, c.worst.se_path,
            c.worst.whitted, c.worst.se_whitted);
        EXPECT_GT(c.mean_whitted, 0.01) << what << ": the scene is dark; the test lost its point";
        // 144 pixels: the largest of 144 |z| is below 4.5 but for a 1e-3 chance.
        EXPECT_LT(c.max_z, 4.5) << what;
    }
}

// A lamp in a closed room (six planes) beside a sun 10^12 times as strong
// outside it: by power alone the lamp's share, below float's 2^-24, was 0,
// and the room rendered exactly black where Whitted lights it. Every light
// keeps a share of at least 1/16 over the lights (LightPicker): the path
// tracer's direct light equals Whitted's.
TEST(Path, ALampBesideTheSunIsStillChosen) {
    test::Loaded s = test::scene_from(R"(
[render]
width = 8
height = 8
spp = 1024
light_samples = 4
[camera]
position = [0, 1.5, -1.5]
look_at = [0, 0, 0]
[materials]
white = { type = "diffuse", albedo = [0.7, 0.7, 0.7] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "white"
[[plane]]
point = [0, 2, 0]
normal = [0, -1, 0]
material = "white"
[[plane]]
point = [-2, 0, 0]
normal = [1, 0, 0]
material = "white"
[[plane]]
point = [2, 0, 0]
normal = [-1, 0, 0]
material = "white"
[[plane]]
point = [0, 0, -2]
normal = [0, 0, 1]
material = "white"
[[plane]]
point = [0, 0, 2]
normal = [0, 0, -1]
material = "white"
[[light]]
position = [0, 1.8, 0]
intensity = 1
[[light]]
position = [0, 50, 0]
intensity = 1e12
)");
    RenderSettings path = s.render, whitted = s.render;
    path.integrator = IntegratorKind::Path;
    path.max_bounces = 0;
    const Compare c = compare(s, path, whitted);
    std::printf("  closed room: image means path %.5f, Whitted %.5f; largest |difference| %.2f standard errors\n",
                c.mean_path, c.mean_whitted, c.max_z);
    EXPECT_GT(c.mean_whitted, 0.01);
    EXPECT_LT(c.max_z, 4.5);
    EXPECT_NEAR(c.mean_path, c.mean_whitted, 0.05 * c.mean_whitted);
}

// Multiple importance sampling on a floor lit by one tiny bright sphere and
// one huge dim rectangle, both sampled by area (direct light only:
// max_bounces 1 and nothing above to bounce off). Light samples alone,
// bounce rays alone and both weighted agree in expectation. At equal cost
// (one light sample and one bounce ray against two of either) the weighted
// estimator is below each single one where the other fails: under the tiny
// light bounce rays rarely find it; under the huge light far from the tiny
// one, area samples of it are poor. Over the points, its summed relative
// variance (variance / mean^2: each point's error relative to its
// brightness) is within 1.1 of the better single strategy's. Its summed
// absolute variance is not: the points under the tiny light dominate that
// sum, and there two light samples beat one light sample and a nearly
// useless bounce ray (the output prints both sums).
TEST(Path, MisBeatsEitherStrategyWhereTheOtherFails) {
    const std::string text = R"(
[render]
spp = 1
light_samples = 1
light_strategy = "area"
[camera]
position = [0, 10, -10]
look_at = [0, 0, 0]
[materials]
white = { type = "diffuse", albedo = [0.8, 0.8, 0.8] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "white"
[[light]]
type = "sphere"
center = [2, 1, 0]
radius = 0.05
radiance = 640
[[light]]
type = "rect"
corner = [-20, 1.5, -20]
edge1 = [40, 0, 0]
edge2 = [0, 0, 40]
radiance = 0.5
)";
    test::Loaded s = test::scene_from(text);
    // Points on the floor: two under the tiny light, two under the huge one
    // far from the tiny one, one between.
    const glm::vec3 points[] = {
        {2.0f, 0, 0.3f}, {1.7f, 0, -0.2f}, {-6.0f, 0, 5.0f}, {-12.0f, 0, -9.0f}, {0.0f, 0, 0.0f}};
    using Sampling = PathDebug::Sampling;
    constexpr int samples = 16384;
    double var[std::size(points)][3], mean[std::size(points)][3];
    double absolute[3] = {0, 0, 0}, relative[3] = {0, 0, 0};
    const char* names[3] = {"MIS", "light only", "bounce only"};
    for (std::size_t pi = 0; pi < std::size(points); ++pi) {
        Stats st[3];
        for (int which = 0; which < 3; ++which) {
            RenderSettings p = s.render;
            p.integrator = IntegratorKind::Path;
            p.max_bounces = 1;
            p.roulette_from = 1000;
            // Equal cost: MIS takes one light sample and one bounce ray a
            // path; light only two light samples; bounce only two paths.
            if (which == 1) p.light_samples = 2;
            const int paths = which == 2 ? 2 * samples : samples;
            p.spp = paths;
            const Ray down{points[pi] + glm::vec3(0, 0.5f, -0.5f), glm::normalize(glm::vec3(0, -0.5f, 0.5f))};
            RayStats rs;
            for (int k = 0; k < paths; ++k) {
                PathDebug d;
                d.sampling = which == 0 ? Sampling::Mis : which == 1 ? Sampling::LightOnly : Sampling::BounceOnly;
                st[which].add(
                    mean3(trace_path_debug(PathTracer(s, p), down, PathKey{hash(pi, 77), std::uint32_t(k)}, rs, d)));
            }
            // Bounce only: two paths make one equal-cost sample.
            var[pi][which] = which == 2 ? st[which].variance() / 2.0 : st[which].variance();
            mean[pi][which] = st[which].mean();
            std::printf("  point %zu, %-11s: mean %.5f +- %.5f, variance of an equal-cost sample %.4g\n", pi,
                        names[which], st[which].mean(), st[which].se(), var[pi][which]);
        }
        for (int which = 1; which < 3; ++which)
            EXPECT_NEAR(st[which].mean(), st[0].mean(), 4.0 * std::hypot(st[which].se(), st[0].se()))
                << pi << " " << names[which];
        for (int which = 0; which < 3; ++which) {
            absolute[which] += var[pi][which];
            relative[which] += var[pi][which] / (mean[pi][0] * mean[pi][0]);
        }
    }
    std::printf(
        "  summed over the points: relative variance MIS %.4g, light only %.4g, bounce only %.4g; absolute variance "
        "%.4g, "
        "%.4g, %.4g\n",
        relative[0], relative[1], relative[2], absolute[0], absolute[1], absolute[2]);
    for (std::size_t pi : {0, 1}) EXPECT_LT(var[pi][0], var[pi][2]) << "under the tiny light, point " << pi;
    for (std::size_t pi : {2, 3}) EXPECT_LT(var[pi][0], var[pi][1]) << "under the huge light, point " << pi;
    EXPECT_LE(relative[0], 1.1 * std::min(relative[1], relative[2]));
}

// No NaN, infinity or negative value from the path tracer on the shipped
// scenes with glass and area lights (grazing refraction, lights behind
// surfaces, the camera inside nothing), on either light strategy.
TEST(Path, FiniteOnTheShippedScenes) {
    for (const char* name :
         {"scenes/cornell.toml", "scenes/glass.toml", "scenes/default.toml", "scenes/original-next.toml",
          "scenes/materials.toml", "scenes/bunny-sky.toml", "scenes/blocks.toml"})
        for (LightStrategy strategy : {LightStrategy::Area, LightStrategy::SolidAngle}) {
            test::Loaded s = load_scene(test::source_path(name));
            SceneSettings rs = test::sized(s.render, 40, 30, 4);
            rs.integrator = IntegratorKind::Path;
            rs.light_strategy = strategy;
            s.prepare(rs);
            const RenderResult r = render(s, rs);
            for (std::size_t i = 0; i < r.image.pixels.size(); ++i) {
                const glm::vec3& p = r.image.pixels[i];
                ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && p.x >= 0 && p.y >= 0 &&
                            p.z >= 0)
                    << name << " " << rt::name(strategy) << ": pixel " << i % 40 << ", " << i / 40 << " is " << p.x
                    << " " << p.y << " " << p.z;
            }
        }
}

// Issue 22, item 17: --clamp L bounds what one contribution after the first
// bounce adds. Off (0) and a clamp above every contribution are the
// unclamped render bit for bit; a clamp of almost nothing leaves the direct
// light at the first hit alone, which on a scene of point lights (no MIS
// share at the first vertex) is the render with no bounce at all, within
// the clamp times the contributions a path can add; and a clamp between
// lowers the image's mean (it removes light) but no pixel goes negative.
TEST(Path, ClampBoundsWhatABounceAdds) {
    test::Loaded s = load_scene(test::source_path("scenes/original.toml"));
    SceneSettings rs = test::sized(s.render, 32, 32, 8);
    rs.integrator = IntegratorKind::Path;
    s.prepare(rs);
    auto image = [&](float clamp, int max_bounces) {
        SceneSettings r = rs;
        r.clamp = clamp;
        r.max_bounces = max_bounces;
        return render(s, r).image;
    };
    const Image off = image(0.0f, 64), huge = image(1e30f, 64), tiny = image(1e-9f, 64), none = image(0.0f, 0),
                mid = image(0.05f, 64);
    ASSERT_EQ(std::memcmp(off.pixels.data(), huge.pixels.data(), off.pixels.size() * sizeof(glm::vec3)), 0);
    double most = 0.0, sum_off = 0.0, sum_mid = 0.0;
    for (std::size_t i = 0; i < off.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            most = std::max(most, double(std::abs(tiny.pixels[i][c] - none.pixels[i][c])));
            sum_off += off.pixels[i][c];
            sum_mid += mid.pixels[i][c];
            ASSERT_GE(mid.pixels[i][c], 0.0f);
        }
    EXPECT_LT(most, 1e-9 * 2 * 65) << "a tiny clamp is not the direct light alone";
    EXPECT_LT(sum_mid, 0.999 * sum_off) << "a clamp of 0.05 removed no light";
}

// The path tracer's bounces off diffuse surfaces are counted as `bounce`,
// apart from the mirror rays (`reflection`): a scene of diffuse surfaces and
// one mirror sphere has both, Whitted takes no bounce, and the total counts
// each kind once.
TEST(Path, DiffuseBouncesAreCountedApartFromMirrorRays) {
    if (!RT_STATS) GTEST_SKIP() << "counters compiled out";
    test::Loaded s = parse_scene(R"(
[render]
width = 16
height = 16
spp = 4
[camera]
position = [0, 2, -5]
look_at = [0, 0.5, 0]
fov = 50
[materials]
white = { type = "diffuse", albedo = [0.7, 0.7, 0.7] }
mirror = { type = "reflective", tint = [0.9, 0.9, 0.9] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "white"
[[sphere]]
center = [0, 0.7, 0.5]
radius = 0.7
material = "mirror"
[[light]]
position = [-2, 4, -2]
intensity = 60
)",
                                 "bounces.toml");
    SceneSettings rs = s.render;
    s.prepare(rs);
    rs.integrator = IntegratorKind::Whitted;
    const RayStats whitted = render(s, rs).stats;
    EXPECT_EQ(whitted.bounce, 0u);
    EXPECT_GT(whitted.reflection, 0u);
    rs.integrator = IntegratorKind::Path;
    const RayStats path = render(s, rs).stats;
    EXPECT_GT(path.bounce, path.camera / 2) << "most camera rays meet the diffuse floor and bounce";
    EXPECT_GT(path.reflection, 0u);
    EXPECT_LT(path.reflection, path.bounce) << "diffuse bounces are counted as mirror rays";
    EXPECT_EQ(path.rays(), path.camera + path.shadow + path.bounce + path.reflection + path.refraction);
}
