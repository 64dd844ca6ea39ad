// The executable end to end: exit status, messages naming the option or the
// file position, and no partial image left behind.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "error.h"
#include "helpers.h"
#include "options.h"

namespace fs = std::filesystem;
using namespace rt;

namespace {

struct Result {
    int status;
    std::string out, err;
};

fs::path temp_dir() {
    const fs::path d = fs::temp_directory_path() / ("rt_app_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

Result run(const std::string& args, const fs::path& dir) {
    const std::string cmd = "\"" RT_APP_PATH "\" " + args + " >\"" + (dir / "out.txt").string() + "\" 2>\"" +
                            (dir / "err.txt").string() + "\"";
    const int rc = std::system(cmd.c_str());
#ifdef _WIN32
    const int status = rc;
#else
    const int status = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
#endif
    return {status, slurp(dir / "out.txt"), slurp(dir / "err.txt")};
}

}  // namespace

TEST(App, RendersAPngAndAPfm) {
    const fs::path d = temp_dir();
    const std::string scene = test::source_path("scenes/original.toml");
    Result r = run("\"" + scene + "\" --headless --width 16 --height 12 --spp 1 --spheres 5 --output \"" + (d / "a.pfm").string() + "\" --stats", d);
    ASSERT_EQ(r.status, 0) << r.err;
    const Image img = read_pfm((d / "a.pfm").string());
    EXPECT_EQ(img.width, 16);
    EXPECT_EQ(img.height, 12);
    EXPECT_NE(r.out.find("wrote "), std::string::npos);
    EXPECT_NE(r.out.find("object tests"), std::string::npos);
    r = run("\"" + scene + "\" --headless --width 16 --height 12 --spp 1 --camera orthographic -o \"" + (d / "b.png").string() + "\"", d);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::exists(d / "b.png"));
}

TEST(App, SceneErrorExitsNonZeroWithTheLineAndWritesNothing) {
    const fs::path d = temp_dir();
    std::ofstream(d / "bad.toml") << "[materials]\nm = { type = \"diffuse\" }\n[[sphere]]\ncenter = [0, 0, 0]\nradius = -2\nmaterial = \"m\"\n";
    const Result r = run("\"" + (d / "bad.toml").string() + "\" --headless -o \"" + (d / "x.png").string() + "\"", d);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("bad.toml:5:10: error: 'radius' in [[sphere]] must be > 0"), std::string::npos) << r.err;
    for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().extension() == ".png", false) << e.path();
}

TEST(App, MissingSceneFile) {
    const fs::path d = temp_dir();
    const Result r = run("no_such_scene_here --headless", d);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("no_such_scene_here: error: no such scene file"), std::string::npos) << r.err;
}

TEST(App, BadOptionValuesNameTheOption) {
    const fs::path d = temp_dir();
    struct Case {
        const char* args;
        const char* words;
    } cases[] = {
        {"--width 0", "--width: must be in [1, 16384], not 0"},
        {"--spp many", "--spp: must be an integer, not 'many'"},
        {"--camera fisheye", "--camera"},
        {"--structure octree", "--structure"},
        {"--output out.jpg", "--output: must end in .png or .pfm"},
        {"--output /no/such/folder/x.png", "--output: the folder /no/such/folder does not exist"},
        {"--seed -5", "--seed: must be in [0, "},
        {"--no-such-option", "no-such-option"},
    };
    for (const Case& c : cases) {
        const Result r = run(std::string("original --headless ") + c.args, d);
        EXPECT_NE(r.status, 0) << c.args;
        EXPECT_NE(r.err.find(c.words), std::string::npos) << c.args << " said: " << r.err;
    }
    // --spheres on a scene without a generator.
    std::ofstream(d / "plain.toml") << "[render]\nwidth = 4\n";
    const Result r = run("\"" + (d / "plain.toml").string() + "\" --headless --spheres 3", d);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("--spheres: the scene has no [[random_spheres]]"), std::string::npos) << r.err;
}

TEST(App, HelpExitsZeroAndListsTheOptions) {
    const fs::path d = temp_dir();
    const Result r = run("--help", d);
    EXPECT_EQ(r.status, 0);
    for (const char* o : {"--width", "--height", "--spp", "--depth", "--seed", "--spheres", "--camera", "--threads",
                          "--output", "--headless", "--stats", "--structure"})
        EXPECT_NE(r.out.find(o), std::string::npos) << o;
}

TEST(App, OptionsOverrideTheScene) {
    const char* argv[] = {"raytracer", "original", "--width", "20", "--spheres", "3", "--camera", "orthographic", "--seed", "9"};
    const app::Options o = app::parse_options(10, argv);
    Scene s = load_scene(app::resolve_scene(o.scene, RT_APP_PATH));
    app::apply_options(o, s);
    EXPECT_EQ(s.render.width, 20);
    EXPECT_EQ(s.render.height, 1000);
    EXPECT_EQ(s.render.seed, 9u);
    EXPECT_EQ(s.random_spheres[0].count, 3);
    EXPECT_EQ(s.camera.projection, Projection::Orthographic);
}
