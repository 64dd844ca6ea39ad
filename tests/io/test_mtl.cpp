// [[mesh]] materials = "mtl" (io/mtl.h, io/obj.h, the loader's from_mtl):
// each .mtl statement read or warned, bad values found on their line, each
// mapping rule giving its material, every triangle taking its usemtl's
// material (in a render too), and the loader's refusals. tinyobjloader's
// own .mtl reader reads "Kd abc" as 0 and an unknown usemtl as a warning
// and no material; these tests hold ours to refusing both, on their line.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "base/error.h"
#include "geometry/mesh.h"
#include "helpers.h"
#include "io/mtl.h"
#include "io/obj.h"

namespace fs = std::filesystem;
using namespace rt;

namespace {

using test::write_text;

fs::path mtl_dir() { return test::fresh_dir("rt_mtl_"); }

InputError mtl_error(const std::string& path) {
    std::vector<Warning> w;
    try {
        read_mtl(path, {"x.obj", 2, 8}, w);
    } catch (const InputError& e) {
        return e;
    }
    ADD_FAILURE() << path << " was read";
    return InputError({}, "");
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A row of n unit quads along x in z = 0, quad k from two triangles, with
// "usemtl <names[k]>" before it (none for an empty name); faces toward -z's camera.
std::string quads_obj(const std::vector<std::string>& names, const std::string& head = "mtllib m.mtl\n") {
    std::string s = head;
    for (std::size_t k = 0; k < names.size(); ++k) {
        const int x = int(k);
        s += "v " + std::to_string(x) + " 0 0\nv " + std::to_string(x + 1) + " 0 0\nv " + std::to_string(x + 1) +
             " 1 0\nv " + std::to_string(x) + " 1 0\n";
    }
    for (std::size_t k = 0; k < names.size(); ++k) {
        if (!names[k].empty()) s += "usemtl " + names[k] + "\n";
        const int b = 4 * int(k) + 1;
        s += "f " + std::to_string(b) + " " + std::to_string(b + 1) + " " + std::to_string(b + 2) + "\n";
        s += "f " + std::to_string(b) + " " + std::to_string(b + 2) + " " + std::to_string(b + 3) + "\n";
    }
    return s;
}

// The material of the surface a ray from -z meets at (x, y, 0).
const Material& material_at(const test::Loaded& s, float x, float y) {
    const Ray ray{{x, y, -3.0f}, {0.0f, 0.0f, 1.0f}};
    Hit hit;
    RayStats st;
    EXPECT_TRUE(s.intersect(ray, hit, st)) << x << " " << y;
    return s.materials.at(s.surface(ray, hit).material);
}

}  // namespace

// Every statement we read lands in its field; those we do not are warned
// once each with their count; Ka, illum and Tf pass silently.
TEST(Mtl, ReadsEachStatementAndWarnsOnceForTheRest) {
    const fs::path d = mtl_dir();
    const std::string p =
        write_text(d / "m.mtl",
                   "# a comment\n"
                   "newmtl a\n"
                   "Ka 1 1 1\nKd 0.1 0.2 0.3  # trailing comment\nKs 0.5\nNs 250\nNi 1.45\nd 1\nillum 2\n"
                   "map_Bump bump.png\n"
                   "newmtl b\n"
                   "kd 2 0.5 0.5\nPr 0.3\nPm 1\nTr 0.25\nTf 1 1 1\nKe 1 0 0\n"
                   "map_Kd -s 2 2 1 -clamp on wood.png\n"
                   "map_Bump other.png\nrefl sphere.png\nmap_Bump third.png\n"
                   "newmtl c\n"
                   "map_Kd my wood.png\n"
                   "newmtl a\nKd 0 0 0\n");
    std::vector<Warning> w;
    const std::vector<MtlMaterial> m = read_mtl(p, {"x.obj", 1, 1}, w);
    ASSERT_EQ(m.size(), 3u);
    EXPECT_EQ(m[0].name, "a");
    EXPECT_EQ(m[0].at.line, 2);
    EXPECT_TRUE(m[0].has_kd);
    EXPECT_EQ(m[0].kd, glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_EQ(m[0].ks, glm::vec3(0.5f));  // one number: all three
    EXPECT_EQ(m[0].ns, 250.0f);
    EXPECT_EQ(m[0].ni, 1.45f);
    EXPECT_EQ(m[0].d, 1.0f);
    EXPECT_EQ(m[0].pr, -1.0f);                        // absent
    EXPECT_EQ(m[1].kd, glm::vec3(1.0f, 0.5f, 0.5f));  // clamped, warned
    EXPECT_EQ(m[1].pr, 0.3f);
    EXPECT_EQ(m[1].pm, 1.0f);
    EXPECT_EQ(m[1].d, 0.75f);
    EXPECT_EQ(m[1].map_kd, "wood.png");  // after its options
    EXPECT_EQ(m[1].map_kd_at.line, 18);
    EXPECT_EQ(m[1].map_kd_at.column, 27);   // the file's word, for a missing image
    EXPECT_EQ(m[2].map_kd, "my wood.png");  // the rest of the line
    EXPECT_EQ(m[2].kd, glm::vec3(0.8f));    // the default, no Kd given
    EXPECT_FALSE(m[2].has_kd);
    // The warnings: the clamp, Ke, map_Kd's options, the second 'a', then
    // each unread keyword once, in the order of first use.
    std::vector<std::string> text;
    for (const Warning& x : w) text.push_back(std::to_string(x.at.line) + " " + x.message);
    ASSERT_EQ(w.size(), 6u) << ::testing::PrintToString(text);
    EXPECT_TRUE(has(w[0].message, "clamped")) << w[0].message;
    EXPECT_EQ(w[0].at.line, 12);
    EXPECT_TRUE(has(w[1].message, "emission")) << w[1].message;
    EXPECT_TRUE(has(w[2].message, "options")) << w[2].message;
    EXPECT_TRUE(has(w[3].message, "defined again")) << w[3].message;
    EXPECT_EQ(w[3].at.line, 24);
    EXPECT_EQ(w[4].at.line, 10);
    EXPECT_TRUE(has(w[4].message, "'map_Bump' is not read (nor its 2 other uses)")) << w[4].message;
    EXPECT_EQ(w[5].at.line, 20);
    EXPECT_TRUE(has(w[5].message, "'refl' is not read")) << w[5].message;
    EXPECT_FALSE(has(w[5].message, "other")) << w[5].message;
    EXPECT_EQ(w[4].text(), p + ":10:1: warning: " + w[4].message);
}

// Bad values are refused at their line and column; a missing file at the
// mtllib line that names it.
TEST(Mtl, BadStatementsSayWhere) {
    const fs::path d = mtl_dir();
    struct Case {
        const char* text;
        int line, column;
        const char* says;
    };
    const Case cases[] = {
        {"newmtl a\nKd 0.5 abc 0.5\n", 2, 8, "'abc' is not a finite decimal number"},
        {"newmtl a\nKd 0.5 0.5\n", 2, 1, "r g b"},
        {"newmtl a\nKd -0.5 0.5 0.5\n", 2, 4, "out of range"},
        {"newmtl a\nNs inf\n", 2, 4, "not a finite"},
        {"newmtl a\nNs\n", 2, 1, "needs a number"},
        {"newmtl a\nPr 1.5\n", 2, 4, "roughness, in [0, 1]"},
        {"newmtl a\nd 2\n", 2, 3, "opacity"},
        {"newmtl a\nNi 0\n", 2, 4, "index of refraction"},
        {"newmtl a\nKd 0.5 0.5 0.5x\n", 2, 12, "not a finite"},
        {"Kd 1 1 1\nnewmtl a\n", 1, 1, "before any newmtl"},
        {"newmtl two words\n", 1, 1, "one word"},
        {"newmtl\n", 1, 1, "needs a name"},
        {"newmtl a\nKd spectral file.rfl\n", 2, 4, "only 'Kd r g b'"},
        {"newmtl a\nmap_Kd\n", 2, 1, "needs an image file"},
    };
    for (const Case& c : cases) {
        const std::string p = write_text(d / "bad.mtl", c.text);
        const InputError e = mtl_error(p);
        EXPECT_EQ(e.loc().file, p) << c.text;
        EXPECT_EQ(e.loc().line, c.line) << c.text << e.what();
        EXPECT_EQ(e.loc().column, c.column) << c.text << e.what();
        EXPECT_TRUE(has(e.message(), c.says)) << c.text << e.what();
    }
    {  // missing, a folder: at the naming line
        const InputError e = mtl_error((d / "none.mtl").string());
        EXPECT_EQ(e.loc().file, "x.obj");
        EXPECT_EQ(e.loc().line, 2);
        EXPECT_TRUE(has(e.message(), "no such material file")) << e.what();
        EXPECT_TRUE(has(mtl_error(d.string()).message(), "folder"));
    }
}

// Each mapping rule of scenes/README.md, from the statements a file gives
// to our material's kind, colour, index and roughness.
TEST(Mtl, EachRuleGivesItsMaterial) {
    const fs::path d = mtl_dir();
    {
        std::ofstream f(d / "wood.ppm", std::ios::binary);
        f << "P6\n1 1\n255\n" << char(255) << char(0) << char(0);
    }
    write_text(
        d / "m.mtl",
        "newmtl blender_default\nNs 250\nKa 1 1 1\nKd 0.8 0.8 0.8\nKs 0.5 0.5 0.5\nKe 0 0 0\nNi 1.45\nd 1\nillum 2\n"
        "newmtl steel\nKd 0 0 0\nKs 0.6 0.6 0.7\nNs 1000\n"
        "newmtl gold\nKd 1 0.8 0.3\nPm 1\nPr 0.2\n"
        "newmtl water\nKd 1 1 1\nNi 1.33\nd 0.2\nNs 0\n"
        "newmtl glass\nTr 0.9\n"
        "newmtl wood\nKd 0 0 0\nKs 0.5 0.5 0.5\nmap_Kd wood.ppm\n");
    write_text(d / "row.obj", quads_obj({"blender_default", "steel", "gold", "water", "glass", "wood"}));
    write_text(d / "t.toml", "[materials]\nm = {}\n[[mesh]]\nfile = \"row.obj\"\nmaterials = \"mtl\"\n");
    const test::Loaded s = load_scene((d / "t.toml").string());
    // [materials]' m, then the six in the file's order
    ASSERT_EQ(s.materials.size(), 7u);
    const Material& def = s.materials[1];
    EXPECT_EQ(def.kind, MaterialKind::Diffuse);  // Blender's default export: Kd with a grey Ks stays diffuse
    EXPECT_EQ(def.color, glm::vec3(0.8f));
    const Material& steel = s.materials[2];
    EXPECT_EQ(steel.kind, MaterialKind::Reflective);
    EXPECT_EQ(steel.color, glm::vec3(0.6f, 0.6f, 0.7f));
    EXPECT_EQ(steel.roughness, 0.0f);  // Ns 1000: a mirror
    const Material& gold = s.materials[3];
    EXPECT_EQ(gold.kind, MaterialKind::Reflective);
    EXPECT_EQ(gold.color, glm::vec3(1.0f, 0.8f, 0.3f));
    EXPECT_EQ(gold.roughness, 0.2f);
    const Material& water = s.materials[4];
    EXPECT_EQ(water.kind, MaterialKind::Dielectric);
    EXPECT_EQ(water.ior, 1.33f);
    EXPECT_EQ(water.roughness, 1.0f);  // Ns 0
    const Material& glass = s.materials[5];
    EXPECT_EQ(glass.kind, MaterialKind::Dielectric);
    EXPECT_EQ(glass.ior, 1.5f);  // no Ni
    EXPECT_EQ(glass.roughness, 0.0f);
    const Material& wood = s.materials[6];
    EXPECT_EQ(wood.kind, MaterialKind::Diffuse);  // a map_Kd keeps it diffuse though Kd is black
    ASSERT_GE(wood.texture, 0);
    EXPECT_EQ(s.textures.at(std::size_t(wood.texture)).image->texels.at(0), glm::vec3(1.0f, 0.0f, 0.0f));
    // Ns 250 as Blender reads it: 1 - sqrt(0.25) = 0.5.
    write_text(d / "m.mtl", "newmtl m\nKd 0 0 0\nKs 1 1 1\nNs 250\n");
    write_text(d / "one.obj", quads_obj({"m"}));
    write_text(d / "t.toml", "[[mesh]]\nfile = \"one.obj\"\nmaterials = \"mtl\"\n");
    const test::Loaded one = load_scene((d / "t.toml").string());
    ASSERT_EQ(one.materials.size(), 1u);
    EXPECT_FLOAT_EQ(one.materials[0].roughness, 0.5f);
    EXPECT_TRUE(has(one.materials[0].name, "m (")) << one.materials[0].name;
}

// Every triangle takes its usemtl's material, faces before any usemtl the
// entry's own, in the surface the integrators read and in a rendered image;
// the same file placed without materials = "mtl" is one material throughout.
TEST(Mtl, EveryTriangleTakesItsMaterial) {
    const fs::path d = mtl_dir();
    write_text(d / "m.mtl", "newmtl red\nKd 0.9 0.1 0.1\nnewmtl green\nKd 0.1 0.9 0.1\n");
    write_text(d / "row.obj", quads_obj({"", "red", "green", "red"}));
    write_text(d / "t.toml", R"(
[render]
background = [1, 1, 1]
max_bounces = 0
width = 64
height = 16
spp = 4
integrator = "path"
[camera]
type = "orthographic"
position = [2, 0.5, -3]
look_at = [2, 0.5, 0]
view_height = 1
[materials]
blue = { albedo = [0.1, 0.1, 0.9] }
[[mesh]]
file = "row.obj"
materials = "mtl"
material = "blue"
[[mesh]]
file = "row.obj"
materials = "mtl"
material = "blue"
translate = [0, 5, 0]
[[mesh]]
file = "row.obj"
material = "blue"
translate = [0, 10, 0]
)");
    test::Loaded s = load_scene((d / "t.toml").string());
    s.prepare(s.render);
    ASSERT_EQ(s.materials.size(), 3u);  // the file's two read once for both placements
    const glm::vec3 want[4] = {{0.1f, 0.1f, 0.9f}, {0.9f, 0.1f, 0.1f}, {0.1f, 0.9f, 0.1f}, {0.9f, 0.1f, 0.1f}};
    for (int k = 0; k < 4; ++k)
        for (const glm::vec2 at : {glm::vec2(0.7f, 0.2f), glm::vec2(0.2f, 0.7f)}) {  // both triangles
            EXPECT_EQ(material_at(s, float(k) + at.x, at.y).color, want[k]) << k;
            EXPECT_EQ(material_at(s, float(k) + at.x, at.y + 5.0f).color, want[k]) << k;
            EXPECT_EQ(material_at(s, float(k) + at.x, at.y + 10.0f).color, want[0]) << k;  // no mtl: all blue
        }
    // The image: each quad's pixels are its albedo under the white sky (seen
    // from -z with +y up, world +x is the image's left).
    const Image img = render(s, s.render).image;
    const int per = img.width / 4;
    for (int k = 0; k < 4; ++k)
        for (int y = 2; y < img.height - 2; ++y)
            for (int x = k * per + 2; x < (k + 1) * per - 2; ++x)
                for (int c = 0; c < 3; ++c)
                    ASSERT_NEAR(img.at(x, y)[c], want[3 - k][c], 1e-5f) << k << " " << x << " " << y;
}

// What the loader refuses, each at the place to change.
TEST(Mtl, TheLoaderRefusesWhatItCannotMap) {
    const fs::path d = mtl_dir();
    write_text(d / "m.mtl", "newmtl red\nKd 0.9 0.1 0.1\nnewmtl green\nKd 0.1 0.9 0.1\n");
    auto error = [&](const std::string& obj, const std::string& entry = "materials = \"mtl\"\n") -> InputError {
        write_text(d / "x.obj", obj);
        write_text(d / "t.toml", "[materials]\nm = {}\n[[mesh]]\nfile = \"x.obj\"\n" + entry);
        try {
            load_scene((d / "t.toml").string());
        } catch (const InputError& e) {
            return e;
        }
        ADD_FAILURE() << obj;
        return InputError({}, "");
    };
    const std::string obj = (d / "x.obj").string(), toml = (d / "t.toml").string();
    {  // a name the .mtl does not define, with the nearest one
        const InputError e = error(quads_obj({"red", "gren"}));
        EXPECT_EQ(e.loc().file, obj);
        EXPECT_EQ(e.loc().line, 13);
        EXPECT_EQ(e.loc().column, 8);
        EXPECT_TRUE(has(e.message(), "unknown material 'gren' (did you mean 'green'?)")) << e.what();
    }
    {  // usemtl before mtllib
        const InputError e = error(quads_obj({"red"}, "") + "mtllib m.mtl\n");
        EXPECT_EQ(e.loc().line, 5);
        EXPECT_TRUE(has(e.message(), "before the file's first mtllib")) << e.what();
    }
    {  // a name of two words
        const InputError e = error("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red wine\nf 1 2 3\n");
        EXPECT_EQ(e.loc().line, 5);
        EXPECT_TRUE(has(e.message(), "one word")) << e.what();
    }
    {  // no mtllib at all: at the scene's file key
        const InputError e = error(quads_obj({""}, ""));
        EXPECT_EQ(e.loc().file, toml);
        EXPECT_EQ(e.loc().line, 4);
        EXPECT_TRUE(has(e.message(), "no mtllib line")) << e.what();
    }
    {  // a missing .mtl: at the mtllib line
        const InputError e = error(quads_obj({"red"}, "mtllib gone.mtl\n"));
        EXPECT_EQ(e.loc().file, obj);
        EXPECT_EQ(e.loc().line, 1);
        EXPECT_EQ(e.loc().column, 8);
        EXPECT_TRUE(has(e.message(), "no such material file")) << e.what();
    }
    {  // faces before any usemtl and no material for them
        const InputError e = error(quads_obj({"", "red"}));
        EXPECT_EQ(e.loc().file, toml);
        EXPECT_TRUE(has(e.message(), "2 triangles of")) << e.what();
        EXPECT_TRUE(has(e.message(), "give this [[mesh]] a 'material'")) << e.what();
    }
    {  // another value of materials
        const InputError e = error(quads_obj({"red"}), "materials = \"obj\"\n");
        EXPECT_EQ(e.loc().line, 5);
        EXPECT_TRUE(has(e.message(), "'materials' can only be \"mtl\"")) << e.what();
    }
    {  // without materials = "mtl", material is required as before
        const InputError e = error(quads_obj({"red"}), "");
        EXPECT_TRUE(has(e.message(), "material")) << e.what();
    }
    // Every face named, no entry material needed; the usemtl lines are
    // ignored without materials = "mtl" (the entry's material throughout).
    write_text(d / "x.obj", quads_obj({"red", "green"}));
    write_text(d / "t.toml", "[[mesh]]\nfile = \"x.obj\"\nmaterials = \"mtl\"\n");
    EXPECT_EQ(load_scene(toml).scene.materials.size(), 2u);
    write_text(d / "t.toml", "[materials]\nm = {}\n[[mesh]]\nfile = \"x.obj\"\nmaterial = \"m\"\n");
    EXPECT_EQ(load_scene(toml).scene.materials.size(), 1u);
}

// The .mtl's warnings reach the scene file's list, once per file however
// many entries place it.
TEST(Mtl, WarningsReachTheSceneFileOnce) {
    const fs::path d = mtl_dir();
    write_text(d / "m.mtl", "newmtl red\nKd 0.9 0.1 0.1\nmap_Bump b.png\n");
    write_text(d / "x.obj", quads_obj({"red"}));
    write_text(d / "t.toml",
               "[[mesh]]\nfile = \"x.obj\"\nmaterials = \"mtl\"\n[[mesh]]\nfile = \"x.obj\"\n"
               "materials = \"mtl\"\ntranslate = [0, 2, 0]\n");
    const SceneFile f = load_scene((d / "t.toml").string());
    ASSERT_EQ(f.warnings.size(), 1u);
    EXPECT_EQ(f.warnings[0].at.file, (d / "m.mtl").string());
    EXPECT_EQ(f.warnings[0].at.line, 3);
}
