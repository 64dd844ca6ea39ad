// Scene-file errors: one test per class, each asserting the file, line and
// column and what the message says is wrong and allowed.
#include <gtest/gtest.h>

#include "base/error.h"
#include "geometry/plane.h"
#include "geometry/sphere_set.h"
#include "helpers.h"

using namespace rt;

namespace {

// Parses text expecting an InputError; returns it.
InputError error_of(const std::string& text) {
    try {
        parse_scene(text, "bad.toml");
    } catch (const InputError& e) {
        return e;
    }
    ADD_FAILURE() << "no error for:\n" << text;
    return InputError({}, "");
}

const std::string materials = "[materials]\nm = { type = \"diffuse\", albedo = [0.5, 0.5, 0.5] }\n";

void expect_at(const InputError& e, int line, int column, const std::string& words) {
    EXPECT_EQ(e.loc().file, "bad.toml");
    EXPECT_EQ(e.loc().line, line) << e.what();
    if (column) {
        EXPECT_EQ(e.loc().column, column) << e.what();
    }
    EXPECT_NE(std::string(e.what()).find("bad.toml:" + std::to_string(line) + ":"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find(words), std::string::npos) << e.what();
}

}  // namespace

TEST(LoaderErrors, SyntaxError) {
    expect_at(error_of("[camera]\nfov = 60\n[render\nwidth = 3\n"), 3, 0, "syntax error");
}

TEST(LoaderErrors, UnknownKeyIsNotIgnored) {
    const InputError e = error_of(materials + "[[sphere]]\ncenter = [0, 0, 0]\nraduis = 1\nmaterial = \"m\"\n");
    expect_at(e, 5, 1, "unknown key 'raduis' in [[sphere]]");
    EXPECT_NE(e.message().find("allowed: center, radius, material"), std::string::npos);
    expect_at(error_of("[camera]\nfield_of_view = 30\n"), 2, 1, "unknown key 'field_of_view'");
    expect_at(error_of("[cameras]\n"), 1, 2, "unknown key 'cameras' in the scene file");
}

// Issue 22, item 16: the allowed keys were listed but none suggested. The
// nearest one is (within three edits), or the one a newcomer's word means.
TEST(LoaderErrors, AMistypedKeyOrMaterialSuggestsTheNearest) {
    expect_at(error_of(materials + "[[sphere]]\ncenter = [0, 0, 0]\nraduis = 1\nmaterial = \"m\"\n"), 5, 1,
              "unknown key 'raduis' in [[sphere]] (did you mean 'radius'?); allowed: center, radius, material");
    expect_at(error_of("[[lights]]\nposition = [0, 0, 0]\n"), 1, 3,
              "unknown key 'lights' in the scene file (did you mean 'light'?)");
    expect_at(error_of("[materials]\nm = { type = \"diffuse\", colour = [1, 1, 1] }\n"), 2, 25,
              "unknown key 'colour' in material 'm' (did you mean 'albedo'?)");
    expect_at(error_of("[[light]]\nposition = [0, 0, 0]\ncolour = [1, 1, 1]\n"), 3, 1,
              "unknown key 'colour' in [[light]] (did you mean 'color'?)");
    // Nothing near: no suggestion.
    const InputError far = error_of("[camera]\nfield_of_view = 30\n");
    EXPECT_EQ(far.message().find("did you mean"), std::string::npos) << far.message();
    expect_at(error_of("[materials]\ngold = {}\n[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"glod\"\n"), 6,
              12, "unknown material 'glod' (did you mean 'gold'?); defined: gold");
    expect_at(error_of("[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"x\"\n"), 4, 12,
              "unknown material 'x': no materials are defined (add a [materials] table)");
}

TEST(LoaderErrors, WrongType) {
    expect_at(error_of(materials + "[[sphere]]\ncenter = [0, 0, 0]\nradius = \"big\"\nmaterial = \"m\"\n"), 5, 10,
              "'radius' in [[sphere]] must be a number, not a string");
    expect_at(error_of("[render]\nwidth = 10.5\n"), 2, 9, "must be an integer, not a float");
    expect_at(error_of("[camera]\nposition = [0, 0]\n"), 2, 12, "must be an array of 3 numbers");
}

TEST(LoaderErrors, NegativeOrZeroRadius) {
    expect_at(error_of(materials + "[[sphere]]\ncenter = [0, 0, 0]\nradius = -1\nmaterial = \"m\"\n"), 5, 10,
              "'radius' in [[sphere]] must be > 0, not -1");
    expect_at(error_of(materials + "[[sphere]]\ncenter = [0, 0, 0]\nradius = 0\nmaterial = \"m\"\n"), 5, 10,
              "must be > 0");
}

TEST(LoaderErrors, NaNAndInfinity) {
    expect_at(error_of(materials + "[[sphere]]\ncenter = [0, 0, 0]\nradius = nan\nmaterial = \"m\"\n"), 5, 10,
              "must be finite, not nan");
    expect_at(error_of(materials + "[[sphere]]\ncenter = [inf, 0, 0]\nradius = 1\nmaterial = \"m\"\n"), 4, 11,
              "'center' in [[sphere]] must be finite, not inf");
    expect_at(error_of("[[light]]\nposition = [0, 0, 0]\nintensity = -inf\n"), 3, 13, "must be finite");
}

TEST(LoaderErrors, ZeroLengthDirection) {
    expect_at(error_of(materials + "[[plane]]\npoint = [0, 0, 0]\nnormal = [0, 0, 0]\nmaterial = \"m\"\n"), 5, 10,
              "'normal' in [[plane]] must not be the zero vector");
    expect_at(error_of("[camera]\nposition = [1, 2, 3]\nlook_at = [1, 2, 3]\n"), 3, 11, "no viewing direction");
}

TEST(LoaderErrors, UpParallelToTheView) {
    expect_at(error_of("[camera]\nposition = [0, 0, -5]\nlook_at = [0, 0, 0]\nup = [0, 0, 2]\n"), 4, 6,
              "'up' in [camera] is parallel to the viewing direction");
    expect_at(error_of("[camera]\nposition = [0, 0, 0]\nlook_at = [0, 7, 0]\nup = [0, -1, 0]\n"), 4, 6, "parallel");
}

TEST(LoaderErrors, UnknownMaterial) {
    const InputError e = error_of(materials + "[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"gold\"\n");
    expect_at(e, 6, 12, "unknown material 'gold'; defined: m");
}

TEST(LoaderErrors, MissingRequiredKeyAndBadChoice) {
    expect_at(error_of(materials + "[[sphere]]\ncenter = [0, 0, 0]\nmaterial = \"m\"\n"), 3, 1,
              "[[sphere]] needs the key 'radius'");
    expect_at(error_of("[camera]\ntype = \"fisheye\"\n"), 2, 8, "must be one of \"perspective\", \"orthographic\"");
}

TEST(LoaderErrors, MissingFile) {
    try {
        load_scene("no/such/scene.toml");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.loc().file, "no/such/scene.toml");
        EXPECT_NE(std::string(e.what()).find("no/such/scene.toml: error: no such scene file"), std::string::npos)
            << e.what();
    }
}

TEST(Loader, ReadsTheOriginalScene) {
    test::Loaded s = load_scene(test::source_path("scenes/original.toml"));
    EXPECT_EQ(s.render.width, 1000);
    EXPECT_EQ(s.render.spp, 8);
    EXPECT_EQ(s.render.max_depth, 3);
    EXPECT_FLOAT_EQ(s.render.white, 2.0f);
    EXPECT_FLOAT_EQ(s.camera.fov, 90.0f);
    EXPECT_EQ(s.point_lights.size(), 3u);
    ASSERT_EQ(s.random_spheres.size(), 1u);
    EXPECT_EQ(s.random_spheres[0].seed, 757617000u);
    s.random_spheres[0].count = 10;
    s.prepare(s.render);
    EXPECT_EQ(s.objects().size(), 9u);  // the generator's spheres are one SphereSet
    EXPECT_EQ(s.generated_count(), 10u);
    EXPECT_EQ(s.aggregate().primitive_count(), 18u);
    const auto* set = dynamic_cast<const SphereSet*>(s.objects()[8].get());
    ASSERT_NE(set, nullptr);
    ASSERT_EQ(set->centers.size(), 10u);
    // Centres in [min, max) = [-500, 500) x [-500, 500) x [0, 1000), radius 15.
    const glm::vec3 lo(-500, -500, 0), hi(500, 500, 1000);
    for (std::size_t i = 0; i < 10; ++i) {
        const Aabb b{set->centers[i] - glm::vec3(set->radius), set->centers[i] + glm::vec3(set->radius)};
        for (int a = 0; a < 3; ++a) {
            EXPECT_NEAR(b.extent()[a], 30.0f, 1e-3f) << i << " axis " << a;
            EXPECT_GE(b.centroid()[a], lo[a]) << i << " axis " << a;
            EXPECT_LT(b.centroid()[a], hi[a]) << i << " axis " << a;
        }
    }
    // prepare() again regenerates, it does not append.
    s.prepare(s.render);
    EXPECT_EQ(s.objects().size(), 9u);
    EXPECT_EQ(s.aggregate().primitive_count(), 18u);
}

TEST(Loader, FocalDistanceIsTheOriginalsModel) {
    const test::Loaded s = parse_scene("[render]\nheight = 1000\n[camera]\nfocal_distance = 500\n", "x.toml");
    EXPECT_NEAR(s.camera.fov, 90.0f, 1e-4f);
    expect_at(error_of("[camera]\nfov = 60\nfocal_distance = 5\n"), 3, 18, "'fov' or 'focal_distance', not both");
}

TEST(Loader, RoughnessOfAConductor) {
    const test::Loaded s = parse_scene("[materials]\nm = { type = \"reflective\", roughness = 0.25 }\n", "x.toml");
    EXPECT_EQ(s.materials.back().roughness, 0.25f);
    expect_at(error_of("[materials]\nm = { type = \"reflective\", roughness = 1.5 }\n"), 2, 40, "must be in [0, 1]");
    expect_at(error_of("[materials]\nm = { type = \"diffuse\", roughness = 0.5 }\n"), 2, 0, "roughness");
}

TEST(Loader, ThinLensKeys) {
    const test::Loaded s =
        parse_scene("[camera]\nposition = [0, 0, -5]\naperture = 0.1\nfocus_distance = 3\n", "x.toml");
    EXPECT_EQ(s.camera.aperture, 0.1f);
    EXPECT_EQ(s.camera.focus_distance, 3.0f);
    expect_at(error_of("[camera]\ntype = \"orthographic\"\naperture = 0.5\n"), 3, 12, "has no lens");
    expect_at(error_of("[camera]\naperture = -1\n"), 2, 12, "must be >= 0");
    expect_at(error_of("[camera]\nfocus_distance = 0\n"), 2, 18, "must be > 0");
}

// The TOML parser recurses once per key part: a 50,000-part dotted key or a
// 100,000-part header overflowed its stack (SIGSEGV, no message). Now refused
// before parsing, with the place.
TEST(LoaderErrors, DeepKeysAndBracketsAreRefusedBeforeParsing) {
    std::string dotted = "a";
    for (int i = 0; i < 50000; ++i) dotted += ".a";
    expect_at(error_of("# deep\n" + dotted + " = 1\n"), 2, 17, "a dotted key or table header of more than 8 parts");
    std::string header = "[a";
    for (int i = 0; i < 100000; ++i) header += " . 'b'";
    expect_at(error_of(header + "]\n"), 1, 0, "more than 8 parts");
    std::string arrays = "x = " + std::string(100000, '[') + std::string(100000, ']') + "\n";
    expect_at(error_of(arrays), 1, 69, "brackets nested more than 64 deep");
    std::string inline_tables = "x = ";
    for (int i = 0; i < 70; ++i) inline_tables += "{ a = ";
    expect_at(error_of(inline_tables + "1" + std::string(70, '}') + "\n"), 1, 0, "nested more than 64 deep");
    // Dots inside strings and comments are not key parts, and values pass.
    const test::Loaded s = parse_scene(
        "# a.b.c.d.e.f.g.h.i.j\n[render]\nbackground = [0.5, 0.25, 1.0] # x.y.z.w.v.u.t.s.r\n"
        "[materials.'m.a.t.e.r.i.a.l.s.x']\nalbedo = [0.1, 0.2, 0.3]\n",
        "ok.toml");
    EXPECT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.background.y, 0.25f);
    // Eight parts pass the guard (and meet the ordinary unknown-key check).
    expect_at(error_of("render.a.b.c.d.e.f.g = 1\n"), 1, 0, "unknown key 'a' in [render]");
}

// Numbers that fit a double but not the float the renderer stores were
// accepted and rendered something else (radius 1e300 became infinite, 1e-50
// became 0, gamma 1e-300 became 0, a background of 1e300 wrote infinities).
// Now each is refused where it stands.
TEST(LoaderErrors, NumbersOutsideTheFloatRange) {
    const std::string sphere = materials + "[[sphere]]\ncenter = [0, 0, 0]\nmaterial = \"m\"\n";
    expect_at(error_of(sphere + "radius = 1e300\n"), 6, 10,
              "'radius' in [[sphere]] is too large for 32-bit floats (at most 3.4e38), not 1e+300");
    expect_at(error_of(sphere + "radius = 1e-50\n"), 6, 10,
              "'radius' in [[sphere]] is too small for 32-bit floats (it rounds to 0), not 1e-50");
    expect_at(error_of("[[light]]\nposition = [0, 1e300, 0]\n"), 2, 16,
              "'position' in [[light]] is too large for 32-bit floats");
    expect_at(error_of("[render]\ngamma = 1e-300\n"), 2, 9, "'gamma' in [render] is too small for 32-bit floats");
    expect_at(error_of("[render]\nbackground = [1e300, 0, 0]\n"), 2, 15, "'background' in [render] is too large");
    expect_at(error_of("[camera]\nposition = [3e38, 0, 0]\nlook_at = [-3e38, 0, 0]\n"), 3, 11,
              "'look_at' is too far from 'position' in [camera]: their distance overflows 32-bit floats");
    // The largest floats themselves are fine, and a denormal radius is not zero.
    const test::Loaded s = parse_scene(sphere + "radius = 1e-40\n[[light]]\nposition = [3.4e38, 0, 0]\n", "ok.toml");
    EXPECT_GT(s.point_lights[0].position.x, 3.39e38f);
}

// Directions are normalised without squaring overflow: a plane normal of
// [0, 1e20, 0] became NaN; a camera 1e20 from its target was refused as
// "'up' is parallel".
TEST(Loader, HugeAndTinyDirectionsNormalise) {
    for (const char* normal : {"[0, 1e20, 0]", "[0, 1e-30, 0]", "[0, 3e38, 0]"}) {
        const test::Loaded s = parse_scene(
            materials + "[[plane]]\npoint = [0, 0, 0]\nmaterial = \"m\"\nnormal = " + normal + "\n", "ok.toml");
        const auto* p = dynamic_cast<const Plane*>(s.objects()[0].get());
        ASSERT_NE(p, nullptr);
        EXPECT_EQ(p->normal, glm::vec3(0, 1, 0)) << normal;
    }
    const test::Loaded s =
        parse_scene("[camera]\nposition = [0, 0, -1e20]\nlook_at = [0, 0, 0]\nup = [0, 1e25, 0]\n", "ok.toml");
    const Camera cam(s.camera, 4, 4);
    EXPECT_EQ(cam.forward(), glm::vec3(0, 0, 1));
    EXPECT_EQ(cam.up(), glm::vec3(0, 1, 0));
}

// Generators sum to at most 100 million spheres: each alone was capped, but
// two of 100 million passed.
TEST(LoaderErrors, GeneratedSpheresAreCappedInAll) {
    const std::string gen =
        "[[random_spheres]]\ncount = 60000000\nmin = [0, 0, 0]\nmax = [1, 1, 1]\nradius = 1\nmaterial = \"m\"\n";
    expect_at(error_of(materials + gen + gen), 10, 9,
              "the [[random_spheres]] entries make more than 100000000 spheres in all");
}

TEST(Loader, ReadsAreaLightsGlassAndTheirRenderKeys) {
    const test::Loaded s = parse_scene(R"(
[render]
light_samples = 9
light_strategy = "area"
sampler = "sobol"
min_weight = 0.01
transmissive_shadows = true
[materials]
glass = { type = "dielectric", ior = 1.5, absorption = [0.1, 0.2, 0.3], priority = 2 }
water = { type = "dielectric", ior = 1.33 }
[[light]]
position = [0, 5, 0]
[[light]]
type = "rect"
corner = [0, 4, 0]
edge1 = [1, 0, 0]
edge2 = [0, 0, 2]
radiance = 3
color = [1, 0.5, 0.25]
two_sided = true
[[light]]
type = "sphere"
center = [1, 2, 3]
radius = 0.5
)",
                                       "t.toml");
    EXPECT_EQ(s.render.light_samples, 9);
    EXPECT_EQ(s.render.light_strategy, LightStrategy::Area);
    EXPECT_EQ(s.render.sampler, SamplerKind::Sobol);
    EXPECT_EQ(parse_scene("[render]\n", "t.toml").render.sampler, SamplerKind::Cmj);  // the default
    EXPECT_EQ(s.render.min_weight, 0.01f);
    EXPECT_TRUE(s.render.transmissive_shadows);
    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_EQ(s.materials[0].kind, MaterialKind::Dielectric);
    EXPECT_EQ(s.materials[0].ior, 1.5f);
    EXPECT_EQ(s.materials[0].absorption, glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_EQ(s.materials[0].priority, 2);
    EXPECT_EQ(s.materials[1].absorption, glm::vec3(0.0f));
    ASSERT_EQ(s.point_lights.size(), 1u);
    ASSERT_EQ(s.area_lights.size(), 2u);
    EXPECT_NE(s.area_lights[0].rect(), nullptr);
    EXPECT_EQ(s.area_lights[0].radiance, glm::vec3(3.0f, 1.5f, 0.75f));
    EXPECT_TRUE(s.area_lights[0].two_sided);
    EXPECT_NE(s.area_lights[1].sphere(), nullptr);
    EXPECT_EQ(s.area_lights[1].radiance, glm::vec3(1.0f));
    // Their surfaces are the scene's objects, marked with their light.
    ASSERT_EQ(s.objects().size(), 2u);
    EXPECT_EQ(s.objects()[s.area_lights[1].object]->light, 1u);
    EXPECT_EQ(s.area_lights[0].rect()->normal, glm::vec3(0, -1, 0));  // edge1 x edge2
}

TEST(LoaderErrors, AreaLightsAndGlassSayWhatIsWrong) {
    const std::string rect = "[[light]]\ntype = \"rect\"\ncorner = [0, 0, 0]\n";
    expect_at(error_of("[[light]]\ntype = \"spot\"\n"), 2, 8,
              "must be one of \"point\", \"rect\", \"sphere\", not \"spot\"");
    expect_at(error_of(rect + "edge1 = [1, 0, 0]\nedge2 = [1, 1, 0]\n"), 5, 9, "must be perpendicular");
    expect_at(error_of(rect + "edge1 = [1, 0, 0]\nedge2 = [2e-6, 1, 0]\n"), 5, 9, "must be perpendicular");
    EXPECT_NO_THROW(parse_scene(rect + "edge1 = [1, 0, 0]\nedge2 = [5e-7, 1, 0]\n", "t.toml"));  // within 1e-6 relative
    expect_at(error_of(rect + "edge1 = [0, 0, 0]\nedge2 = [0, 1, 0]\n"), 4, 9, "must not be the zero vector");
    expect_at(error_of(rect + "edge1 = [1, 0, 0]\n"), 1, 1, "needs the key 'edge2'");
    expect_at(error_of(rect + "edge1 = [1, 0, 0]\nedge2 = [0, 1, 0]\nradiance = -1\n"), 6, 12,
              "'radiance' in [[light]] must be >= 0");
    expect_at(error_of(rect + "edge1 = [1, 0, 0]\nedge2 = [0, 1, 0]\nradiance = nan\n"), 6, 12, "must be finite");
    expect_at(error_of(rect + "edge1 = [1, 0, 0]\nedge2 = [0, 1, 0]\ntwo_sided = 1\n"), 6, 13,
              "must be true or false, not an integer");
    expect_at(error_of(rect + "edge1 = [1, 0, 0]\nedge2 = [0, 1, 0]\nposition = [0, 0, 0]\n"), 6, 1,
              "unknown key 'position'");
    expect_at(error_of(rect + "edge1 = [1, 0, 0]\nedge2 = [0, 1, 0]\nradiance = 1e30\ncolor = [1e30, 1, 1]\n"), 6, 12,
              "overflows 32-bit floats");
    expect_at(error_of("[[light]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 0\n"), 4, 10, "must be > 0");
    expect_at(error_of("[[light]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\nintensity = 3\n"), 5, 1,
              "unknown key 'intensity'");
    expect_at(error_of("[materials]\ng = { type = \"dielectric\" }\n"), 2, 5, "needs the key 'ior'");
    expect_at(error_of("[materials]\ng = { type = \"dielectric\", ior = 0 }\n"), 2, 34,
              "'ior' in material 'g' must be > 0");
    expect_at(error_of("[materials]\ng = { type = \"dielectric\", ior = 1.5, absorption = [0, -1, 0] }\n"), 2, 52,
              "must have components in [0, 1e+30]");
    expect_at(error_of("[materials]\ng = { type = \"dielectric\", ior = 1.5, albedo = [1, 1, 1] }\n"), 2, 39,
              "unknown key 'albedo'");
    expect_at(error_of("[materials]\ng = { type = \"glass\" }\n"), 2, 14,
              "must be one of \"diffuse\", \"reflective\", \"dielectric\"");
    expect_at(error_of("[render]\nlight_samples = 0\n"), 2, 17, "must be in [1, 4096]");
    expect_at(error_of("[render]\nlight_strategy = \"cosine\"\n"), 2, 18, "must be one of \"area\", \"solid-angle\"");
    expect_at(error_of("[render]\nmin_weight = 2\n"), 2, 14, "must be in [0, 1], not 2");
    expect_at(error_of("[render]\nsampler = \"halton\"\n"), 2, 11,
              "must be one of \"random\", \"stratified\", \"cmj\", \"sobol\"");
    expect_at(error_of("[render]\nsampler = 3\n"), 2, 11, "must be");
    expect_at(error_of("[render]\ntransmissive_shadows = \"yes\"\n"), 2, 24, "must be true or false, not a string");
    expect_at(error_of("[render]\nintegrator = \"bdpt\"\n"), 2, 14,
              "must be one of \"whitted\", \"path\", not \"bdpt\"");
    expect_at(error_of("[render]\nmax_bounces = -1\n"), 2, 15, "must be in [0, 1024]");
    expect_at(error_of("[render]\nroulette_from = 2000\n"), 2, 17, "must be in [0, 1024]");
}
