// The executable end to end: exit status, messages naming the option or the
// file position, and no partial image left behind.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#ifndef _WIN32
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <csignal>
#endif

#include "base/error.h"
#include "helpers.h"
#include "io/image_file.h"
#include "options.h"
#include "process.h"

#include <stb_image.h>

namespace fs = std::filesystem;
using namespace rt;
using namespace rt::test;

namespace {}  // namespace

TEST(App, RendersAPngAndAPfm) {
    const fs::path d = temp_dir();
    const std::string scene = test::source_path("scenes/original.toml");
    Result r = run("\"" + scene + "\" --headless --width 16 --height 12 --spp 1 --spheres 5 --output \"" +
                       (d / "a.pfm").string() + "\" --stats",
                   d);
    ASSERT_EQ(r.status, 0) << r.err;
    const Image img = read_pfm((d / "a.pfm").string());
    EXPECT_EQ(img.width, 16);
    EXPECT_EQ(img.height, 12);
    EXPECT_NE(r.out.find("wrote "), std::string::npos);
    if (RT_STATS) {
        EXPECT_NE(r.out.find(", refraction"), std::string::npos)
            << "refraction rays (glass) are counted and printed: " << r.out;
    }
    EXPECT_NE(r.out.find(RT_STATS ? "object tests" : "counters       compiled out (RT_STATS=OFF)"), std::string::npos)
        << r.out;
    r = run("\"" + scene + "\" --headless --width 16 --height 12 --spp 1 --camera orthographic -o \"" +
                (d / "b.png").string() + "\"",
            d);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::exists(d / "b.png"));
}

TEST(App, SceneErrorExitsNonZeroWithTheLineAndWritesNothing) {
    const fs::path d = temp_dir();
    std::ofstream(d / "bad.toml")
        << "[materials]\nm = { type = \"diffuse\" }\n[[sphere]]\ncenter = [0, 0, 0]\nradius = -2\nmaterial = \"m\"\n";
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
    // Item 16: the nearest shipped scene, else the list of them.
    EXPECT_NE(r.err.find("; the scenes shipped with it are blocks, bunny, bunny-sky, cornell, default, "),
              std::string::npos)
        << r.err;
    const Result near = run("cornel --headless", d);
    EXPECT_EQ(near.status, 1);
    EXPECT_NE(near.err.find("cornel: error: no such scene file; did you mean cornell? (looked for it"),
              std::string::npos)
        << near.err;
}

TEST(App, BadOptionValuesNameTheOption) {
    const fs::path d = temp_dir();
    struct Case {
        const char* args;
        const char* words;
    } cases[] = {
        {"--width 0", "--width: must be in [1, 16384], not 0"},
        {"--spp many", "--spp: must be an integer, not 'many'"},
        {"--camera fisheye", "--camera: fisheye not in {perspective,orthographic}"},
        {"--structure octree", "--structure: octree not in {none,bvh,mix}"},
        {"--output out.jpg", "--output: must end in .png, .pfm or .exr, not 'out.jpg'"},
        {"--output /no/such/folder/x.png", "/no/such/folder/x.png: error: the folder /no/such/folder does not exist"},
        {"--seed -5", "--seed: must be in [0, 9223372036854775807], not -5"},
        {"--no-such-option", "--no-such-option: unknown option (raytracer --help lists them)"},
        {"--samples 4", "--samples: unknown option; did you mean --spp?"},
        {"--widht 4", "--widht: unknown option; did you mean --width?"},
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
                          "--output", "--headless", "--stats", "--structure", "--version",
                          "Without --output the image goes to SCENE.png", "Window keys: S save the render"})
        EXPECT_NE(r.out.find(o), std::string::npos) << o;
    const Result v = run("--version", d);
    EXPECT_EQ(v.status, 0);
    EXPECT_EQ(v.out.rfind("raytracer 0.1 (commit ", 0), 0u) << v.out;
    EXPECT_NE(v.out.find(", flags: "), std::string::npos) << v.out;
}

TEST(App, OptionsOverrideTheScene) {
    const char* argv[] = {"raytracer", "original", "--width",      "20",     "--spheres",
                          "3",         "--camera", "orthographic", "--seed", "9"};
    const app::Options o = app::parse_options(10, argv);
    SceneFile f = load_scene(app::resolve_scene(o.scene, RT_APP_PATH));
    app::apply_options(o, f);
    EXPECT_EQ(f.render.width, 20);
    EXPECT_EQ(f.render.height, 1000);
    EXPECT_EQ(f.render.seed, 9u);
    EXPECT_EQ(f.scene.random_spheres[0].count, 3);
    EXPECT_EQ(f.scene.camera.projection, Projection::Orthographic);
}

namespace {

const std::string small_scene =
    "[render]\nwidth = 8\nheight = 8\nspp = 1\n[materials]\nm = {}\n"
    "[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n[[light]]\nposition = [0, 0, -5]\n";

}  // namespace

#ifndef _WIN32
// A full disk (RLIMIT_FSIZE, SIGXFSZ ignored): exit 1 with the system's
// reason, the old image kept, no temporary file. Before: "wrote ...", exit 0,
// and a truncated image in place of the old one.
TEST(App, FullDiskFailsAndKeepsTheOldImage) {
    const fs::path d = temp_dir();
    std::ofstream(d / "old.pfm") << "old";
    // 96 x 96 PFM = 110 KB; the limit is 40 KB.
    const Result r =
        run("original --headless --width 96 --height 96 --spp 1 --spheres 5 -o \"" + (d / "old.pfm").string() + "\"", d,
            "trap '' XFSZ; ulimit -f 40; ");
    EXPECT_EQ(r.status, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("old.pfm: error: cannot write the file: File too large"), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("wrote"), std::string::npos) << r.out;
    EXPECT_EQ(test::read_text(d / "old.pfm"), "old");
    for (const auto& e : fs::directory_iterator(d))
        EXPECT_EQ(e.path().extension(), e.path().filename() == "old.pfm" ? ".pfm" : ".txt") << e.path();
}
#endif

// A scene file named like an image is never overwritten by its own render.
// Before: scene.png was replaced by the image (by the default output name,
// the scene's stem + .png, or by -o naming it another way).
TEST(App, OutputThatIsTheSceneFileIsRefused) {
    const fs::path d = temp_dir();
    std::ofstream(d / "scene.png") << small_scene;
    for (const std::string& extra : {std::string(), " -o \"" + (d / "." / "scene.png").string() + "\""}) {
        const Result r = run("scene.png --headless" + extra, d, "cd \"" + d.string() + "\" && ");
        EXPECT_EQ(r.status, 1) << extra;
        EXPECT_NE(r.err.find("scene.png: error: is the scene file itself; choose another output name"),
                  std::string::npos)
            << r.err;
        EXPECT_EQ(test::read_text(d / "scene.png"), small_scene);
    }
}

// Outputs that cannot be written are refused before the render, with the reason.
TEST(App, UnwritableOutputIsRefusedBeforeRendering) {
    const fs::path d = temp_dir();
    std::ofstream(d / "afile") << "x";
    struct Case {
        std::string output, words;
    } cases[] = {
        {(d / "afile" / "x.png").string(), (d / "afile").string() + " is a file, not a folder"},
        {(d / (std::string(252, 'n') + ".png")).string(), "cannot create the file: File name too long"},
#ifdef __linux__
        {"/proc/x.png", "/proc/x.png: error: cannot create a file in /proc: the folder does not accept new files"},
#endif
    };
    for (const Case& c : cases) {
        // A render of minutes: the refusal must come before it.
        const Result r = run("original --headless --spheres 700 -o \"" + c.output + "\"", d);
        EXPECT_EQ(r.status, 1) << c.output;
        EXPECT_NE(r.err.find(c.words), std::string::npos) << c.output << " said: " << r.err;
        EXPECT_EQ(r.err.find("rendering"), std::string::npos) << "rendered before refusing";
    }
}

// Each message says what is actually wrong.
TEST(App, MessagesSayWhatIsWrong) {
    const fs::path d = temp_dir();
    fs::create_directories(d / "adir.toml");
    std::ofstream(d / "afile") << "x";
#ifndef _WIN32
    mkfifo((d / "fifo.toml").c_str(), 0600);
    fs::create_symlink(d / "loop_a.toml", d / "loop_b.toml");
    fs::create_symlink(d / "loop_b.toml", d / "loop_a.toml");
#endif
    struct Case {
        std::string args, words;
    } cases[] = {
        {"\"" + (d / "adir.toml").string() + "\"", "adir.toml is a folder, not a scene file"},
#ifndef _WIN32
        {"\"" + (d / "fifo.toml").string() + "\"", "fifo.toml is not a regular file (a FIFO, socket or device)"},
        {"\"" + (d / "loop_a.toml").string() + "\"", "loop_a.toml: Too many levels of symbolic links"},
#endif
        {"original --seed 18446744073709551615",
         "--seed: must be in [0, 9223372036854775807], not 18446744073709551615"},
        {"original --output \"" + (d / ".png").string() + "\"",
         "'.png' is an extension without a name; give the file a name, like image.png"},
        {"original --output \"" + (d / "afile" / "x.png").string() + "\"",
         (d / "afile").string() + " is a file, not a folder"},
    };
    for (const Case& c : cases) {
        const Result r = run(c.args + " --headless", d);
        EXPECT_EQ(r.status, 1) << c.args;
        EXPECT_NE(r.err.find(c.words), std::string::npos) << c.args << " said: " << r.err;
    }
}

#ifndef _WIN32

// SIGTERM during the render: the handler raises the cancel flag, the render
// stops within a row, nothing is written, the exit status is 128 + 15.
TEST(App, SigtermDuringTheRenderExits143AndWritesNothing) {
    const fs::path d = temp_dir();
    const pid_t pid = spawn({"original", "--headless", "--threads", "1", "-o", "x.png"}, d);
    ASSERT_GT(pid, 0);
    // The progress line shows after a second of rendering: the handlers are in.
    ASSERT_TRUE(wait_for([&] { return test::read_text(d / "err.txt").find("rendering") != std::string::npos; }));
    kill(pid, SIGTERM);
    bool by_signal = true;
    EXPECT_EQ(wait_exit(pid, by_signal), 143);
    EXPECT_FALSE(by_signal) << "killed by the signal, not handled";
    EXPECT_NE(test::read_text(d / "err.txt").find("interrupted by SIGTERM: no image written"), std::string::npos);
    for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().extension(), ".txt") << e.path();
}

// SIGTERM while the image is being written (the temporary file has bytes):
// the temporary file is removed, the old image kept, exit 143. Before: the
// default action killed the program and left NAME.tmpNNNNNN.ext behind.
TEST(App, SigtermDuringTheWriteLeavesNoFile) {
    const fs::path d = temp_dir();
    std::ofstream(d / "empty.toml")
        << "[render]\nwidth = 4096\nheight = 4096\nspp = 1\n";  // a 200 MB PFM, rendered fast
    std::ofstream(d / "x.pfm") << "old";
    const pid_t pid = spawn({"empty.toml", "--headless", "-o", "x.pfm"}, d);
    ASSERT_GT(pid, 0);
    auto writing = [&] {  // a temporary file with bytes in it (the check before the render leaves an empty one)
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(d, ec)) {
            const std::string n = e.path().filename().string();
            if (n != "x.pfm" && e.path().extension() != ".txt" && e.path().extension() != ".toml" &&
                fs::file_size(e.path(), ec) > 0)
                return true;
        }
        return false;
    };
    const bool caught = wait_for(writing);
    kill(pid, SIGTERM);
    ASSERT_TRUE(caught) << "never saw the temporary file";
    bool by_signal = true;
    EXPECT_EQ(wait_exit(pid, by_signal), 143);
    EXPECT_FALSE(by_signal);
    EXPECT_EQ(test::read_text(d / "x.pfm"), "old");
    for (const auto& e : fs::directory_iterator(d)) {
        const std::string ext = e.path().extension().string();
        EXPECT_TRUE(ext == ".txt" || ext == ".toml" || e.path().filename() == "x.pfm") << "left behind: " << e.path();
    }
}
#endif

#if !defined(_WIN32) && !defined(__SANITIZE_ADDRESS__)
// A texture whose header claims 16384 x 16384 texels, under a memory limit
// of 2 GB: refused by name before its 3.2 GB of floats are allocated (they
// were, and the allocation failed).
TEST(App, AHugeTextureUnderAMemoryLimitIsRefusedByName) {
    const fs::path d = temp_dir();
    std::ofstream(d / "huge.ppm", std::ios::binary) << "P6\n16384 16384\n255\n" << std::string(64, '\x7f');
    std::ofstream(d / "t.toml") << "[render]\nwidth = 4\nheight = 4\n[materials]\nm = { type = \"diffuse\", albedo = "
                                   "{ texture = \"image\", file = \"huge.ppm\" } }\n";
    const Result r = run("\"" + (d / "t.toml").string() + "\" --headless -o \"" + (d / "x.png").string() + "\"", d,
                         "ulimit -v 2000000; ");
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find("huge.ppm: its 16384 x 16384 texels need about"), std::string::npos) << r.err;
}

// Under a memory limit (ulimit -v), 10^8 spheres are refused at once with
// what they need. Before: a minute of growth, then "error: std::bad_alloc".
// (AddressSanitizer reserves terabytes of address space: not under it.)
TEST(App, MemoryLimitIsCheckedBeforeAllocating) {
    const fs::path d = temp_dir();
    const Result r = run("original --headless --spheres 100000000", d, "ulimit -v 2000000; ");
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find("error: this render needs about"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("under its address-space limit (RLIMIT_AS, ulimit -v). Lower --spheres"), std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find("preparing"), std::string::npos) << "started generating before refusing";
}
#endif

// Every example command in the README and docs/ renders an image with no band of pure
// black rows (run smaller: 192 x 108 or 100 x 100, 1 sample per pixel). Before:
// the orthographic example of the default scene was black over its bottom 49
// rows of 540, where the rays started below the floor.
TEST(App, ReadmeExamplesHaveNoBlackRows) {
    const fs::path d = temp_dir();
    std::string text;
    for (const char* doc : {"README.md", "docs/rendering.md", "docs/benchmarks.md", "docs/accuracy.md"})
        text += test::read_text(test::source_path(doc)) + "\n";
    std::istringstream in(text);
    int examples = 0;
    for (std::string line; std::getline(in, line);) {
        const std::string prefix = "    build/raytracer ";
        if (line.rfind(prefix, 0) != 0 || line.find('[') != std::string::npos) continue;  // not the usage line
        // The example's own words (a comment after # is the shell's), less the options that size it and name its
        // output.
        std::istringstream words(line.substr(
            prefix.size(), line.find(" #") == std::string::npos ? std::string::npos : line.find(" #") - prefix.size()));
        std::string args, w, ext = ".png";
        while (words >> w) {
            if (w == "--spp" || w == "--width" || w == "--height" || w == "--spheres" || w == "--output" || w == "-o") {
                std::string value;
                words >> value;
                if (w == "--output" || w == "-o") ext = fs::path(value).extension().string();
                continue;
            }
            if (w == "--stats") continue;
            args += " " + w;
        }
        const bool original = args.find("original") != std::string::npos;
        // --spheres sizes a scene's generator: only where the scene has one.
        std::istringstream first(args);
        std::string scene = "default";
        if (first >> w && w[0] != '-') scene = w;
        const bool generated =
            test::read_text(test::source_path("scenes/" + scene + ".toml")).find("[[random_spheres]]") !=
            std::string::npos;
        const fs::path out = d / ("example" + std::to_string(++examples) + ext);
        const Result r = run(args + " --headless --spp 1 " + (generated ? "--spheres 20 " : "") +
                                 (original ? "--width 100 --height 100" : "--width 192 --height 108") + " -o \"" +
                                 out.string() + "\"",
                             d);
        ASSERT_EQ(r.status, 0) << line << ": " << r.err;
        Image img;
        if (ext == ".pfm" || ext == ".exr") {
            img = read_linear_image(out.string());
        } else {
            int iw, ih, n;
            unsigned char* p = stbi_load(out.string().c_str(), &iw, &ih, &n, 3);
            ASSERT_NE(p, nullptr) << line;
            img = Image(iw, ih);
            for (std::size_t i = 0; i < img.pixels.size(); ++i)
                img.pixels[i] = {float(p[3 * i]), float(p[3 * i + 1]), float(p[3 * i + 2])};
            stbi_image_free(p);
        }
        int black_rows = 0;
        for (int y = 0; y < img.height; ++y) {
            bool black = true;
            for (int x = 0; x < img.width && black; ++x) black = img.at(x, y) == glm::vec3(0.0f);
            black_rows += black;
        }
        EXPECT_EQ(black_rows, 0) << line;
    }
    EXPECT_GE(examples, 3) << "the README's examples were not found";
}

// --stats reports the renderer's own peak memory: a tiny render stays under
// 20 MiB. (bench/scale.sh recorded its Python parent's 48 MiB for every run.)
TEST(App, StatsReportTheRenderersOwnPeakMemory) {
    const fs::path d = temp_dir();
    const Result r = run(
        "original --headless --width 16 --height 16 --spp 1 --spheres 10 --stats -o \"" + (d / "x.png").string() + "\"",
        d);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto at = r.out.find("peak_rss_kb=");
    ASSERT_NE(at, std::string::npos) << r.out;
    const long kb = std::stol(r.out.substr(at + 12));
#ifdef __linux__
    EXPECT_GT(kb, 0);
#endif
#if defined(__SANITIZE_ADDRESS__)
    EXPECT_LT(kb, 256 * 1024) << "KiB (AddressSanitizer's shadow memory counts too)";
#else
    EXPECT_LT(kb, 20 * 1024) << "KiB";
#endif
}

// Progress into a file (a CI log) is whole lines, never \r rewrites. The
// render is long on any machine (256 spp without a structure); the test
// waits for its first progress line, then stops it.
#ifndef _WIN32
TEST(App, ProgressIntoAFileIsPlainLines) {
    const fs::path d = temp_dir();
    const pid_t pid = spawn({"original", "--headless", "--threads", "1", "--structure", "none", "--width", "300",
                             "--height", "300", "--spp", "256", "-o", (d / "x.png").string()},
                            d);
    ASSERT_GT(pid, 0);
    const bool reported =
        wait_for([&] { return test::read_text(d / "err.txt").find("rendering ") != std::string::npos; });
    kill(pid, SIGTERM);
    bool by_signal = true;
    EXPECT_EQ(wait_exit(pid, by_signal), 143);
    const std::string err = test::read_text(d / "err.txt");
    EXPECT_TRUE(reported) << "a render over a second reports progress: " << err;
    EXPECT_EQ(err.find('\r'), std::string::npos) << err;
}
#endif

// A scene without lights renders (black where diffuse) but says so; the
// default intensity lights a surface 10 units away visibly.
TEST(App, NoLightsIsAWarning) {
    const fs::path d = temp_dir();
    std::ofstream(d / "dark.toml") << "[render]\nwidth = 4\nheight = 4\n[materials]\nm = {}\n[[sphere]]\ncenter = [0, "
                                      "0, 0]\nradius = 1\nmaterial = \"m\"\n";
    const Result r = run("\"" + (d / "dark.toml").string() + "\" --headless -o \"" + (d / "x.png").string() + "\"", d);
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.err.find("dark.toml: warning: the scene has no [[light]], so every diffuse surface renders black"),
              std::string::npos)
        << r.err;
    const test::Loaded s = parse_scene("[[light]]\nposition = [0, 0, 0]\n", "x.toml");
    EXPECT_EQ(s.point_lights[0].intensity, 100.0f);
    // An area light is a light: no warning.
    std::ofstream(d / "lit.toml")
        << "[render]\nwidth = 4\nheight = 4\n[[light]]\ntype = \"sphere\"\ncenter = [0, 0, 3]\nradius = 1\n";
    const Result lit = run("\"" + (d / "lit.toml").string() + "\" --headless -o \"" + (d / "y.png").string() + "\"", d);
    EXPECT_EQ(lit.status, 0);
    EXPECT_EQ(lit.err.find("warning"), std::string::npos) << lit.err;
    // So is an environment map.
    Image sky(4, 2);
    for (glm::vec3& p : sky.pixels) p = glm::vec3(1.0f);
    write_image((d / "sky.pfm").string(), sky, {});
    std::ofstream(d / "sky.toml") << "[render]\nwidth = 4\nheight = 4\n[environment]\nfile = \"sky.pfm\"\n[materials]\n"
                                     "m = {}\n[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n";
    const Result env = run("\"" + (d / "sky.toml").string() + "\" --headless -o \"" + (d / "z.png").string() + "\"", d);
    EXPECT_EQ(env.status, 0) << env.err;
    EXPECT_EQ(env.err.find("warning"), std::string::npos) << env.err;
}

// --slice K/N renders a range of the samples to a PFM of sums and a sidecar;
// --merge of all N equals the unsliced render within float rounding (the
// slices' sums are added, where one render adds sample by sample: 3e-7
// measured), for a sampler whose pattern depends on spp (cmj) and a
// progressive one; slices of another render, a missing or a repeated slice
// are refused, and nothing is written.
TEST(App, FourSlicesMergeIntoTheUnslicedRender) {
    const fs::path d = temp_dir();
    for (const char* sampler : {"cmj", "sobol"}) {
        const std::string base =
            "cornell --width 24 --height 20 --spp 10 --light-samples 2 --sampler " + std::string(sampler);
        std::string all;
        for (int k = 1; k <= 4; ++k) {
            const std::string out = (d / ("s" + std::to_string(k) + ".pfm")).string();
            const Result r = run(base + " --slice " + std::to_string(k) + "/4 --output \"" + out + "\"", d);
            ASSERT_EQ(r.status, 0) << r.err;
            ASSERT_TRUE(fs::exists(out + ".slice"));
            all += " \"" + out + "\"";
        }
        EXPECT_NE(test::read_text(d / "s2.pfm.slice").find("samples 2 5 10"), std::string::npos)
            << test::read_text(d / "s2.pfm.slice");
        Result r = run("--merge" + all + " --output \"" + (d / "merged.pfm").string() + "\"", d);
        ASSERT_EQ(r.status, 0) << r.err;
        EXPECT_NE(r.out.find("merged 4 slices (10 spp)"), std::string::npos) << r.out;
        r = run(base + " --headless --output \"" + (d / "one.pfm").string() + "\"", d);
        ASSERT_EQ(r.status, 0) << r.err;
        const Image merged = read_pfm((d / "merged.pfm").string()), one = read_pfm((d / "one.pfm").string());
        ASSERT_EQ(merged.pixels.size(), one.pixels.size());
        for (std::size_t i = 0; i < one.pixels.size(); ++i)
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(merged.pixels[i][c], one.pixels[i][c], 1e-6f * std::max(1.0f, one.pixels[i][c]))
                    << sampler << " " << i;
        // Refused: a slice of another seed, a missing slice, a repeated one.
        r = run(base + " --seed 9 --slice 3/4 --output \"" + (d / "other.pfm").string() + "\"", d);
        ASSERT_EQ(r.status, 0) << r.err;
        const std::string s1 = " \"" + (d / "s1.pfm").string() + "\"", s2 = " \"" + (d / "s2.pfm").string() + "\"",
                          s4 = " \"" + (d / "s4.pfm").string() + "\"";
        for (const auto& [inputs, why] :
             {std::pair{s1 + s2 + " \"" + (d / "other.pfm").string() + "\"" + s4, "belongs to another render"},
              std::pair{s1 + s2 + s4, "missing slice(s) 3 (of 4)"},
              std::pair{s1 + s1 + s2 + s4, "slice 1 is given twice"}}) {
            fs::remove(d / "bad.png");
            r = run("--merge" + inputs + " --output \"" + (d / "bad.png").string() + "\"", d);
            EXPECT_EQ(r.status, 1);
            EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
            EXPECT_FALSE(fs::exists(d / "bad.png"));
        }
    }
    EXPECT_EQ(run("cornell --slice 5/4 --output \"" + (d / "x.pfm").string() + "\"", d).status, 1);
    EXPECT_NE(run("cornell --slice 1/2 --output \"" + (d / "x.png").string() + "\"", d)
                  .err.find("give a .pfm or .exr --output"),
              std::string::npos);
}

// Issue 22, items 9 and 13: --stats said "depth 3" for a path-traced render
// (its depth is the bounce limit, on the integrator line), "1 files", and
// nothing of a mesh's size. Each mesh gets a line with its own bounds and
// its instances' bounds in the world.
TEST(App, StatsSayWhatEachMeshIsAndNoWhittedDepthForPaths) {
    const fs::path d = temp_dir();
    const Result r = run(
        "herd --headless --stats --width 16 --height 16 --integrator path -o \"" + (d / "x.png").string() + "\"", d);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("meshes         1 file, 1000 instances: "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("cow.obj: 5804 triangles, its own bounds [-4.446, -3.637, -1.701] to [5.998, 2.76, 1.701] "
                         "(10.4 x 6.4 x 3.4); "
                         "1000 instances, in the world ["),
              std::string::npos)
        << r.out;
    const auto image = r.out.find("image          ");
    ASSERT_NE(image, std::string::npos) << r.out;
    EXPECT_EQ(r.out.substr(image, r.out.find('\n', image) - image).find("depth"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("integrator     path (at most "), std::string::npos) << r.out;
}

// Item 14: a rectangular light turned away from everything (its edges
// swapped) rendered a black image without a word. It warns, naming the
// light and the fix; the same light facing the sphere, or two-sided, does not.
TEST(App, ALightFacingAwayFromEverythingIsAWarning) {
    const fs::path d = temp_dir();
    auto scene = [](const std::string& light) {
        return "[render]\nwidth = 4\nheight = 4\nspp = 1\n[materials]\nm = {}\n[[sphere]]\ncenter = [0, 0, 0]\nradius "
               "= 1\nmaterial = \"m\"\n"
               "[[light]]\ntype = \"rect\"\ncorner = [-1, 3, -1]\n" +
               light;
    };
    std::ofstream(d / "away.toml") << scene(
        "edge1 = [0, 0, 2]\nedge2 = [2, 0, 0]\n");  // edge1 x edge2 = +y: up, away from the sphere
    std::ofstream(d / "down.toml") << scene("edge1 = [2, 0, 0]\nedge2 = [0, 0, 2]\n");
    std::ofstream(d / "both.toml") << scene("edge1 = [0, 0, 2]\nedge2 = [2, 0, 0]\ntwo_sided = true\n");
    const Result away =
        run("\"" + (d / "away.toml").string() + "\" --headless -o \"" + (d / "x.png").string() + "\"", d);
    EXPECT_EQ(away.status, 0) << away.err;
    EXPECT_NE(
        away.err.find("away.toml: warning: the rectangular light at corner [-1, 3, -1] faces away from every object "
                      "(edge1 x edge2 points to [0, 1, 0]), so it lights nothing: swap its edge1 and edge2"),
        std::string::npos)
        << away.err;
    for (const char* ok : {"down.toml", "both.toml"}) {
        const Result r = run("\"" + (d / ok).string() + "\" --headless -o \"" + (d / "x.png").string() + "\"", d);
        EXPECT_EQ(r.status, 0) << r.err;
        EXPECT_EQ(r.err.find("warning"), std::string::npos) << ok << ": " << r.err;
    }
}

// --output x.exr: the render's floats, bit for bit the PFM's (float), or
// their halves (--exr-type half, close to them); slices written as .exr
// merge as .pfm ones do; a bad --exr-type is refused.
TEST(App, ExrOutputAndExrSlices) {
    if (!exr_supported()) GTEST_SKIP() << no_exr_message;
    const fs::path d = temp_dir();
    const std::string base = "first --width 20 --height 16 --spp 4 --headless";
    for (const char* f : {"a.pfm", "a.exr", "h.exr"}) {
        const Result r = run(
            base + " --output \"" + (d / f).string() + "\"" + (std::string(f) == "h.exr" ? " --exr-type half" : ""), d);
        ASSERT_EQ(r.status, 0) << r.err;
    }
    const Image pfm = read_pfm((d / "a.pfm").string()), exr = read_linear_image((d / "a.exr").string()),
                half = read_linear_image((d / "h.exr").string());
    ASSERT_EQ(exr.pixels.size(), pfm.pixels.size());
    EXPECT_TRUE(test::same_bits(exr, pfm));
    for (std::size_t i = 0; i < pfm.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(half.pixels[i][c], pfm.pixels[i][c], 1e-3f * pfm.pixels[i][c]) << i;
    std::string all;
    for (int k = 1; k <= 2; ++k) {
        const std::string out = (d / ("s" + std::to_string(k) + ".exr")).string();
        const Result r = run(base + " --slice " + std::to_string(k) + "/2 --output \"" + out + "\"", d);
        ASSERT_EQ(r.status, 0) << r.err;
        all += " \"" + out + "\"";
    }
    Result r = run("--merge" + all + " --output \"" + (d / "m.exr").string() + "\"", d);
    ASSERT_EQ(r.status, 0) << r.err;
    const Image merged = read_linear_image((d / "m.exr").string());
    for (std::size_t i = 0; i < pfm.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(merged.pixels[i][c], pfm.pixels[i][c], 1e-6f * std::max(1.0f, pfm.pixels[i][c])) << i;
    r = run(base + " --output \"" + (d / "b.exr").string() + "\" --exr-type double", d);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find("--exr-type: double not in {float,half}"), std::string::npos) << r.err;
}

// A slice remembers the files its scene reads: a texture or environment map
// edited between the slices makes them another render's, refused by --merge.
TEST(App, SlicesOfAnEditedTextureOrMapDoNotMerge) {
    const fs::path d = temp_dir();
    auto write_ppm = [&](const char* name, unsigned char v) {
        std::ofstream f(d / name, std::ios::binary);
        f << "P6\n2 2\n255\n";
        for (int i = 0; i < 12; ++i) f.put(char(v));
    };
    for (const char* edited : {"wood.ppm", "sky.ppm"}) {
        write_ppm("wood.ppm", 100);
        write_ppm("sky.ppm", 200);
        std::ofstream(d / "t.toml") << "[render]\nwidth = 8\nheight = 6\nspp = 4\n[environment]\nfile = \"sky.ppm\"\n"
                                       "[materials]\nm = { type = \"diffuse\", albedo = { texture = \"image\", "
                                       "file = \"wood.ppm\" } }\n[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\n"
                                       "material = \"m\"\n";
        const std::string scene = "\"" + (d / "t.toml").string() + "\"";
        Result r = run(scene + " --slice 1/2 --output \"" + (d / "a.pfm").string() + "\"", d);
        ASSERT_EQ(r.status, 0) << r.err;
        write_ppm(edited, 50);
        r = run(scene + " --slice 2/2 --output \"" + (d / "b.pfm").string() + "\"", d);
        ASSERT_EQ(r.status, 0) << r.err;
        r = run("--merge \"" + (d / "a.pfm").string() + "\" \"" + (d / "b.pfm").string() + "\" --output \"" +
                    (d / "m.pfm").string() + "\"",
                d);
        EXPECT_EQ(r.status, 1) << edited;
        EXPECT_NE(r.err.find("belongs to another render"), std::string::npos) << edited << ": " << r.err;
    }
}

// A mesh's .mtl: its warnings reach stderr with their line, and an .mtl
// edited between --slice runs keeps the slices apart (the scene hash reads
// it, as it reads the OBJ).
TEST(App, AnMtlWarnsOnStderrAndItsEditsKeepSlicesApart) {
    const fs::path d = temp_dir();
    auto write_mtl = [&](const char* kd) {
        std::ofstream(d / "m.mtl") << "newmtl red\nKd " << kd << "\nmap_Bump b.png\n";
    };
    write_mtl("0.9 0.1 0.1");
    std::ofstream(d / "q.obj") << "mtllib m.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nusemtl red\nf 1 2 3 4\n";
    std::ofstream(d / "t.toml") << "[render]\nwidth = 8\nheight = 6\nspp = 4\nbackground = [1, 1, 1]\n"
                                   "[camera]\nposition = [0, 0, 3]\nlook_at = [0, 0, 0]\n"
                                   "[[mesh]]\nfile = \"q.obj\"\nmaterials = \"mtl\"\n";
    const std::string scene = "\"" + (d / "t.toml").string() + "\"";
    Result r = run(scene + " --slice 1/2 --output \"" + (d / "a.pfm").string() + "\"", d);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find((d / "m.mtl").string() + ":3:1: warning: 'map_Bump' is not read"), std::string::npos) << r.err;
    write_mtl("0.1 0.9 0.1");
    r = run(scene + " --slice 2/2 --output \"" + (d / "b.pfm").string() + "\"", d);
    ASSERT_EQ(r.status, 0) << r.err;
    r = run("--merge \"" + (d / "a.pfm").string() + "\" \"" + (d / "b.pfm").string() + "\" --output \"" +
                (d / "m.pfm").string() + "\"",
            d);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("belongs to another render"), std::string::npos) << r.err;
}

// --time and --error (render/budget.h): the options a budget chooses itself
// are refused beside it, each by name; a budget says what it chose; one too
// small for anything still writes an image of one sample per pixel.
TEST(App, ABudgetRefusesWhatItChoosesAndSaysWhatItChose) {
    const fs::path d = temp_dir();
    for (const char* clash : {"--spp 4", "--integrator path", "--light-samples 2", "--light-strategy area",
                              "--sampler cmj", "--noise 0.1"}) {
        const Result r = run(std::string("first --headless --time 1 ") + clash, d);
        EXPECT_EQ(r.status, 1) << clash;
        const std::string flag = std::string(clash).substr(0, std::string(clash).find(' '));
        EXPECT_NE(r.err.find(flag + " with --time"), std::string::npos) << r.err;
    }
    Result r = run("first --headless --time 1 --error 0.1", d);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("not both"), std::string::npos) << r.err;
    r = run("first --headless --explain", d);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("--explain: only --time or --error"), std::string::npos) << r.err;
    std::ofstream(d / "both.toml") << "[render]\ntime = 1\nerror = 0.1\n";
    r = run("\"" + (d / "both.toml").string() + "\" --headless", d);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("both.toml:3:9: error: 'time' and 'error'"), std::string::npos) << r.err;
    // The scene file's own settings are where a budget starts, not a conflict.
    r = run(
        "first --headless --width 32 --height 24 --error 0.05 --explain --output \"" + (d / "e.png").string() + "\"",
        d);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("chose path tracing, sobol, "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("candidates (pilots of 8 spp"), std::string::npos) << r.out;
    r = run("first --headless --width 32 --height 24 --time 0.000001 --output \"" + (d / "t.png").string() + "\"", d);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("leaves no time after the pilots: 1 sample per pixel"), std::string::npos) << r.out;
    EXPECT_TRUE(fs::exists(d / "t.png"));
}
