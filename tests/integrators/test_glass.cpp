// Glass against textbook optics: Fresnel's equations, Snell's law through a
// slab, a sphere, a hollow sphere and touching media (each checked by a tiny
// light placed where the exact ray leaves, and the weight it arrives with),
// total internal reflection, Beer-Lambert absorption, a uniform sky (energy),
// the split tree's pruning, and transmissive shadows.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "helpers.h"
#include "integrators/dielectric.h"
#include "integrators/direct_light.h"
#include "io/image_file.h"

using namespace rt;
using rt::test::scene_from;

namespace {

// Fresnel in double, for the references.
double fresnel(double cos_i, double n1, double n2) {
    const double sin2_t = (n1 / n2) * (n1 / n2) * (1 - cos_i * cos_i);
    if (sin2_t >= 1) return 1;
    const double cos_t = std::sqrt(1 - sin2_t);
    const double rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    const double rp = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
    return (rs * rs + rp * rp) / 2;
}

// The transmittance from the transmission amplitudes (not 1 - R): the energy
// flux carried by the refracted wave.
double transmitted(double cos_i, double n1, double n2) {
    const double sin2_t = (n1 / n2) * (n1 / n2) * (1 - cos_i * cos_i);
    if (sin2_t >= 1) return 0;
    const double cos_t = std::sqrt(1 - sin2_t);
    const double ts = 2 * n1 * cos_i / (n1 * cos_i + n2 * cos_t), tp = 2 * n1 * cos_i / (n2 * cos_i + n1 * cos_t);
    return n2 * cos_t / (n1 * cos_i) * (ts * ts + tp * tp) / 2;
}

// A reference path in double: a ray refracted (never reflected) through
// interfaces given in order, each a sphere or a plane with the indices on
// its two sides. Returns the exit ray and the product of the 1 - R.
struct Interface {
    bool sphere;
    glm::dvec3 c;  // centre, or a point of the plane
    double r;      // radius; for a plane unused
    glm::dvec3 n;  // plane normal
    double n1, n2;
};
struct Path {
    glm::dvec3 o, d;
    double weight = 1.0;
};
Path follow(glm::dvec3 o, glm::dvec3 d, const std::vector<Interface>& faces) {
    Path p{o, glm::normalize(d)};
    for (const Interface& f : faces) {
        double t;
        glm::dvec3 n;
        if (f.sphere) {
            const glm::dvec3 l = p.o - f.c;
            const double b = glm::dot(l, p.d), c = glm::dot(l, l) - f.r * f.r;
            const double disc = std::sqrt(b * b - c);
            t = -b - disc > 1e-9 ? -b - disc : -b + disc;
            n = glm::normalize(p.o + t * p.d - f.c);
        } else {
            t = glm::dot(f.c - p.o, f.n) / glm::dot(p.d, f.n);
            n = f.n;
        }
        p.o += t * p.d;
        if (glm::dot(n, p.d) > 0) n = -n;  // facing the ray
        const double cos_i = -glm::dot(p.d, n), eta = f.n1 / f.n2;
        const double k = 1 - eta * eta * (1 - cos_i * cos_i);
        EXPECT_GT(k, 0.0) << "the reference path meets total internal reflection";
        p.weight *= 1 - fresnel(cos_i, f.n1, f.n2);
        p.d = glm::normalize(eta * p.d + (eta * cos_i - std::sqrt(k)) * n);
    }
    return p;
}

// A tiny sphere light (radius 1e-3, radiance 1000) at distance `at` along a
// ray, as TOML.
std::string beacon(const glm::dvec3& o, const glm::dvec3& d, double at) {
    const glm::dvec3 c = o + at * d;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "[[light]]\ntype = \"sphere\"\ncenter = [%.9g, %.9g, %.9g]\nradius = 0.001\nradiance = 1000\n", c.x,
                  c.y, c.z);
    return buf;
}

// The red channel of test::radiance (the lights and skies here are grey).
float red(const Scene& s, const RenderSettings& params, const Ray& r, RayStats* out = nullptr) {
    return test::radiance(s, params, r, out).x;
}
float red(const test::Loaded& s, const Ray& r, RayStats* out = nullptr) { return test::radiance(s, r, out).x; }

constexpr const char* slab = R"(
[render]
max_depth = 8
[materials]
glass = { type = "dielectric", ior = 1.5 }
[[plane]]
point = [0, 0, 0]
normal = [0, 0, -1]
material = "glass"
[[plane]]
point = [0, 0, 1]
normal = [0, 0, 1]
material = "glass"
)";

}  // namespace

TEST(Fresnel, MatchesTheEquationsAndTheirLimits) {
    for (float n : {1.33f, 1.5f, 2.4f}) {
        EXPECT_NEAR(fresnel_dielectric(1.0f, 1.0f / n), std::pow((n - 1) / (n + 1), 2), 1e-7) << n;  // normal incidence
        EXPECT_NEAR(fresnel_dielectric(1.0f, n), std::pow((n - 1) / (n + 1), 2), 1e-7) << n;         // from inside too
        for (int i = 0; i <= 100; ++i) {
            const double cos_i = i / 100.0;
            // R + T = 1, T from the transmission amplitudes, both sides.
            // Within float rounding (1e-5 near the critical angle, where R is steep).
            for (const auto& [n1, n2] : {std::pair{1.0, double(n)}, std::pair{double(n), 1.0}}) {
                const float R = fresnel_dielectric(float(cos_i), float(n1 / n2));
                EXPECT_NEAR(R, fresnel(cos_i, n1, n2), 1e-5) << n << " " << cos_i;
                if (R < 1.0f) {
                    EXPECT_NEAR(double(R) + transmitted(cos_i, n1, n2), 1.0, 1e-5) << n << " " << cos_i;
                }
            }
        }
        // Total internal reflection from the critical angle on.
        const double critical = std::asin(1.0 / n);
        EXPECT_EQ(fresnel_dielectric(float(std::cos(critical)) * 0.99999f, n), 1.0f);
        EXPECT_EQ(fresnel_dielectric(0.0f, n), 1.0f);
        EXPECT_LT(fresnel_dielectric(float(std::cos(critical - 0.01)), n), 1.0f);
        // Grazing incidence from outside: R -> 1.
        EXPECT_GT(fresnel_dielectric(1e-4f, 1.0f / n), 0.999f);
    }
    glm::vec3 out;
    EXPECT_FALSE(
        refract(glm::normalize(glm::vec3(0.9f, 0, 0.3f)), {0, 0, -1}, 1.5f, out));  // beyond the critical angle
}

// Through a slab the ray leaves parallel to where it came in, displaced by
// t sin(theta_i - theta_t) / cos(theta_t); it arrives with (1 - R)^2.
TEST(Glass, ASlabDisplacesARayByTheTextbookAmount) {
    const double theta = 0.6, n = 1.5, t = 1.0;
    const glm::dvec3 o(0, 0, -2), d(std::sin(theta), 0, std::cos(theta));
    const double theta_t = std::asin(std::sin(theta) / n);
    const double shift = t * std::sin(theta - theta_t) / std::cos(theta_t);
    const Path p = follow(o, d, {{false, {0, 0, 0}, 0, {0, 0, 1}, 1, n}, {false, {0, 0, 1}, 0, {0, 0, 1}, n, 1}});
    EXPECT_NEAR(glm::length(p.d - glm::normalize(d)), 0.0, 1e-12);  // parallel
    // The exit point's distance from the undeviated line, perpendicular to it.
    const glm::dvec3 w = p.o - o;
    EXPECT_NEAR(glm::length(w - glm::dot(w, glm::normalize(d)) * glm::normalize(d)), shift, 1e-12);
    const double R = fresnel(std::cos(theta), 1, n);
    const test::Loaded s = scene_from(std::string(slab) + beacon(p.o, p.d, 3.0));
    const Ray ray{glm::vec3(o), glm::vec3(glm::normalize(d))};
    EXPECT_NEAR(red(s, ray), 1000.0 * (1 - R) * (1 - R), 1e-3);
    EXPECT_NEAR(p.weight, (1 - R) * (1 - R), 1e-12);  // the same R at both faces
    // A light on the undeviated line is not seen.
    const test::Loaded miss = scene_from(std::string(slab) + beacon(o, glm::normalize(d), 6.0));
    EXPECT_EQ(red(miss, ray), 0.0f);
}

// Into a sphere and out: the deviation 2 (theta_i - theta_t) of Snell's angles.
TEST(Glass, ASphereBendsARayBySnellsAngles) {
    const double n = 1.5, b = 0.6;
    const glm::dvec3 o(b, 0, -5), d(0, 0, 1);
    const Path p = follow(o, d, {{true, {0, 0, 0}, 1, {}, 1, n}, {true, {0, 0, 0}, 1, {}, n, 1}});
    const double ti = std::asin(b), tt = std::asin(b / n);
    EXPECT_NEAR(std::acos(glm::dot(p.d, d)), 2 * (ti - tt), 1e-12);
    const test::Loaded s = scene_from(R"(
[render]
max_depth = 8
[materials]
glass = { type = "dielectric", ior = 1.5 }
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "glass"
)" + beacon(p.o, p.d, 4.0));
    EXPECT_NEAR(red(s, {glm::vec3(o), glm::vec3(d)}), 1000.0 * p.weight, 2e-3);
}

// A hollow sphere: glass of radius 1 holding a sphere of air (ior 1) of
// radius 0.9; the stack gives 1.5 -> 1 at the inner face and 1 -> 1.5 out of it.
TEST(Glass, AHollowSphereIsGlassAroundAir) {
    const double n = 1.5;
    const glm::dvec3 o(0.5, 0.1, -5), d(0, 0, 1);
    const Path p = follow(o, d,
                          {{true, {0, 0, 0}, 1, {}, 1, n},
                           {true, {0, 0, 0}, 0.9, {}, n, 1},
                           {true, {0, 0, 0}, 0.9, {}, 1, n},
                           {true, {0, 0, 0}, 1, {}, n, 1}});
    const std::string base = R"(
[render]
max_depth = 8
[materials]
glass = { type = "dielectric", ior = 1.5 }
air = { type = "dielectric", ior = 1.0 }
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "glass"
[[sphere]]
center = [0, 0, 0]
radius = 0.9
material = "air"
)";
    const test::Loaded s = scene_from(base + beacon(p.o, p.d, 4.0));
    EXPECT_NEAR(red(s, {glm::vec3(o), glm::vec3(d)}), 1000.0 * p.weight, 2e-3);
    // The solid sphere bends the same ray elsewhere: the air sphere matters.
    const Path solid = follow(o, d, {{true, {0, 0, 0}, 1, {}, 1, n}, {true, {0, 0, 0}, 1, {}, n, 1}});
    EXPECT_GT(glm::length(solid.o + 4.0 * solid.d - (p.o + 4.0 * p.d)), 0.05);
}

// Glass (1.5, priority 1) touching water (1.33): the water overlaps the glass
// by 0.01 (Schmidt and Budge: the higher priority owns the overlap), so the
// shared face refracts 1.5 -> 1.33, not 1.5 -> 1 and 1 -> 1.33.
TEST(Glass, TouchingGlassAndWaterRefractAtTheirRatio) {
    const glm::dvec3 o(0, 0, -2), d(std::sin(0.7), 0, std::cos(0.7));
    const Path p = follow(o, d,
                          {{false, {0, 0, 0}, 0, {0, 0, 1}, 1, 1.5},
                           {false, {0, 0, 1}, 0, {0, 0, 1}, 1.5, 1.33},
                           {false, {0, 0, 2}, 0, {0, 0, 1}, 1.33, 1}});
    const std::string base = R"(
[render]
max_depth = 8
[materials]
glass = { type = "dielectric", ior = 1.5, priority = 1 }
water = { type = "dielectric", ior = 1.33 }
[[plane]]
point = [0, 0, 0]
normal = [0, 0, -1]
material = "glass"
[[plane]]
point = [0, 0, 1]
normal = [0, 0, 1]
material = "glass"
[[plane]]
point = [0, 0, 0.99]
normal = [0, 0, -1]
material = "water"
[[plane]]
point = [0, 0, 2]
normal = [0, 0, 1]
material = "water"
)";
    const test::Loaded s = scene_from(base + beacon(p.o, p.d, 3.0));
    EXPECT_NEAR(red(s, {glm::vec3(o), glm::vec3(glm::normalize(d))}), 1000.0 * p.weight, 2e-3);
}

// Beyond the critical angle all the light reflects inside: a ray in a glass
// slab (camera inside the glass) at 60 degrees to the normal (critical:
// 41.8) comes back from the face with weight 1.
TEST(Glass, TotalInternalReflectionReflectsEverything) {
    const double th = 60.0 * std::numbers::pi / 180.0;
    const glm::dvec3 o(0, 0, 0.5), d(std::sin(th), 0, std::cos(th));
    const glm::dvec3 hit = o + (0.5 / std::cos(th)) * d, back(d.x, 0, -d.z);
    // Leaves through the front face z = 0 at 60 degrees too: TIR there as
    // well, so put the light inside the slab, on the first reflected leg.
    const test::Loaded s = scene_from(std::string(slab) + beacon(hit, back, 0.2));
    EXPECT_NEAR(red(s, {glm::vec3(o), glm::vec3(d)}), 1000.0f, 1e-3);
}

// A camera inside a glass sphere sees out (the stack starts empty: leaving
// the sphere says the path began inside it).
TEST(Glass, ACameraInsideAGlassSphereSeesOut) {
    const test::Loaded s = scene_from(R"(
[render]
width = 8
height = 8
spp = 1
max_depth = 12
background = [1, 1, 1]
[camera]
position = [0, 0, 0]
look_at = [0, 0, 1]
[materials]
glass = { type = "dielectric", ior = 1.5 }
[[sphere]]
center = [0, 0, 0]
radius = 2
material = "glass"
)");
    const RenderResult r = render(s, s.render);
    for (const glm::vec3& p : r.image.pixels) EXPECT_GT(p.x, 0.9f);
    // Off centre the ray leaves bent away from the normal, 1.5 -> 1 (an
    // empty stack taken for air inside would not bend it).
    const glm::dvec3 o(0.3, 0, 0), d(0, 0, 1);
    const Path p = follow(o, d, {{true, {0, 0, 0}, 2, {}, 1.5, 1}});
    EXPECT_GT(std::acos(glm::dot(p.d, d)), 0.07);
    const test::Loaded b = scene_from(R"(
[materials]
glass = { type = "dielectric", ior = 1.5 }
[[sphere]]
center = [0, 0, 0]
radius = 2
material = "glass"
)" + beacon(p.o, p.d, 3.0));
    EXPECT_NEAR(red(b, {glm::vec3(o), glm::vec3(d)}), 1000.0 * p.weight, 2e-3);
}

// Energy: under a uniform sky of radiance 1 and no lights, a clear glass
// sphere renders 1 everywhere, less the paths the depth limit cuts; no
// pixel above 1. The shortfall falls with the depth (printed: the table of
// the closing note).
TEST(Glass, AGlassSphereUnderAUniformSkyRendersOneUpToTheDepthCut) {
    std::string base = R"(
[render]
width = 48
height = 48
spp = 4
min_weight = 0
background = [1, 1, 1]
[camera]
position = [0, 0, -4]
look_at = [0, 0, 0]
fov = 32
[materials]
glass = { type = "dielectric", ior = 1.5 }
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "glass"
)";
    double previous = 1.0;
    for (int depth : {1, 2, 3, 4, 6, 8, 12, 16}) {
        test::Loaded s = scene_from(base);
        SceneSettings rs = s.render;  // what this test renders: the scene keeps its own
        rs.max_depth = depth;
        const RenderResult r = render(s, rs);
        double shortfall = 0.0, worst = 0.0;
        for (const glm::vec3& p : r.image.pixels) {
            EXPECT_LE(p.x, 1.0f + 1e-5f);
            shortfall += (1.0 - p.x) / double(r.image.pixels.size());
            worst = std::max(worst, 1.0 - double(p.x));
        }
        std::printf("depth %2d: mean shortfall %.3g, worst pixel %.3g\n", depth, shortfall, worst);
        EXPECT_LE(shortfall, previous);
        previous = shortfall;
    }
    EXPECT_LT(previous, 1e-3);  // at depth 16
}

// Beer-Lambert through a slab of thickness 1 and absorption sigma: a = exp(-sigma d),
// d = 1 / cos(theta_t). One pass: (1 - R)^2 a; with the internal reflections: the series
// (1 - R)^2 a / (1 - R^2 a^2). A large light behind the slab, nothing else.
TEST(Glass, BeerLambertThroughASlab) {
    const double theta = 0.5, n = 1.5, sigma = 0.7;
    const double theta_t = std::asin(std::sin(theta) / n), a = std::exp(-sigma / std::cos(theta_t));
    const double R = fresnel(std::cos(theta), 1, n);
    const std::string base = R"(
[render]
min_weight = 0
[materials]
glass = { type = "dielectric", ior = 1.5, absorption = [0.7, 0.7, 0.7] }
[[plane]]
point = [0, 0, 0]
normal = [0, 0, -1]
material = "glass"
[[plane]]
point = [0, 0, 1]
normal = [0, 0, 1]
material = "glass"
[[light]]
type = "rect"
corner = [-500, -500, 3]
edge1 = [0, 1000, 0]
edge2 = [1000, 0, 0]
radiance = 1
)";
    const Ray ray{{0, 0, -1}, glm::vec3(std::sin(theta), 0, std::cos(theta))};
    const test::Loaded one = scene_from(base);
    SceneSettings shallow = one.render, deep = one.render;
    shallow.max_depth = 2;
    deep.max_depth = 64;
    EXPECT_NEAR(red(one, shallow, ray), (1 - R) * (1 - R) * a, 2e-5 * a);  // float rounding
    EXPECT_NEAR(red(one, deep, ray), (1 - R) * (1 - R) * a / (1 - R * R * a * a), 2e-5 * a);
    // The internal reflections add what the series says beyond one pass.
    EXPECT_NEAR(red(one, deep, ray) - red(one, shallow, ray),
                (1 - R) * (1 - R) * a * (R * R * a * a) / (1 - R * R * a * a), 2e-6);
}

// Two facing glass slabs at depth 64: the full split tree would have 2^65
// rays; with the default min_weight (1/65536) a camera ray costs a bounded
// number of rays (counted, not timed: 61 for this ray; without pruning the
// rays that stay between the slabs double at each of the 64 levels).
TEST(Glass, PruningBoundsTheSplitTree) {
    const test::Loaded s = scene_from(R"(
[render]
max_depth = 64
background = [1, 1, 1]
[materials]
glass = { type = "dielectric", ior = 1.5 }
[[plane]]
point = [0, 0, 0]
normal = [0, 0, -1]
material = "glass"
[[plane]]
point = [0, 0, 0.5]
normal = [0, 0, 1]
material = "glass"
[[plane]]
point = [0, 0, 2]
normal = [0, 0, -1]
material = "glass"
[[plane]]
point = [0, 0, 2.5]
normal = [0, 0, 1]
material = "glass"
)");
    RayStats st;
    const float L = red(s, {{0, 0, 1}, glm::normalize(glm::vec3(0.3f, 0.1f, 1))}, &st);
    EXPECT_GT(L, 0.99f);
    EXPECT_LE(L, 1.0f);
    if (RT_STATS) {
        std::printf("facing slabs, depth 64: %llu rays\n", (unsigned long long)(st.reflection + st.refraction));
        EXPECT_LT(st.reflection + st.refraction, 20000u);
        EXPECT_GT(st.reflection + st.refraction, 20u);
    }
}

// The default pruning changes the default scene (reduced in size) by at most
// one 8-bit step, in at most 0.01 % of its channel values. No nonzero
// threshold can promise "no value at all": any change, however small, tips a
// value that sits on a rounding boundary (measured: 1 value of 97,200 by one
// step at 1/65536; at 1/1024, 66 values by up to 2 steps, since a branch of
// weight 1/1024 that sees the radiance-5 area light adds 0.005, several steps
// where the gamma encoding spreads dark values).
TEST(Glass, PruningChangesTheDefaultSceneByAtMostOneStep) {
    test::Loaded s = load_scene(test::source_path("scenes/default.toml"));
    SceneSettings rs = s.render;  // what this test renders: the scene keeps its own
    rs.width /= 4;
    rs.height /= 4;
    rs.spp = 4;
    s.prepare(rs);
    RenderSettings exact = rs;
    exact.min_weight = 0.0f;
    const Image a = render(s, rs).image, b = render(s, exact).image;
    const ToneMap tm{rs.white, rs.gamma};
    int differ = 0, worst = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const int d = std::abs(int(encode_channel(a.pixels[i][c], tm)) - int(encode_channel(b.pixels[i][c], tm)));
            differ += d != 0;
            worst = std::max(worst, d);
        }
    EXPECT_LE(worst, 1);
    EXPECT_LE(differ, int(a.pixels.size() * 3 / 10000));
    std::printf("pruning at 1/65536: %d of %zu channel values differ, by at most %d\n", differ, a.pixels.size() * 3,
                worst);
}

// Shadows through glass: opaque by default (the shadow of a glass sphere
// on a floor holds black pixels); transmissive, no pixel of it is black.
TEST(Glass, TransmissiveShadowsHaveNoBlackPixel) {
    const std::string base = R"(
[render]
width = 64
height = 64
spp = 1
[camera]
position = [0, 6, 0.001]
look_at = [0, 0, 0]
fov = 30
[materials]
glass = { type = "dielectric", ior = 1.5 }
floor = { type = "diffuse", albedo = [0.8, 0.8, 0.8] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
[[sphere]]
center = [0, 2, 0]
radius = 0.5
material = "glass"
[[light]]
position = [0, 10, 0]
intensity = 100
)";
    // The floor points in the shadow: seen past the sphere's rim from the camera,
    // or the ones the camera sees through the glass; test the floor directly.
    for (bool transmissive : {false, true}) {
        test::Loaded s = scene_from(base);
        SceneSettings rs = s.render;  // what this test renders: the scene keeps its own
        rs.transmissive_shadows = transmissive;
        int black = 0, in_shadow = 0;
        for (int i = 0; i < 21; ++i)
            for (int j = 0; j < 21; ++j) {
                SurfacePoint sp;
                sp.p = {(i - 10) * 0.06f, 0.0f, (j - 10) * 0.06f};  // the shadow disc has radius ~0.62
                sp.n = {0, 1, 0};
                sp.ns = sp.n;
                if (glm::length(glm::vec2(sp.p.x, sp.p.z)) > 0.55f) continue;
                ++in_shadow;
                RayStats st;
                black += direct_light(s, rs, sp, PathKey{}, Media{}, st) == glm::vec3(0.0f);
            }
        ASSERT_GT(in_shadow, 200);
        if (transmissive) {
            EXPECT_EQ(black, 0);
        } else {
            EXPECT_EQ(black, in_shadow);
        }
    }
    // Through the centre: two faces at normal incidence, 0.96^2 of the light.
    test::Loaded s = scene_from(base);
    SceneSettings rs = s.render;
    rs.transmissive_shadows = true;
    SurfacePoint sp;
    sp.n = {0, 1, 0};
    sp.ns = sp.n;
    RayStats st;
    const float lit = direct_light(s, rs, sp, PathKey{}, Media{}, st).x;
    EXPECT_NEAR(lit, 0.96f * 0.96f * 100.0f / (std::numbers::pi_v<float> * 100.0f), 1e-5f);
}

// Snell's law near the critical angle, where 1 - sin^2 cancels: rays within
// 1e-5 degrees of it, on both sides, against the law in long double on the
// same float inputs. Ours (in double) decides total internal reflection right
// for every ray and bends none by more than 1e-6 radians; Ray Tracing in One
// Weekend's refract() in float gets both wrong (bench/stability.sh charts it).
TEST(Glass, RefractionNearTheCriticalAngleFollowsSnell) {
    auto naive = [](const glm::vec3& uv, const glm::vec3& n, float eta, glm::vec3& out) {
        const float cos_theta = std::fmin(glm::dot(-uv, n), 1.0f);
        const float sin_theta = std::sqrt(1.0f - cos_theta * cos_theta);
        if (eta * sin_theta > 1.0f) return false;
        const glm::vec3 perp = eta * (uv + cos_theta * n);
        out = perp - std::sqrt(std::fabs(1.0f - glm::dot(perp, perp))) * n;
        return true;
    };
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1, 1);
    const float eta = 1.5f;  // glass to air
    const long double critical = std::asin(1.0L / 1.5L), deg = 3.14159265358979323846L / 180.0L;
    int wrong[2] = {0, 0}, refracted = 0;
    double worst[2] = {0, 0};
    for (int i = 0; i < 20000; ++i) {
        const long double th = critical + 1e-5L * deg * (long double)u(rng);
        const glm::vec3 n = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f));
        const glm::vec3 t =
            glm::normalize(glm::cross(n, glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f))));
        const glm::vec3 d = glm::normalize(float(std::sin(th)) * t - float(std::cos(th)) * n);
        const long double dl = std::sqrt((long double)d.x * d.x + (long double)d.y * d.y + (long double)d.z * d.z);
        const long double nl = std::sqrt((long double)n.x * n.x + (long double)n.y * n.y + (long double)n.z * n.z);
        const long double ci = -((long double)d.x * n.x + (long double)d.y * n.y + (long double)d.z * n.z) / (dl * nl);
        const long double s2 = 1.5L * 1.5L * (1.0L - ci * ci);
        const bool tir = s2 >= 1.0L;
        long double e[3] = {0, 0, 0};
        if (!tir) {
            const long double k = 1.5L * ci - std::sqrt(1.0L - s2);
            for (int a = 0; a < 3; ++a) e[a] = 1.5L * d[a] / dl + k * n[a] / nl;
            ++refracted;
        }
        for (int m = 0; m < 2; ++m) {
            glm::vec3 out;
            const bool ok = m == 0 ? refract(d, n, eta, out) : naive(d, n, eta, out);
            if (ok == tir) {
                ++wrong[m];
                continue;
            }
            if (!ok) continue;
            const long double ol =
                std::sqrt((long double)out.x * out.x + (long double)out.y * out.y + (long double)out.z * out.z);
            const long double c =
                ((long double)out.x * e[0] + (long double)out.y * e[1] + (long double)out.z * e[2]) / ol;
            worst[m] = std::max(worst[m], double(std::acos(std::fmin(1.0L, c))));
        }
    }
    std::printf(
        "within 1e-5 degrees of the critical angle (%d of 20000 refract): wrong TIR decisions ours %d, naive %d; "
        "worst angle ours %.3g rad, naive %.3g rad\n",
        refracted, wrong[0], wrong[1], worst[0], worst[1]);
    ASSERT_GT(refracted, 5000);  // both sides of the angle are sampled
    EXPECT_EQ(wrong[0], 0);
    EXPECT_LT(worst[0], 1e-6);
    EXPECT_GT(wrong[1], 100);
    EXPECT_GT(worst[1], 1e-4);
}
