// Textures (scene/texture.h, io/texture_file.h): sRGB decoding against the
// formula, image texels read back at their centres, the checker's cells
// where its formula puts them on every shape's (u, v) (sphere, plane, mesh
// with and without vt), and both integrators shading by the texture.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "base/error.h"
#include "helpers.h"
#include "io/texture_file.h"

namespace fs = std::filesystem;
using namespace rt;

namespace {

fs::path texture_dir() { return test::fresh_dir("rt_texture_"); }

// A binary PPM (P6) of w x h pixels, which stb_image reads: known bytes.
void write_ppm(const fs::path& p, int w, int h, const std::vector<unsigned char>& rgb) {
    std::ofstream f(p, std::ios::binary);
    f << "P6\n" << w << ' ' << h << "\n255\n";
    f.write(reinterpret_cast<const char*>(rgb.data()), std::streamsize(rgb.size()));
}

double srgb_formula(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

// The radiance of the camera ray that hits p on scene s, by the integrator rs names.
glm::vec3 seen(const test::Loaded& s, RenderSettings rs, IntegratorKind kind, const glm::vec3& from,
               const glm::vec3& p) {
    rs.integrator = kind;
    const Ray ray{from, glm::normalize(p - from)};
    const PathKey key{5, 0};
    glm::vec3 out;
    RayStats st;
    make_integrator(s, rs)->radiance(&ray, &key, 1, &out, st);
    return out;
}

// The (u, v) of the first hit of a ray toward p.
glm::vec2 uv_at(const test::Loaded& s, const glm::vec3& from, const glm::vec3& p) {
    const Ray ray{from, glm::normalize(p - from)};
    Hit hit;
    RayStats st;
    EXPECT_TRUE(s.intersect(ray, hit, st));
    const SurfacePoint sp = s.surface(ray, hit);
    return s.objects()[hit.object]->uv(hit, sp);
}

}  // namespace

TEST(Texture, SrgbDecodesByTheFormula) {
    for (int i = 0; i < 256; ++i)
        EXPECT_NEAR(srgb_to_linear(float(i) / 255.0f), srgb_formula(i / 255.0), 2e-7 + 1e-6 * srgb_formula(i / 255.0))
            << i;
    const fs::path d = texture_dir();
    std::vector<unsigned char> bytes(256 * 3);
    for (int i = 0; i < 256; ++i) bytes[3 * i] = bytes[3 * i + 1] = bytes[3 * i + 2] = (unsigned char)i;
    write_ppm(d / "ramp.ppm", 256, 1, bytes);
    const auto image = load_texture_image((d / "ramp.ppm").string(), {"t.toml", 1, 1});
    ASSERT_EQ(image->width, 256);
    for (int i = 0; i < 256; ++i) EXPECT_EQ(image->at(i, 0).x, srgb_to_linear(float(i) / 255.0f)) << i;
}

// At each texel's centre the bilinear lookup is that texel alone: exactly,
// for sizes whose centres are exact in float (powers of two), and to float
// rounding otherwise. Between two centres it is their mean.
TEST(Texture, ImageTexelCentresSampleBack) {
    const fs::path d = texture_dir();
    std::mt19937 rng(2);
    for (const auto& [w, h] : {std::pair{4, 8}, std::pair{5, 3}}) {
        std::vector<unsigned char> bytes(std::size_t(w * h * 3));
        for (unsigned char& b : bytes) b = (unsigned char)(rng() & 255);
        write_ppm(d / "t.ppm", w, h, bytes);
        Texture t;
        t.kind = Texture::Kind::Image;
        t.image = load_texture_image((d / "t.ppm").string(), {"t.toml", 1, 1});
        const bool exact = (w & (w - 1)) == 0 && (h & (h - 1)) == 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const glm::vec2 uv((float(x) + 0.5f) / float(w), (float(y) + 0.5f) / float(h));
                const glm::vec3 got = t.eval(uv), want = t.image->at(x, y);
                for (int c = 0; c < 3; ++c) {
                    if (exact)
                        EXPECT_EQ(got[c], want[c]) << x << " " << y;
                    else
                        EXPECT_NEAR(got[c], want[c], 1e-6f) << x << " " << y;
                }
                // Repeats: u + 1 and v - 2 are the same place.
                const glm::vec3 again = t.eval(uv + glm::vec2(1.0f, -2.0f));
                for (int c = 0; c < 3; ++c) EXPECT_NEAR(again[c], want[c], 1e-6f);
            }
        const glm::vec3 mid = t.eval({1.0f / float(w), 0.5f / float(h)});  // between texels 0 and 1 of row 0
        const glm::vec3 mean = 0.5f * (t.image->at(0, 0) + t.image->at(1, 0));
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(mid[c], mean[c], 1e-6f);
    }
    EXPECT_THROW(load_texture_image((d / "missing.png").string(), {"t.toml", 3, 1}), InputError);
    std::ofstream(d / "junk.png") << "not an image";
    try {
        load_texture_image((d / "junk.png").string(), {"t.toml", 3, 9});
        ADD_FAILURE();
    } catch (const InputError& e) {
        EXPECT_EQ(e.loc().line, 3);
        EXPECT_NE(std::string(e.what()).find("junk.png: not an image stb_image reads"), std::string::npos) << e.what();
    }
}

// A checker of scale 4 on a sphere, a plane and two meshes: the (u, v) each
// shape reports at a point matches its formula there, and the cell colour the
// path tracer sees (under a uniform sky, one bounce: the albedo itself) is
// the one floor(4 u) + floor(4 v) names.
TEST(Texture, CheckerCellsLandWhereTheFormulaSays) {
    const fs::path d = texture_dir();
    // A unit quad in z = 0 from two triangles, with vt running 0..1 over it
    // (OBJ's v up; ours down), and the same without vt.
    std::ofstream(d / "quad.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                     "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";
    std::ofstream(d / "bare.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n";
    const std::string head = R"(
[render]
background = [1, 1, 1]
max_bounces = 0
[materials]
check = { type = "diffuse", albedo = { texture = "checker", scale = 4, a = [0.9, 0.5, 0.1], b = [0.1, 0.3, 0.7] } }
)";
    // One shape per scene, so that every bounce ray sees the sky.
    const char* shapes[4] = {
        "[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"check\"\n",
        "[[plane]]\npoint = [0, -5, 0]\nnormal = [0, 1, 0]\nmaterial = \"check\"\n",
        "[[mesh]]\nfile = \"quad.obj\"\ntranslate = [10, 0, 0]\nmaterial = \"check\"\n",
        "[[mesh]]\nfile = \"bare.obj\"\ntranslate = [20, 0, 0]\nmaterial = \"check\"\n",
    };
    struct Case {
        int shape;
        glm::vec3 from, p;
        glm::vec2 uv;
    };
    std::vector<Case> cases;
    constexpr double pi = std::numbers::pi;
    for (double theta : {0.3, 1.0, 1.7, 2.6})  // the sphere: u = phi / 2 pi, v = theta / pi
        for (double phi : {0.2, 1.4, 3.0, 4.0, 5.9}) {
            const glm::vec3 n(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                              float(std::sin(theta) * std::sin(phi)));
            cases.push_back({0, 3.0f * n, n, {float(phi / (2 * pi)), float(theta / pi)}});
        }
    for (float a : {0.1f, 0.37f, 1.3f, -2.2f})  // the plane y = -5: u along +x, v along -z
        for (float b : {0.05f, 0.6f, -0.8f})
            cases.push_back({1, {a + 40.0f, 5.0f, -b}, {a + 40.0f, -5.0f, -b}, {a + 40.0f, b}});
    for (float x : {0.1f, 0.3f, 0.6f, 0.9f})  // the quad: u = x, v = 1 - y
        for (float y : {0.2f, 0.45f, 0.8f})
            cases.push_back({2, {10.0f + x, y, -3.0f}, {10.0f + x, y, 0.0f}, {x, 1.0f - y}});
    for (const glm::vec2 b : {glm::vec2(0.2f, 0.1f), glm::vec2(0.6f, 0.3f)})  // no vt: the barycentrics
        cases.push_back({3, {20.0f + b.x + b.y, b.y, -3.0f}, {20.0f + b.x + b.y, b.y, 0.0f}, {b.x, b.y}});
    std::vector<test::Loaded> scenes;
    for (const char* shape : shapes) {
        std::ofstream(d / "t.toml") << head << shape;
        scenes.push_back(load_scene((d / "t.toml").string()));
        scenes.back().prepare(scenes.back().render);
    }
    const Texture& tex = scenes[0].textures.at(0);
    auto cell = [&](glm::vec2 uv) {
        return std::fmod(std::floor(4.0 * uv.x) + std::floor(4.0 * uv.y), 2.0) == 0.0 ? tex.a : tex.b;
    };
    for (const Case& c : cases) {
        const test::Loaded& s = scenes[std::size_t(c.shape)];
        const glm::vec2 got = uv_at(s, c.from, c.p);
        EXPECT_NEAR(got.x, c.uv.x, 1e-4f) << c.p.x << " " << c.p.y << " " << c.p.z;
        EXPECT_NEAR(got.y, c.uv.y, 1e-4f) << c.p.x << " " << c.p.y << " " << c.p.z;
        // Away from a cell's edge, the path tracer sees the cell's albedo exactly.
        const glm::vec2 f = 4.0f * c.uv - glm::floor(4.0f * c.uv);
        if (std::min(std::min(f.x, 1 - f.x), std::min(f.y, 1 - f.y)) < 1e-3f) continue;
        const glm::vec3 L = seen(s, s.render, IntegratorKind::Path, c.from, c.p), want = cell(c.uv);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(L[k], want[k], 1e-6f) << c.p.x << " " << c.p.y << " " << c.p.z;
    }
}

// Whitted shades by the texture too: a checker floor under a point light,
// two points in cells of either colour, their radiance albedo / pi x I cos / d^2.
TEST(Texture, WhittedShadesByTheTexture) {
    const test::Loaded s = test::scene_from(R"(
[materials]
check = { type = "diffuse", albedo = { texture = "checker", scale = 1, a = [0.8, 0.8, 0.8], b = [0.2, 0.4, 0.6] } }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "check"
[[light]]
position = [0.5, 3, -0.5]
intensity = 10
)");
    for (const auto& [p, albedo] : {std::pair{glm::vec3(0.5f, 0, -0.5f), glm::vec3(0.8f)},  // u 0.5, v 0.5
                                    std::pair{glm::vec3(1.5f, 0, -0.5f), glm::vec3(0.2f, 0.4f, 0.6f)}}) {  // u 1.5
        const glm::vec3 to = glm::vec3(0.5f, 3, -0.5f) - p;
        const float d2 = glm::dot(to, to), cos = to.y / std::sqrt(d2);
        const glm::vec3 L = seen(s, s.render, IntegratorKind::Whitted, p + glm::vec3(0, 2, -2), p);
        for (int k = 0; k < 3; ++k)
            EXPECT_NEAR(L[k], albedo[k] / std::numbers::pi_v<float> * 10.0f * cos / d2, 1e-5f) << p.x;
    }
}

TEST(Texture, LoaderRefusesWhatItCannotUse) {
    auto error_of = [](const std::string& text) {
        try {
            parse_scene(text, "bad.toml");
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(error_of("[materials]\nm = { type = \"diffuse\", albedo = { texture = \"wood\" } }\n")
                  .find("'texture' must be \"checker\" or \"image\""),
              std::string::npos);
    EXPECT_NE(error_of("[materials]\nm = { type = \"diffuse\", albedo = { texture = \"checker\", scale = 0 } }\n")
                  .find("must be > 0"),
              std::string::npos);
    EXPECT_NE(
        error_of("[materials]\nm = { type = \"diffuse\", albedo = { texture = \"checker\", c = 1 } }\n").find("'c'"),
        std::string::npos);
    EXPECT_NE(
        error_of("[materials]\nm = { type = \"diffuse\", albedo = { texture = \"image\", file = \"none.png\" } }\n")
            .find("bad.toml:2:"),
        std::string::npos);
    // A point light has no surface, so no (u, v); an area light's colour takes a texture.
    EXPECT_NE(error_of("[[light]]\nposition = [0, 1, 0]\ncolor = { texture = \"checker\" }\n")
                  .find("a point light has no surface for a texture"),
              std::string::npos);
    EXPECT_EQ(error_of("[[light]]\ntype = \"sphere\"\ncenter = [0, 1, 0]\nradius = 1\n"
                       "color = { texture = \"checker\", a = [1, 1, 1], b = [0, 0, 0] }\n"),
              "no error");
}
