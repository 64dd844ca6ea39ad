// Bad input and faults found by red-teaming (issue 21): each test failed on
// the code before its fix. Hangs are guarded by deadlines (wait_exit kills a
// program still running after 60 s and reports -1), never by fixed sleeps.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#ifndef _WIN32
#include <sys/stat.h>
#endif

#include "base/error.h"
#include "helpers.h"
#include "io/image_file.h"
#include "io/scene_loader.h"
#include "process.h"
#include "scene/camera.h"
#include "scene/memory_estimate.h"
#include "slices.h"

namespace fs = std::filesystem;
using namespace rt;
using namespace rt::test;

namespace {

const char* const lit_triangle =
    "[render]\nwidth = 12\nheight = 12\nspp = 1\n[camera]\nposition = [0.3, 0.3, 3]\nlook_at = [0.3, 0.3, 0]\n"
    "[materials]\nm = {}\n[[light]]\nposition = [0, 0, 3]\n[[mesh]]\nfile = \"tri.obj\"\nmaterial = \"m\"\n";

// A file's bytes replaced by text.

}  // namespace

#ifndef _WIN32
// Item 1: an OBJ's mtllib named a FIFO (open() blocked for good, SIGTERM
// restarted it) or /dev/zero (read until memory ran out). Materials are not
// read: the mesh renders and nothing else is opened.
TEST(Faults, AnObjOpensNoOtherFile) {
    const fs::path d = temp_dir();
    ASSERT_EQ(mkfifo((d / "hang.mtl").c_str(), 0644), 0);
    for (const std::string& lib :
         {std::string("hang.mtl"), std::string("../../../../../../../../../../../../dev/zero")}) {
        write_text(d / "tri.obj", "mtllib " + lib + "\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n");
        write_text(d / "scene.toml", lit_triangle);
        const pid_t pid = spawn({"scene.toml", "--headless", "-o", "x.png"}, d);
        bool by_signal = false;
        EXPECT_EQ(wait_exit(pid, by_signal), 0) << lib << ": " << read_text(d / "err.txt");
        EXPECT_TRUE(fs::exists(d / "x.png")) << lib;
        fs::remove(d / "x.png");
    }
    // A mesh file that is itself a FIFO is refused at once.
    write_text(d / "scene.toml",
               std::string(lit_triangle).replace(std::string(lit_triangle).find("tri.obj"), 7, "hang.mtl"));
    const pid_t pid = spawn({"scene.toml", "--headless", "-o", "x.png"}, d);
    bool by_signal = false;
    EXPECT_EQ(wait_exit(pid, by_signal), 1);
    EXPECT_NE(read_text(d / "err.txt").find("is not a regular file"), std::string::npos) << read_text(d / "err.txt");
}
#endif

// Item 3: read_pfm allocated what a header claimed before reading a pixel
// (a 15-byte file zero-filled 4.7 GB); item 19: one more whitespace byte
// after the header shifted the raster (garbage, exit 0).
TEST(Faults, APfmHeaderMustMatchTheFile) {
    const fs::path d = temp_dir();
    auto error = [](const fs::path& p) -> std::string {
        try {
            read_pfm(p.string());
        } catch (const InputError& e) {
            return e.what();
        }
        return "read";
    };
    write_text(d / "huge.pfm", "PF\n20000 20000\n-1\n");
    EXPECT_NE(error(d / "huge.pfm").find("has 0 bytes after its header, where 20000 x 20000 pixels need 4800000000"),
              std::string::npos)
        << error(d / "huge.pfm");
    write_text(d / "max.pfm", "PF\n2147483647 2147483647\n-1\n");
    EXPECT_NE(error(d / "max.pfm").find("not a little-endian 3-channel PFM file"), std::string::npos)
        << error(d / "max.pfm");
    Image img(2, 2);
    img.at(1, 0) = {1.0f, 2.0f, 3.0f};
    write_image((d / "good.pfm").string(), img, {});
    const std::string good = read_text(d / "good.pfm");
    EXPECT_EQ(read_pfm((d / "good.pfm").string()).at(1, 0), img.at(1, 0));
    write_text(d / "spaced.pfm", std::string(good).insert(good.find("-1\n") + 3, "\n"));
    EXPECT_NE(error(d / "spaced.pfm").find("more than one whitespace byte after the header?"), std::string::npos)
        << error(d / "spaced.pfm");
    write_text(d / "short.pfm", good.substr(0, good.size() - 4));
    EXPECT_NE(error(d / "short.pfm").find("(truncated?)"), std::string::npos) << error(d / "short.pfm");
}

// Items 4, 5, 6, 19: what --merge refuses. A Whitted slice among
// path-traced ones, and a mesh edited between slices, merged before (their
// hash left out the integrator's settings and the meshes' bytes); an output
// naming one of the inputs replaced its sums; a PFM from another run than its
// sidecar (two runs writing one output at once) counted a slice twice; a
// sidecar's size allocated what it claimed; a NaN sum or a tone of 0 passed.
TEST(Faults, MergeRefusesWhatIsNotOneRendersSlices) {
    const fs::path d = temp_dir();
    write_text(d / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    write_text(d / "scene.toml", lit_triangle);
    auto slice = [&](const std::string& name, const std::string& k, const std::string& extra = "") {
        const Result r = run(quoted(d / "scene.toml") + " --spp 2 --slice " + k + " -o " + quoted(d / name) + extra, d);
        ASSERT_EQ(r.status, 0) << r.err;
    };
    auto merge = [&](const std::string& inputs, const std::string& output = "m.png") {
        return run("--merge " + inputs + " --output " + quoted(d / output), d);
    };
    const std::string both = quoted(d / "a.pfm") + " " + quoted(d / "b.pfm");
    slice("a.pfm", "1/2");
    slice("b.pfm", "2/2");
    ASSERT_EQ(merge(both).status, 0);
    slice("path.pfm", "2/2", " --integrator path");
    Result r = merge(quoted(d / "a.pfm") + " " + quoted(d / "path.pfm"));
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("belongs to another render"), std::string::npos) << r.err;
    write_text(d / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1.5 0\nf 1 2 3\n");
    slice("edited.pfm", "2/2");
    r = merge(quoted(d / "a.pfm") + " " + quoted(d / "edited.pfm"));
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("belongs to another render"), std::string::npos) << r.err;

    // The output is one of the inputs (by another path too): refused, nothing changed.
    const std::string a_before = read_text(d / "a.pfm");
    for (const char* out : {"a.pfm", "./b.pfm"}) {
        r = merge(both, out);
        EXPECT_EQ(r.status, 1) << out;
        EXPECT_NE(r.err.find("one of the files being merged"), std::string::npos) << r.err;
    }
    EXPECT_EQ(read_text(d / "a.pfm"), a_before);

    // A PFM beside another run's sidecar: b.pfm's pixels under a.pfm's name.
    fs::copy_file(d / "a.pfm", d / "a-saved.pfm");
    fs::copy_file(d / "b.pfm", d / "a.pfm", fs::copy_options::overwrite_existing);
    r = merge(both);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("its pixels are not the ones its sidecar describes"), std::string::npos) << r.err;
    fs::copy_file(d / "a-saved.pfm", d / "a.pfm", fs::copy_options::overwrite_existing);

    // Edited sidecars: a size that would allocate 19 GB, a tone of 0, a sample range that is not the slice's.
    const std::string sidecar = read_text(d / "a.pfm.slice");
    for (const auto& [from, to] :
         {std::pair{"size 12 12", "size 40000 40000"}, std::pair{"tone 1 2.2", "tone 0 2.2"},
          std::pair{"samples 0 1 2", "samples 0 2 2"}, std::pair{"size 12 12", "size 12 12 junk"}}) {
        std::string edited = sidecar;
        ASSERT_NE(edited.find(from), std::string::npos) << edited;
        edited.replace(edited.find(from), std::strlen(from), to);
        write_text(d / "a.pfm.slice", edited);
        r = merge(both);
        EXPECT_EQ(r.status, 1) << to;
        EXPECT_NE(r.err.find("malformed slice sidecar"), std::string::npos) << to << ": " << r.err;
    }
    write_text(d / "a.pfm.slice", sidecar);
    ASSERT_EQ(merge(both).status, 0);

    // Sums that no render makes, in a slice whose sidecar matches them.
    app::SliceInfo info;
    info.k = 1;
    info.n = 1;
    info.spp = 1;
    info.last = 1;
    info.width = info.height = 2;
    for (const float bad : {NAN, INFINITY, -1.0f}) {
        Image sums(2, 2);
        sums.at(1, 1).y = bad;
        app::write_slice((d / "bad.pfm").string(), sums, info);
        r = merge(quoted(d / "bad.pfm"));
        EXPECT_EQ(r.status, 1) << bad;
        EXPECT_NE(r.err.find("pixel (1, 1) holds a negative, infinite or NaN sum"), std::string::npos) << r.err;
    }
    EXPECT_FALSE(fs::exists(d / "m.png.tmp"));
}

#ifndef _WIN32
// Item 9: a FIFO given as a slice (its sidecar or its PFM) blocked the merge
// for good; now refused at once.
TEST(Faults, MergeNeverWaitsOnAFifo) {
    const fs::path d = temp_dir();
    ASSERT_EQ(mkfifo((d / "x.pfm.slice").c_str(), 0644), 0);
    write_text(d / "x.pfm", "PF\n1 1\n-1\n");
    const pid_t pid = spawn({"--merge", "x.pfm", "--output", "m.png"}, d);
    bool by_signal = false;
    EXPECT_EQ(wait_exit(pid, by_signal), 1);
    EXPECT_NE(read_text(d / "err.txt").find("x.pfm.slice: error: the slice's sidecar is not a regular file"),
              std::string::npos)
        << read_text(d / "err.txt");
}

// Item 9: SIGTERM during --merge was ignored (the merge finished, exit 0);
// now the write stops between chunks: exit 143, the old output kept.
TEST(Faults, SigtermDuringAMergeExits143) {
    const fs::path d = temp_dir();
    write_text(d / "empty.toml", "[render]\nwidth = 4096\nheight = 2048\nspp = 2\n");  // 100 MB slices, rendered fast
    for (const char* k : {"1/2", "2/2"}) {
        const Result r =
            run("empty.toml --slice " + std::string(k) + " -o s" + k[0] + ".pfm", d, "cd " + quoted(d) + " && ");
        ASSERT_EQ(r.status, 0) << r.err;
    }
    write_text(d / "m.pfm", "old");
    const pid_t pid = spawn({"--merge", "s1.pfm", "s2.pfm", "--output", "m.pfm"}, d);
    auto writing = [&] {  // the merged image's temporary file has bytes
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(d, ec))
            if (e.path().extension() == ".tmp" && fs::file_size(e.path(), ec) > 0) return true;
        return false;
    };
    const bool caught = wait_for(writing);
    kill(pid, SIGTERM);
    ASSERT_TRUE(caught) << "never saw the temporary file";
    bool by_signal = true;
    EXPECT_EQ(wait_exit(pid, by_signal), 143) << read_text(d / "err.txt");
    EXPECT_FALSE(by_signal);
    EXPECT_EQ(read_text(d / "m.pfm"), "old");
    fs::remove_all(d);  // 200 MB of slices
}
#endif

#ifndef _WIN32
// Item 15: Whitted with min_weight = 0 behind glass holds 2^max_depth
// branches a pixel; the flag was polled per row only, and the program was
// still running 10 minutes after SIGTERM. Now every branch polls it.
TEST(Faults, SigtermStopsAPixelThatWouldNeverFinish) {
    const fs::path d = temp_dir();
    write_text(d / "deep.toml",
               "[render]\nwidth = 4\nheight = 4\nspp = 1\nmax_depth = 64\nmin_weight = 0\n"
               "[camera]\nposition = [0, 0, -3]\n[materials]\nglass = { type = \"dielectric\", ior = 1.5 }\n"
               "[[sphere]]\ncenter = [0, 0, 0]\nradius = 1.5\nmaterial = \"glass\"\n"
               "[[sphere]]\ncenter = [0, 0, 0]\nradius = 0.7\nmaterial = \"glass\"\n");
    const pid_t pid = spawn({"deep.toml", "--headless", "--threads", "1", "-o", "x.png"}, d);
    ASSERT_GT(pid, 0);
    // No tile finishes, so no progress line: half a second of CPU time says
    // it is past loading (milliseconds) and deep in the pixel.
    auto cpu_ticks = [pid] {
        std::string stat = read_text("/proc/" + std::to_string(pid) + "/stat");
        const auto close = stat.rfind(')');
        if (close == std::string::npos) return 0L;
        std::istringstream fields(stat.substr(close + 2));
        std::string f;
        long utime = 0, stime = 0;
        for (int i = 3; i <= 13 && fields >> f; ++i) {}
        fields >> utime >> stime;
        return utime + stime;
    };
    ASSERT_TRUE(wait_for([&] { return cpu_ticks() >= sysconf(_SC_CLK_TCK) / 2; })) << read_text(d / "err.txt");
    kill(pid, SIGTERM);
    bool by_signal = true;
    EXPECT_EQ(wait_exit(pid, by_signal), 143);
    EXPECT_FALSE(fs::exists(d / "x.png"));
}
#endif

// The cancel flag stops a merge before it writes (the flag a signal raises).
TEST(Faults, MergeStopsOnTheCancelFlag) {
    const fs::path d = temp_dir();
    app::SliceInfo info;
    info.k = info.n = info.spp = info.last = 1;
    info.width = info.height = 4;
    app::write_slice((d / "s.pfm").string(), Image(4, 4), info);
    std::atomic<bool> raised{true};
    EXPECT_THROW(app::merge_slices({(d / "s.pfm").string()}, (d / "m.pfm").string(), &raised), Cancelled);
    EXPECT_FALSE(fs::exists(d / "m.pfm"));
}

// Item 12: outputs checked only after the render. The heat map and the image
// naming one file replaced the image with the map (exit 0); a .jpg heat map
// was refused after the render, with the image written; a sidecar that
// cannot be written left a PFM without one.
TEST(Faults, EveryOutputIsCheckedBeforeTheRender) {
    const fs::path d = temp_dir();
    const std::string base = "cornell --headless --width 8 --height 8 --spp 4 --sampler sobol --noise 0.1";
    Result r = run(base + " --output " + quoted(d / "out.png") + " --samples-map " + quoted(d / "." / "out.png"), d);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("--samples-map names the output image's file"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d / "out.png"));
    r = run(base + " --output " + quoted(d / "out.png") + " --samples-map " + quoted(d / "map.jpg"), d);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("--samples-map: must end in .png, .pfm or .exr"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d / "out.png"));
    fs::create_directories(d / "s.pfm.slice");
    r = run("cornell --width 8 --height 8 --spp 2 --slice 1/2 --output " + quoted(d / "s.pfm"), d);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("s.pfm.slice"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d / "s.pfm"));
}

// Item 17: --noise nan was accepted and adaptive sampling silently switched off.
TEST(Faults, NoiseMustBeANumber) {
    const fs::path d = temp_dir();
    for (const char* v : {"nan", "-nan", "NaN"}) {
        const Result r = run(std::string("cornell --headless --sampler sobol --noise ") + v, d);
        EXPECT_EQ(r.status, 1) << v;
        EXPECT_NE(r.err.find("--noise: must be a number in [0, 1e30]"), std::string::npos) << v << ": " << r.err;
        // Issue 22's --clamp takes the same check.
        const Result c = run(std::string("cornell --headless --integrator path --clamp ") + v, d);
        EXPECT_EQ(c.status, 1) << v;
        EXPECT_NE(c.err.find("--clamp: must be a number in [0, 1e30]"), std::string::npos) << v << ": " << c.err;
    }
    // And [render] clamp is a number >= 0.
    try {
        parse_scene("[render]\nclamp = -1\n", "c.toml");
        ADD_FAILURE() << "clamp = -1 was taken";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("c.toml:2:9: error: 'clamp'"), std::string::npos) << e.what();
    }
}

// Item 16: a point light's intensity x color overflowed to infinity (the PFM
// full of +inf); area lights already refused the same product.
TEST(Faults, APointLightsPowerMustBeAFloat) {
    try {
        parse_scene("[[light]]\nposition = [0, 0, 0]\nintensity = 1e30\ncolor = [1e30, 1, 1]\n", "t.toml");
        ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
        EXPECT_EQ(e.loc().line, 3) << e.what();
        EXPECT_NE(e.message().find("'intensity' x 'color' in [[light]] overflows 32-bit floats"), std::string::npos)
            << e.what();
    }
    EXPECT_NO_THROW(parse_scene("[[light]]\nposition = [0, 0, 0]\nintensity = 1e30\ncolor = [100, 1, 1]\n", "t.toml"));
}

// Item 21: about 800 wheel clicks put the camera on its look-at point (a
// camera the loader refuses; the image went black). The zoom stays within
// 1e-3 and 1e3 times the scene's distance however many clicks.
TEST(Faults, TheZoomHasBounds) {
    CameraSettings home;
    home.position = {0, 0, -5};
    CameraSettings c = home;
    for (int i = 0; i < 5000; ++i) zoom(c, home, 0.9f);
    EXPECT_NEAR(glm::length(c.position - c.look_at), 5e-3f, 1e-6f);
    EXPECT_NO_THROW(Camera(c, 16, 16));
    for (int i = 0; i < 20000; ++i) zoom(c, home, 1.0f / 0.9f);
    EXPECT_NEAR(glm::length(c.position - c.look_at), 5e3f, 1.0f);
    c.view_height = home.view_height = 2.0f;
    for (int i = 0; i < 5000; ++i) zoom(c, home, 0.9f);
    EXPECT_NEAR(c.view_height, 2e-3f, 1e-6f);
}

// Item 18: the memory check counted a mesh as one object (a 2M-triangle mesh
// is about 360 MB) and over a limit the message was the unlocated "out of
// memory; lower --spheres or --width and --height".
TEST(Faults, TheMemoryCheckCountsTriangles) {
    test::Loaded s = parse_scene("[materials]\nm = {}\n[[mesh]]\nfile = \"" + source_path("scenes/models/spot.obj") +
                                     "\"\nmaterial = \"m\"\n[[mesh]]\nfile = \"" +
                                     source_path("scenes/models/spot.obj") + "\"\nmaterial = \"m\"\n",
                                 "spots.toml");
    const MemoryEstimate e = estimate_memory(s, s.render, false);
    EXPECT_EQ(e.triangles, s.meshes()[0]->triangle_count()) << "one file, two instances: its triangles once";
    EXPECT_GE(e.scene, e.triangles * 100);
    try {
        check_memory(e, {1 << 20, "under a test limit"}, "spots.toml");
        ADD_FAILURE() << "no error";
    } catch (const InputError& err) {
        EXPECT_NE(std::string(err.what()).find("the meshes' triangles (" + std::to_string(e.triangles)),
                  std::string::npos)
            << err.what();
    }
    try {
        check_mesh_memory(1000000, 0, 0, 2000000, {100u << 20, "under a test limit"}, "grid.obj");
        ADD_FAILURE() << "no error";
    } catch (const InputError& err) {
        EXPECT_EQ(err.loc().file, "grid.obj");
        EXPECT_NE(err.message().find("loading this mesh needs about"), std::string::npos) << err.what();
    }
}

#if !defined(_WIN32) && !defined(__SANITIZE_ADDRESS__)
// Item 18: --threads 1024 under an address-space limit said only "Resource
// temporarily unavailable". (AddressSanitizer reserves terabytes: not under it.)
TEST(Faults, TooManyThreadsSaysWhatToLower) {
    const fs::path d = temp_dir();
    const Result r =
        run("bunny --headless --threads 1024 --width 8 --height 8 -o " + quoted(d / "b.png"), d, "ulimit -v 2000000; ");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("bunny.toml: error: cannot start another thread"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("lower --threads"), std::string::npos) << r.err;
}
#endif
