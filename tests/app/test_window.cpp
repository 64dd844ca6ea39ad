// The preview window under Xvfb (xvfb-run, xdotool): what it shows at the end
// equals the headless render, closing it mid-render exits fast and cleanly,
// and the scene named on the command line is the one shown. Skipped where the
// program was built without SFML or Xvfb is missing, except on CI (CI=true),
// where that fails them.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <stb_image.h>

#include "helpers.h"

namespace fs = std::filesystem;

namespace {

int sh(const std::string& cmd) {
    const int rc = std::system(cmd.c_str());
#ifdef _WIN32
    return rc;
#else
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
#endif
}

bool have_xvfb() {
    return RT_WINDOW && sh("command -v xvfb-run >/dev/null 2>&1 && command -v xdotool >/dev/null 2>&1") == 0;
}

// The window tests need SFML, xvfb-run and xdotool. CI (CI=true) installs
// them, so there a missing one fails the test rather than skipping it.
#define REQUIRE_WINDOW()                                                                                    \
    do {                                                                                                    \
        if (have_xvfb()) break;                                                                             \
        const char* ci = std::getenv("CI");                                                                 \
        if (ci && std::string(ci) == "true") FAIL() << "CI=true, but SFML, xvfb-run or xdotool is missing"; \
        GTEST_SKIP() << "needs SFML, xvfb-run and xdotool";                                                 \
    } while (0)

fs::path temp_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("rt_window_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// This build's program, or RT_APP's (to run these tests against another build).
const std::string app_cmd =
    "\"" + std::string(std::getenv("RT_APP") && *std::getenv("RT_APP") ? std::getenv("RT_APP") : RT_APP_PATH) + "\"";
// Each test starts its search for a free display elsewhere, so that tests
// running in parallel do not race for the same server number.
// fbdir: the server also keeps its screen in fbdir/Xvfb_screen0 (an XWD
// image), which the steps' `shot` copies.
std::string xvfb(int first_display, const fs::path& fbdir = {}) {
    return "xvfb-run -a -n " + std::to_string(first_display) + " -s '-screen 0 1024x768x24" +
           (fbdir.empty() ? std::string() : " -fbdir " + fbdir.string()) + "' ";
}

// Runs the shell script `script` on an Xvfb display (xvfb-run's own output
// to d/xvfb.txt; the script sends the program's to d/log.txt) and returns its
// status. Runs it again, at most twice, when what failed was not the program:
// Xvfb did not start (another server took the display number between
// xvfb-run's check and the start), or LeakSanitizer's own tracer crashed while
// it stopped the threads at exit ("Tracer caught signal 11": Mesa's threads;
// a leak it finds is a report, "detected memory leaks", and is not retried).
int on_display(const fs::path& d, int display, const std::string& script, bool screen = false) {
    if (screen) fs::create_directories(d / "fb");
    std::ofstream(d / "x.sh") << "cd \"" + d.string() + "\"\nFB=\"" + (d / "fb").string() + "\"\n" + script;
    int rc = 0;
    for (int attempt = 0; attempt < 3; ++attempt) {
        fs::remove(d / "log.txt");
        rc = sh(xvfb(display + 500 * attempt, screen ? d / "fb" : fs::path()) + "bash \"" + (d / "x.sh").string() +
                "\" > \"" + (d / "xvfb.txt").string() + "\" 2>&1");
        const std::string x = rt::test::read_text(d / "xvfb.txt"), log = rt::test::read_text(d / "log.txt");
        const bool no_server = x.find("Xvfb failed to start") != std::string::npos;
        const bool tracer = log.find("LeakSanitizer has encountered a fatal error") != std::string::npos &&
                            log.find("detected memory leaks") == std::string::npos;
        if (rc == 0 || !(no_server || tracer)) break;
        std::fprintf(stderr, "note: %s; running it again\n",
                     no_server ? "Xvfb did not start" : "LeakSanitizer's tracer crashed at exit");
    }
    return rc;
}

// Number of RGB channels that differ between two PNGs of the same size, or -1.
long differing(const fs::path& a, const fs::path& b) {
    int wa, ha, na, wb, hb, nb;
    unsigned char* pa = stbi_load(a.string().c_str(), &wa, &ha, &na, 3);
    unsigned char* pb = stbi_load(b.string().c_str(), &wb, &hb, &nb, 3);
    long diff = -1;
    if (pa && pb && wa == wb && ha == hb) {
        diff = 0;
        for (long i = 0; i < long(wa) * ha * 3; ++i) diff += pa[i] != pb[i];
    }
    stbi_image_free(pa);
    stbi_image_free(pb);
    return diff;
}

// Shell functions for the steps: each waits (polling, 60 s at most) for a
// condition and notes a timeout in waits.txt, which the tests check is empty.
//   rendered N   until N renders have finished ("rendered" lines in the log;
//                one per full render, none for coarse passes)
//   saved N      until N saves are done
//   logged TEXT  until the log holds TEXT
//   titled TEXT  until the window's title holds TEXT
//   shot NAME    copies the screen to NAME.xwd (where the window is to
//                NAME.geometry) until the test's check of the copy passes
//                (drive_shots: it answers NAME.ok, or removes the copy for
//                another); the screen may lag the title by a frame or more
const std::string waits = R"(count() { grep -c -- "$1" log.txt 2>/dev/null || true; }
poll() { for i in $(seq 1200); do if eval "$1"; then return 0; fi; sleep 0.05; done; echo "timeout: $2" >> waits.txt; return 1; }
rendered() { poll "[ \$(count ^rendered) -ge $1 ]" "rendered $1"; }
saved() { poll "[ \$(count ^saved) -ge $1 ]" "saved $1"; }
logged() { local t=$1; poll 'grep -qF -- "$t" log.txt' "logged $1"; }
titled() { local t=$1; poll 'xdotool getwindowname $w | grep -qF -- "$t"' "titled $1"; }
shot() { for i in $(seq 1200); do
  xdotool getwindowgeometry $w > "$1.geometry"; cp "$FB/Xvfb_screen0" "$1.tmp" && mv "$1.tmp" "$1.xwd"
  for j in $(seq 200); do [ -f "$1.ok" ] && return 0; [ -f "$1.xwd" ] || break; sleep 0.05; done
done; echo "timeout: shot $1" >> waits.txt; return 1; }
)";

// The log's "rendered N spp in T s: STATE" lines, in order.
std::vector<std::string> rendered_lines(const fs::path& d) {
    std::vector<std::string> lines;
    std::istringstream in(rt::test::read_text(d / "log.txt"));
    for (std::string line; std::getline(in, line);)
        if (line.rfind("rendered ", 0) == 0) lines.push_back(line);
    return lines;
}

// No wait of the steps timed out.
void expect_no_timeouts(const fs::path& d) {
    EXPECT_EQ(rt::test::read_text(d / "waits.txt"), "") << rt::test::read_text(d / "log.txt");
}

// Runs the program with args in folder d on an Xvfb display (stdout and
// stderr to d/log.txt), waits for its window ($w in steps), runs the shell
// steps, then `after` (by default: wait for it to exit, whose status the
// shell then returns).
// limit: shell commands run before the program in its own subshell (a ulimit).
int drive(const fs::path& d, int display, const std::string& args, const std::string& steps,
          const std::string& after = "wait $pid\n", const std::string& limit = "", bool screen = false) {
    return on_display(d, display,
                      waits + "rm -f waits.txt\n(" + limit + "exec " + app_cmd + " " + args +
                          ") > log.txt 2>&1 & pid=$!\n"
                          "w=$(timeout 20 xdotool search --sync --onlyvisible --name raytracer | head -n 1)\n" +
                          steps + after,
                      screen);
}

// What the window showed at a step's `shot NAME` (NAME.xwd, the screen, and
// NAME.geometry, where the window was): its pixels, RGB, row by row.
struct Shot {
    int width = 0, height = 0;
    std::vector<unsigned char> rgb;
    const unsigned char* at(int x, int y) const {
        return &rgb[3 * (std::size_t(y) * std::size_t(width) + std::size_t(x))];
    }
};
Shot read_shot(const fs::path& d, const std::string& name) {
    Shot s;
    const fs::path kept = fs::exists(d / (name + ".xwd")) ? d / (name + ".xwd") : d / (name + ".last.xwd");
    const std::string xwd = rt::test::read_text(kept), geometry = rt::test::read_text(d / (name + ".geometry"));
    auto be32 = [&](std::size_t i) {
        return std::uint32_t((unsigned char)xwd[4 * i]) << 24 | std::uint32_t((unsigned char)xwd[4 * i + 1]) << 16 |
               std::uint32_t((unsigned char)xwd[4 * i + 2]) << 8 | std::uint32_t((unsigned char)xwd[4 * i + 3]);
    };
    if (xwd.size() < 100 || be32(11) != 32) return s;  // 32 bits per pixel, as Xvfb keeps a 24-bit screen
    const std::size_t header = be32(0), screen_w = be32(4), screen_h = be32(5), byte_order = be32(7), line = be32(12),
                      colors = be32(19);
    int x = 0, y = 0, w = 0, h = 0;
    const auto p = geometry.find("Position: "), q = geometry.find("Geometry: ");
    if (p == std::string::npos || q == std::string::npos) return s;
    std::sscanf(geometry.c_str() + p, "Position: %d,%d", &x, &y);
    std::sscanf(geometry.c_str() + q, "Geometry: %dx%d", &w, &h);
    if (x < 0 || y < 0 || w <= 0 || h <= 0 || std::size_t(x + w) > screen_w || std::size_t(y + h) > screen_h) return s;
    const std::size_t start = header + 12 * colors;
    if (xwd.size() < start + line * screen_h) return s;
    s.width = w, s.height = h;
    s.rgb.resize(std::size_t(w) * std::size_t(h) * 3);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const unsigned char* px = reinterpret_cast<const unsigned char*>(xwd.data()) + start +
                                      std::size_t(y + j) * line + 4 * std::size_t(x + i);
            unsigned char* out = &s.rgb[3 * (std::size_t(j) * std::size_t(w) + std::size_t(i))];
            if (byte_order == 0)
                out[0] = px[2], out[1] = px[1], out[2] = px[0];  // LSB first: B G R x
            else
                out[0] = px[1], out[1] = px[2], out[2] = px[3];  // x R G B
        }
    return s;
}

void expect_window_equals_headless(const std::string& scene, const fs::path& d, int display) {
    const std::string args = scene + " --width 96 --height 72 --spp 4";
    ASSERT_EQ(on_display(d, display, app_cmd + " " + args + " --exit-when-done --output window.png > log.txt 2>&1\n"),
              0)
        << rt::test::read_text(d / "xvfb.txt") << rt::test::read_text(d / "log.txt");
    ASSERT_EQ(sh(app_cmd + " " + args + " --headless --output \"" + (d / "headless.png").string() + "\" > /dev/null"),
              0);
    EXPECT_EQ(differing(d / "window.png", d / "headless.png"), 0)
        << "the window's last frame differs from the headless render";
    const std::string text = rt::test::read_text(d / "log.txt");
    EXPECT_NE(text.find("last pass (4 spp) after "), std::string::npos) << text;
    EXPECT_NE(text.find("s: the first came at "), std::string::npos) << "the percentage says what it is: " << text;
    // Issue 22, item 18: SFML's note on every start under Xvfb is not shown.
    EXPECT_EQ(text.find("Setting vertical sync not supported"), std::string::npos) << text;
}

}  // namespace

TEST(Window, LastPassEqualsTheHeadlessRender) {
    REQUIRE_WINDOW();
    expect_window_equals_headless("default", temp_dir("default"), 110);
}

TEST(Window, ShowsTheSceneGivenOnTheCommandLine) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("scene");
    std::ofstream(d / "green.toml") << "[render]\nbackground = [0.0, 0.6, 0.1]\n[camera]\nposition = [0, 0, -5]\n"
                                       "[materials]\nm = { type = \"diffuse\", albedo = [0.9, 0.1, 0.1] }\n"
                                       "[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n"
                                       "[[light]]\nposition = [0, 0, -5]\nintensity = 20\n";
    expect_window_equals_headless(rt::test::quoted(d / "green.toml"), d, 130);
    int w, h, n;
    unsigned char* p = stbi_load((d / "window.png").string().c_str(), &w, &h, &n, 3);
    ASSERT_NE(p, nullptr);
    EXPECT_GT(p[1], 150);  // corner: the scene's green background
    EXPECT_LT(p[0], 20);
    const long c = 3 * (long(h / 2) * w + w / 2);
    EXPECT_GT(p[c], 150);  // centre: its red sphere
    EXPECT_LT(p[c + 1], 80);
    stbi_image_free(p);
}

// A long render; Escape once the window is up. The program must exit 0 within a second.
TEST(Window, EscapeMidRenderExitsWithinASecond) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("escape");
    const std::string script = app_cmd + " original --structure none --spp 256 > \"" + (d / "log.txt").string() +
                               "\" 2>&1 & pid=$!\n"
                               "w=$(timeout 20 xdotool search --sync --onlyvisible --name raytracer | head -n 1)\n"
                               "[ -n \"$w\" ] || { kill $pid; echo nowindow > \"" +
                               (d / "result.txt").string() +
                               "\"; exit 0; }\n"
                               "for i in $(seq 1200); do xdotool getwindowname $w | grep -q '| whitted |' && break; "
                               "sleep 0.05; done\n"  // rendering
                               "t0=$(date +%s%N)\n"
                               "xdotool mousemove --window $w 20 20 windowfocus --sync $w key Escape\n"
                               "wait $pid; rc=$?\n"
                               "t1=$(date +%s%N)\n"
                               "echo $rc $(( (t1 - t0) / 1000000 )) > \"" +
                               (d / "result.txt").string() + "\"\n";
    ASSERT_EQ(on_display(d, 150, script), 0) << rt::test::read_text(d / "xvfb.txt");
    std::ifstream in(d / "result.txt");
    std::string first;
    long ms = -1;
    in >> first >> ms;
    ASSERT_NE(first, "nowindow") << "the window never appeared";
    EXPECT_EQ(first, "0") << "exit status";
    EXPECT_GE(ms, 0);
    EXPECT_LT(ms, 1000) << "milliseconds from Escape to exit";
}

// S and --exit-when-done --output save the render, not the window: a scene
// larger than the screen (1200 x 900 on a 1024 x 768 display, so the window
// is scaled down) saves 1200 x 900, the same PNG as headless byte for byte.
// Before: the window's own size (and its overlays, letterbox, tile outlines).
TEST(Window, SaveIsTheRenderAtTheScenesSize) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("size");
    // Larger than the screen (1024 x 768), and quick to render: one sphere
    // on a grey background (the default scene took 30 s of CI's sanitizer
    // suite at this size).
    std::ofstream(d / "big.toml") << "[render]\nwidth = 1200\nheight = 900\nspp = 1\nbackground = [0.2, 0.2, 0.2]\n"
                                     "[materials]\nred = { albedo = [0.8, 0.1, 0.1] }\n"
                                     "[camera]\nposition = [0, 0, -5]\nlook_at = [0, 0, 0]\n"
                                     "[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"red\"\n"
                                     "[[light]]\nposition = [2, 3, -4]\nintensity = 30\n";
    const std::string args = "\"" + (d / "big.toml").string() + "\"";
    ASSERT_EQ(on_display(d, 170, app_cmd + " " + args + " --exit-when-done --output window.png > log.txt 2>&1\n"), 0)
        << rt::test::read_text(d / "xvfb.txt") << rt::test::read_text(d / "log.txt");
    ASSERT_EQ(sh(app_cmd + " " + args + " --headless --output \"" + (d / "headless.png").string() + "\" > /dev/null"),
              0);
    int w = 0, h = 0, n = 0;
    ASSERT_TRUE(stbi_info((d / "window.png").string().c_str(), &w, &h, &n));
    EXPECT_EQ(w, 1200);
    EXPECT_EQ(h, 900);
    EXPECT_TRUE(rt::test::read_text(d / "window.png") == rt::test::read_text(d / "headless.png"))
        << "not the headless PNG byte for byte";
}

// S mid-render with the help shown: the file has the scene's size and only
// the render's pixels (a uniform grey background here, or black where no
// sample is done yet): no tile outline, no help box. stdout says how many
// samples it holds.
TEST(Window, SaveMidRenderHasNoOverlays) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("overlay");
    std::ofstream(d / "grey.toml")
        << "[render]\nwidth = 300\nheight = 200\nspp = 65536\nbackground = [0.2, 0.2, 0.2]\n";
    ASSERT_EQ(drive(d, 190, "grey.toml",
                    "titled '| whitted |'\n"
                    "xdotool mousemove --window $w 20 20 windowfocus --sync $w key h\n"
                    "xdotool windowfocus --sync $w key s\n"  // after h: keys are handled in order
                    "saved 1\n"
                    "xdotool windowfocus --sync $w key Escape\n"),
              0);
    expect_no_timeouts(d);
    const std::string log = rt::test::read_text(d / "log.txt");
    EXPECT_NE(log.find("grey-window.png (mid-render: "), std::string::npos) << log;
    int w, h, n;
    unsigned char* p = stbi_load((d / "grey-window.png").string().c_str(), &w, &h, &n, 3);
    ASSERT_NE(p, nullptr) << log;
    EXPECT_EQ(w, 300);
    EXPECT_EQ(h, 200);
    const unsigned char grey = p[0];
    EXPECT_GT(grey, 0);
    long other = 0;
    for (long i = 0; i < long(w) * h * 3; ++i) other += p[i] != grey && p[i] != 0;
    EXPECT_EQ(other, 0) << "pixels that are neither the background nor unrendered: overlays";
    stbi_image_free(p);
}

// C after an orbit puts the scene's camera back: the saved render equals the
// headless one. And the window is centred on the screen (1024 x 768 here).
TEST(Window, CResetsTheCameraAndTheWindowIsCentred) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("reset");
    const std::string args = "default --width 320 --height 180 --spp 1";
    ASSERT_EQ(drive(d, 210, args,
                    "rendered 1\n"
                    "xdotool getwindowgeometry $w > geometry.txt\n"
                    "xdotool mousemove --window $w 100 100 mousedown 1 mousemove --window $w 160 110 mousemove "
                    "--window $w 220 120 mouseup 1\n"
                    "rendered 2\n"  // the full render after the drag
                    "xdotool windowfocus --sync $w key c\n"
                    "rendered 3\n"
                    "xdotool windowfocus --sync $w key s\n"
                    "saved 1\n"
                    "xdotool windowfocus --sync $w key Escape\n"),
              0);
    expect_no_timeouts(d);
    ASSERT_EQ(sh(app_cmd + " " + args + " --headless --output \"" + (d / "headless.png").string() + "\" > /dev/null"),
              0);
    EXPECT_EQ(differing(d / "default-window.png", d / "headless.png"), 0) << "the camera did not return";
    // "Position: X,Y (screen: 0)" and "Geometry: WxH".
    const std::string text = rt::test::read_text(d / "geometry.txt");
    int x = -1, y = -1, w = 0, h = 0;
    const auto p = text.find("Position: "), q = text.find("Geometry: ");
    ASSERT_NE(p, std::string::npos) << text;
    ASSERT_NE(q, std::string::npos) << text;
    std::sscanf(text.c_str() + p, "Position: %d,%d", &x, &y);
    std::sscanf(text.c_str() + q, "Geometry: %dx%d", &w, &h);
    EXPECT_NEAR(x + w / 2, 512, 2) << text;
    EXPECT_NEAR(y + h / 2, 384, 2) << text;
}

// ] and [ double and halve the light samples: the log says how many, and
// the render saved after ] ] [ from 2 is the headless render at 4.
TEST(Window, BracketsChangeTheLightSamples) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("brackets");
    const std::string args = "default --width 96 --height 54 --spp 1";
    ASSERT_EQ(drive(d, 220, args + " --light-samples 2",
                    "rendered 1\n"
                    "xdotool windowfocus --sync $w key bracketright\n"
                    "rendered 2\n"
                    "xdotool windowfocus --sync $w key bracketright\n"
                    "rendered 3\n"
                    "xdotool windowfocus --sync $w key bracketleft\n"
                    "rendered 4\n"
                    "xdotool windowfocus --sync $w key s\n"
                    "saved 1\n"
                    "xdotool windowfocus --sync $w key Escape\n"),
              0);
    expect_no_timeouts(d);
    const std::vector<std::string> r = rendered_lines(d);
    ASSERT_EQ(r.size(), 4u) << rt::test::read_text(d / "log.txt");
    EXPECT_NE(r[0].find("| 2 light samples |"), std::string::npos) << r[0];
    EXPECT_NE(r[2].find("| 8 light samples |"), std::string::npos) << r[2];
    EXPECT_NE(r[3].find("| 4 light samples |"), std::string::npos) << r[3];
    ASSERT_EQ(sh(app_cmd + " " + args + " --light-samples 4 --headless --output \"" + (d / "headless.png").string() +
                 "\" > /dev/null"),
              0);
    EXPECT_EQ(differing(d / "default-window.png", d / "headless.png"), 0);
}

// I switches between Whitted and path tracing: the title names the
// integrator, and the render saved after I is the headless path-traced one.
TEST(Window, ISwitchesTheIntegrator) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("integrator");
    const std::string args = "cornell --width 64 --height 64 --spp 1";
    ASSERT_EQ(drive(d, 220, args,
                    "rendered 1\n"
                    "xdotool getwindowname $w > title1.txt\n"
                    "xdotool windowfocus --sync $w key i\n"
                    "rendered 2\n"
                    "xdotool getwindowname $w > title2.txt\n"
                    "xdotool windowfocus --sync $w key s\n"
                    "saved 1\n"
                    "xdotool windowfocus --sync $w key Escape\n"),
              0);
    expect_no_timeouts(d);
    EXPECT_NE(rt::test::read_text(d / "title1.txt").find("| whitted |"), std::string::npos)
        << rt::test::read_text(d / "title1.txt");
    EXPECT_NE(rt::test::read_text(d / "title2.txt").find("| path |"), std::string::npos)
        << rt::test::read_text(d / "title2.txt");
    ASSERT_EQ(sh(app_cmd + " " + args + " --integrator path --headless --output \"" + (d / "headless.png").string() +
                 "\" > /dev/null"),
              0);
    EXPECT_EQ(differing(d / "cornell-window.png", d / "headless.png"), 0);
}

// Edit, save, see: the window reloads its scene file when it changes (here
// rewritten by a new file renamed over it, as editors save), and a file that
// no longer loads keeps the last good image and shows the located error.
TEST(Window, ReloadsTheSceneFileWhenItChanges) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("reload");
    auto scene = [](const char* rgb) {
        // Appended: "literal" + rgb + "\n" inlined here made GCC 12 warn of a
        // memcpy past the string (a false -Warray-bounds, as in helpers.h).
        std::string s = "[render]\nwidth = 64\nheight = 48\nspp = 1\nbackground = ";
        s.append(rgb).append("\n");
        return s;
    };
    std::ofstream(d / "live.toml") << scene("[0.0, 0.0, 1.0]");
    std::ofstream(d / "green.toml") << scene("[0.0, 1.0, 0.0]");
    std::ofstream(d / "broken.toml") << "[render]\nwidth = -3\n";
    ASSERT_EQ(drive(d, 230, "live.toml",
                    "rendered 1\n"
                    "mv green.toml live.toml\n"  // a new file renamed over the old one
                    "rendered 2\n"
                    "xdotool windowfocus --sync $w key s\n"
                    "saved 1\n"
                    "cp broken.toml live.toml\n"
                    "titled 'error:'\n"
                    "xdotool getwindowname $w > title.txt\n"
                    "xdotool windowfocus --sync $w key Escape\n"),
              0);
    expect_no_timeouts(d);
    int w, h, n;
    unsigned char* p = stbi_load((d / "live-window.png").string().c_str(), &w, &h, &n, 3);
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(p[0], 0);
    EXPECT_EQ(p[1], 255) << "the saved render is not the reloaded (green) scene";
    EXPECT_EQ(p[2], 0);
    stbi_image_free(p);
    const std::string title = rt::test::read_text(d / "title.txt");
    EXPECT_NE(title.find("live.toml:2:9: error: 'width' in [render] must be in [1, 16384], not -3"), std::string::npos)
        << title;
}

// An error before the render window opens (here a bad scene) is shown in a
// window too, for a program started by double-click with no terminal; any
// key closes it and the exit status stays 1.
TEST(Window, StartupErrorIsShownInAWindow) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("startup_error");
    std::ofstream(d / "bad.toml") << "[render]\nwidth = 0\n";
    ASSERT_EQ(drive(d, 250, "bad.toml",
                    "xdotool getwindowname $w > title.txt\n"
                    "xdotool mousemove --window $w 20 20 windowfocus --sync $w key space\n",
                    "wait $pid; echo $? > status.txt\n"),
              0);
    const std::string title = rt::test::read_text(d / "title.txt");
    int status = -1;
    std::istringstream(rt::test::read_text(d / "status.txt")) >> status;
    EXPECT_NE(title.find("raytracer: bad.toml:2:9: error: 'width' in [render] must be in [1, 16384], not 0"),
              std::string::npos)
        << title;
    EXPECT_EQ(status, 1);
}

// + with a progressive sampler goes on from the samples done instead of
// starting again: the log says so, and the render saved after + from 2 spp
// is the headless render at 4 spp, bit for bit.
TEST(Window, PlusContinuesAProgressiveRender) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("plus");
    const std::string args = "default --width 96 --height 54 --sampler sobol";
    ASSERT_EQ(drive(d, 240, args + " --spp 2",
                    "rendered 1\n"
                    "xdotool windowfocus --sync $w key plus\n"
                    "rendered 2\n"
                    "xdotool getwindowname $w > title.txt\n"
                    "xdotool windowfocus --sync $w key s\n"
                    "saved 1\n"
                    "xdotool windowfocus --sync $w key Escape\n"),
              0);
    expect_no_timeouts(d);
    const std::string log = rt::test::read_text(d / "log.txt");
    EXPECT_NE(log.find("continuing from 2 spp to 4 spp"), std::string::npos) << log;
    EXPECT_NE(rt::test::read_text(d / "title.txt").find("| done"), std::string::npos)
        << rt::test::read_text(d / "title.txt");
    const std::vector<std::string> r = rendered_lines(d);
    ASSERT_EQ(r.size(), 2u) << log;
    EXPECT_NE(r[1].find("rendered 4 spp in "), std::string::npos) << r[1];
    EXPECT_NE(r[1].find("| sobol |"), std::string::npos) << r[1];
    ASSERT_EQ(
        sh(app_cmd + " " + args + " --spp 4 --headless --output \"" + (d / "headless.png").string() + "\" > /dev/null"),
        0);
    EXPECT_EQ(differing(d / "default-window.png", d / "headless.png"), 0);
}

// --noise in the window: the same adaptive passes as headless (the saved
// render is the headless one, bit for bit), and the state shows the share
// of pixels converged.
TEST(Window, AdaptiveSamplingAsHeadless) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("noise");
    const std::string args = "cornell --width 64 --height 64 --spp 128 --sampler sobol --light-samples 1 --noise 0.05";
    ASSERT_EQ(drive(d, 250, args,
                    "rendered 1\n"
                    "xdotool getwindowname $w > title.txt\n"
                    "xdotool windowfocus --sync $w key s\n"
                    "saved 1\n"
                    "xdotool windowfocus --sync $w key Escape\n"),
              0);
    expect_no_timeouts(d);
    const std::vector<std::string> r = rendered_lines(d);
    ASSERT_EQ(r.size(), 1u) << rt::test::read_text(d / "log.txt");
    EXPECT_NE(r[0].find("sobol, noise 0.05: "), std::string::npos) << r[0];
    EXPECT_NE(r[0].find("% converged"), std::string::npos) << r[0];
    ASSERT_EQ(sh(app_cmd + " " + args + " --headless --output \"" + (d / "headless.png").string() + "\" > /dev/null"),
              0);
    EXPECT_EQ(differing(d / "cornell-window.png", d / "headless.png"), 0);
}

namespace {

const char* const lit_scene =
    "[render]\nwidth = 48\nheight = 36\nspp = 1\n[camera]\nposition = [0, 0, -5]\n[materials]\nm = {}\n"
    "[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n[[light]]\nposition = [0, 2, -5]\n";

}  // namespace

// Issue 21, item 11: a reload took the window's integrator over the file's,
// though I was never pressed (saving integrator = "path" kept rendering
// Whitted). The file's value wins until the key is pressed; then the key's.
TEST(Window, AReloadTakesTheFilesSettingsUnlessAKeyChoseThem) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("reload_integrator");
    std::ofstream(d / "live.toml") << std::string(lit_scene);
    std::ofstream(d / "path.toml") << std::string(lit_scene).replace(0, 8, "[render]\nintegrator = \"path\"");
    std::ofstream(d / "path2.toml") << std::string(lit_scene).replace(0, 8,
                                                                      "[render]\nintegrator = \"path\"\nseed = 3");
    ASSERT_EQ(drive(d, 260, "live.toml",
                    "rendered 1\n"
                    "xdotool getwindowname $w > title0.txt\n"
                    "mv path.toml live.toml\n"
                    "rendered 2\n"
                    "xdotool getwindowname $w > title1.txt\n"
                    "xdotool windowfocus --sync $w key i\n"
                    "rendered 3\n"
                    "mv path2.toml live.toml\n"
                    "rendered 4\n"
                    "xdotool getwindowname $w > title2.txt\n"
                    "xdotool windowfocus --sync $w key Escape\n"),
              0);
    expect_no_timeouts(d);
    const std::string log = rt::test::read_text(d / "log.txt");
    EXPECT_NE(rt::test::read_text(d / "title0.txt").find("| whitted |"), std::string::npos)
        << rt::test::read_text(d / "title0.txt");
    EXPECT_NE(rt::test::read_text(d / "title1.txt").find("| path |"), std::string::npos)
        << "the file's integrator lost to the window's: " << rt::test::read_text(d / "title1.txt");
    EXPECT_NE(rt::test::read_text(d / "title2.txt").find("| whitted |"), std::string::npos)
        << "I's choice lost to the file: " << rt::test::read_text(d / "title2.txt");
}

#if !defined(__SANITIZE_ADDRESS__)
// Item 2: a reload that the memory check refuses headless killed the window
// (std::bad_alloc escaped, exit 1); now it is refused as at start, and the
// refusal is shown over the last good image. (Under an address-space limit:
// not with AddressSanitizer, which reserves terabytes.)
TEST(Window, AReloadTooBigForMemoryIsRefusedInTheWindow) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("reload_memory");
    std::ofstream(d / "live.toml") << lit_scene;
    std::ofstream(d / "big.toml") << lit_scene
                                  << "[[random_spheres]]\ncount = 100000000\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n"
                                     "radius = 0.001\nmaterial = \"m\"\n";
    const int status = drive(d, 270, "live.toml",
                             "rendered 1\n"
                             "mv big.toml live.toml\n"
                             "titled 'this render needs about'\n"
                             "xdotool windowfocus --sync $w key Escape\n",
                             "wait $pid; echo $? > status.txt\n", "ulimit -v 4000000; ");
    ASSERT_EQ(status, 0);
    expect_no_timeouts(d);
    EXPECT_EQ(rt::test::read_text(d / "status.txt"), "0\n") << rt::test::read_text(d / "log.txt");
}
#endif

// Item 2: a reload loaded and prepared on the window's thread: a slow one
// (millions of spheres, a big mesh) froze the window and Esc went unread
// until it finished. Now it runs beside the window: Esc stops it.
TEST(Window, EscapeStopsASlowReload) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("reload_slow");
    std::ofstream(d / "live.toml") << lit_scene;
    std::ofstream(d / "slow.toml") << lit_scene
                                   << "[[random_spheres]]\ncount = 5000000\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n"
                                      "radius = 0.001\nmaterial = \"m\"\n";
    const int status = drive(d, 280, "live.toml",
                             "rendered 1\n"
                             "mv slow.toml live.toml\n"
                             "logged reloading\n"
                             "xdotool windowfocus --sync $w key Escape\n",
                             "wait $pid; echo $? > status.txt\n");
    ASSERT_EQ(status, 0);
    expect_no_timeouts(d);
    const std::string log = rt::test::read_text(d / "log.txt");
    EXPECT_EQ(rt::test::read_text(d / "status.txt"), "0\n") << log;
    EXPECT_EQ(log.find("reloaded"), std::string::npos) << "the window waited for the reload to finish: " << log;
}

// Item 13: with a display, an error in --merge or --slice opened the
// blocking error window, and a batch job hung. Headless work never opens one.
TEST(Window, BatchWorkNeverOpensAWindow) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("batch");
    std::ostringstream run;
    run << "timeout 60 " + app_cmd +
               " --merge missing.pfm --output m.png; echo $? > merge.txt\n"
               "timeout 60 " +
               app_cmd + " cornell --slice 1/2 --output s.png; echo $? > slice.txt\n";
    ASSERT_EQ(on_display(d, 290, run.str()), 0) << rt::test::read_text(d / "xvfb.txt");
    EXPECT_EQ(rt::test::read_text(d / "merge.txt"), "1\n") << "124: it waited in a window";
    EXPECT_EQ(rt::test::read_text(d / "slice.txt"), "1\n") << "124: it waited in a window";
}

#ifndef _WIN32
// Item 14: --exit-when-done --output exited 0 when the final save failed
// (here a full disk: RLIMIT_FSIZE with SIGXFSZ ignored); headless exits 1.
TEST(Window, AFailedFinalSaveExitsOne) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("save_fails");
    std::ostringstream run;
    run << "(trap '' XFSZ; ulimit -f 40; exec timeout 60 " + app_cmd +
               " original --width 96 --height 96 --spp 1 --spheres 5 --exit-when-done --output x.pfm) > log.txt 2>&1\n"
               "echo $? > status.txt\n";
    ASSERT_EQ(on_display(d, 300, run.str()), 0) << rt::test::read_text(d / "xvfb.txt");
    EXPECT_EQ(rt::test::read_text(d / "status.txt"), "1\n") << rt::test::read_text(d / "log.txt");
    EXPECT_NE(rt::test::read_text(d / "log.txt").find("File too large"), std::string::npos)
        << rt::test::read_text(d / "log.txt");
}
#endif

namespace {

// The window's title once its first render is shown, args on the command
// line (the window then closed with Esc); "" when the drive failed.
std::string title_when_rendered(const fs::path& d, const std::string& args) {
    const int status = drive(d, 310, args,
                             "rendered 1\n"
                             "xdotool getwindowname $w > title.txt\n"
                             "xdotool windowfocus --sync $w key Escape\n");
    EXPECT_EQ(status, 0) << args;
    expect_no_timeouts(d);
    return status == 0 ? rt::test::read_text(d / "title.txt") : std::string();
}

}  // namespace

// Issue 22, item 4: a real title bar cut the 140-character title where the
// progress was. The title is short (scene, integrator, percentage) and the
// rest is in the status strip, H and the log's "rendered" line; "1 light
// sample" in the singular, and no light samples for a scene without area lights.
TEST(Window, TheTitleIsShortAndTheStateIsInTheLog) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("title");
    std::ofstream(d / "point.toml") << lit_scene;
    const std::string title = title_when_rendered(d, "cornell --width 64 --height 64 --spp 2 --light-samples 1");
    EXPECT_EQ(title, "raytracer: cornell | whitted | done\n");
    const std::vector<std::string> r = rendered_lines(d);
    ASSERT_EQ(r.size(), 1u) << rt::test::read_text(d / "log.txt");
    EXPECT_NE(r[0].find(": whitted | 2 spp | 1 light sample | "), std::string::npos) << r[0];
    ASSERT_EQ(drive(d, 310, "point.toml", "rendered 1\nxdotool windowfocus --sync $w key Escape\n"), 0);
    expect_no_timeouts(d);
    const std::vector<std::string> p = rendered_lines(d);
    ASSERT_EQ(p.size(), 1u);
    EXPECT_EQ(p[0].find("light sample"), std::string::npos) << "a scene without area lights: " << p[0];
}

// A budget's choice is in the title (and the status strip) while its
// settings render, and the "rendered" line (as the status) gives the
// estimated error at the samples done.
TEST(Window, TheTitleSaysABudgetChoseTheMethod) {
    REQUIRE_WINDOW();
    for (const std::string budget : {"--error 0.3", "--time 1"}) {
        const fs::path d = temp_dir("budget_title");
        const std::string title = title_when_rendered(d, "cornell --width 64 --height 64 " + budget);
        const std::string kind = budget.substr(0, budget.find(' '));
        EXPECT_NE(title.find(" (chosen for " + kind + ") | done"), std::string::npos) << title;
        EXPECT_NE(rt::test::read_text(d / "log.txt").find("chose "), std::string::npos);
        const std::vector<std::string> r = rendered_lines(d);
        ASSERT_EQ(r.size(), 1u) << rt::test::read_text(d / "log.txt");
        EXPECT_NE(r[0].find(" | estimated error "), std::string::npos) << r[0];
    }
}

// Item 5: S saved into the working directory (wherever the desktop started
// the program). A scene given as a path is saved beside it; one given by
// name (found in the shipped scenes/) in the working directory, as before.
TEST(Window, SSavesBesideTheSceneFile) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("save_beside");
    fs::create_directories(d / "scenes");
    fs::create_directories(d / "elsewhere");
    std::ofstream(d / "scenes" / "mine.toml") << lit_scene;
    ASSERT_EQ(drive(d, 320, rt::test::quoted(d / "scenes" / "mine.toml"),
                    "rendered 1\n"
                    "xdotool windowfocus --sync $w key s\n"
                    "saved 1\n"
                    "xdotool windowfocus --sync $w key Escape\n"),
              0);
    expect_no_timeouts(d);
    const std::string log = rt::test::read_text(d / "log.txt");
    EXPECT_TRUE(fs::exists(d / "scenes" / "mine-window.png")) << log;
    EXPECT_NE(log.find("saved " + (d / "scenes" / "mine-window.png").string() + " ("), std::string::npos) << log;
    EXPECT_NE(log.find("P prints this view's [camera]"), std::string::npos) << log;
}

// Item 8: no way to get an orbited view back into the scene file. P prints
// the [camera] block; the scene with that block renders (headless) what the
// window saved, bit for bit.
TEST(Window, PPrintsTheViewAsACameraBlock) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("camera_block");
    std::ofstream(d / "view.toml") << lit_scene;
    ASSERT_EQ(drive(d, 330, "view.toml",
                    "rendered 1\n"
                    "xdotool mousemove --window $w 10 10 mousedown 1 mousemove --window $w 20 14 mousemove --window $w "
                    "30 18 mouseup 1\n"
                    "rendered 2\n"
                    "xdotool windowfocus --sync $w key p\n"
                    "logged 'look_at = '\n"
                    "xdotool windowfocus --sync $w key s\n"
                    "saved 1\n"
                    "xdotool windowfocus --sync $w key Escape\n"),
              0);
    expect_no_timeouts(d);
    const std::string log = rt::test::read_text(d / "log.txt");
    const auto at = log.find("[camera]\n");
    ASSERT_NE(at, std::string::npos) << log;
    const auto end = log.find("\nsaved ", at);
    ASSERT_NE(end, std::string::npos) << log;
    const std::string block = log.substr(at, end + 1 - at);
    EXPECT_EQ(block.find("position = [0, 0, -5]"), std::string::npos) << "the view did not move: " << block;
    // The scene with its [camera] table replaced by the printed one.
    std::string scene = lit_scene;
    const auto c0 = scene.find("[camera]\n"), c1 = scene.find("[materials]");
    scene.replace(c0, c1 - c0, block);
    std::ofstream(d / "pasted.toml") << scene;
    ASSERT_EQ(sh(app_cmd + " \"" + (d / "pasted.toml").string() + "\" --headless --output \"" +
                 (d / "headless.png").string() + "\" > /dev/null"),
              0);
    EXPECT_EQ(differing(d / "view-window.png", d / "headless.png"), 0) << block;
}

#ifndef _WIN32
// Item 6: a scene error opened the modal error window even from a terminal,
// holding the shell until a key was pressed in it. From a terminal (here
// the pseudo-terminal of script(1)) it exits 1 at once with the message.
TEST(Window, AnErrorFromATerminalOpensNoWindow) {
    REQUIRE_WINDOW();
    if (sh("command -v script > /dev/null 2>&1") != 0) GTEST_SKIP() << "needs script(1) (util-linux)";
    const fs::path d = temp_dir("terminal_error");
    std::ofstream(d / "bad.toml") << "[render]\nwidth = 0\n";
    ASSERT_EQ(on_display(
                  d, 340,
                  "timeout 60 script -qec '" + app_cmd + " bad.toml' /dev/null > log.txt 2>&1; echo $? > status.txt\n"),
              0);
    EXPECT_EQ(rt::test::read_text(d / "status.txt"), "1\n")
        << "124: it waited in a window; " << rt::test::read_text(d / "log.txt");
    EXPECT_NE(rt::test::read_text(d / "log.txt").find("bad.toml:2:9: error: 'width'"), std::string::npos)
        << rt::test::read_text(d / "log.txt");
}
#endif

namespace {

// Pixels of s in rows [y0, y1) that pass test(r, g, b).
template <class Test>
int count(const Shot& s, int y0, int y1, Test test) {
    int n = 0;
    for (int y = std::max(0, y0); y < std::min(s.height, y1); ++y)
        for (int x = 0; x < s.width; ++x) n += test(s.at(x, y)[0], s.at(x, y)[1], s.at(x, y)[2]);
    return n;
}

// The separate bands of rows holding a pixel that passes test: lines of text.
template <class Test>
int bands(const Shot& s, Test test) {
    int n = 0;
    bool in = false;
    for (int y = 0; y < s.height; ++y) {
        const bool has = count(s, y, y + 1, test) > 0;
        n += has && !in;
        in = has;
    }
    return n;
}

// drive() with the steps' `shot NAME` answered: while the steps run, each
// copy of the screen is checked with ready(NAME, shot) and kept (NAME.ok)
// once it passes; a copy that does not pass is set aside as NAME.last.xwd
// (what read_shot reads if none passes) and the step copies the screen again.
template <class Ready>
int drive_shots(const fs::path& d, int display, const std::string& args, const std::string& steps, Ready ready) {
    std::atomic<bool> done{false};
    int rc = 0;
    std::thread run([&] {
        rc = drive(d, display, args, steps, "wait $pid\n", "", true);
        done = true;
    });
    while (!done) {
        for (const auto& e : fs::directory_iterator(d)) {
            const std::string file = e.path().filename().string();
            if (file.size() <= 4 || file.compare(file.size() - 4, 4, ".xwd") != 0 ||
                file.find(".last.") != std::string::npos)
                continue;
            const std::string name = file.substr(0, file.size() - 4);
            if (fs::exists(d / (name + ".ok"))) continue;
            if (ready(name, read_shot(d, name))) {
                std::ofstream(d / (name + ".ok")) << "ready\n";
            } else {
                std::error_code ec;
                fs::rename(d / file, d / (name + ".last.xwd"), ec);
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a poll's interval, not a wait for a state
    }
    run.join();
    return rc;
}

}  // namespace

// Items 4 and 5, on the screen: the status strip along the bottom (dark,
// with light text) over a grey scene, and after S a message in the window
// (pale green text) that was not there before.
TEST(Window, TheStripAndTheSaveMessageAreOnTheScreen) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("strip");
    std::ofstream(d / "grey.toml")
        << "[render]\nwidth = 400\nheight = 300\nspp = 65536\nbackground = [0.2, 0.2, 0.2]\n";
    auto dark = [](int r, int g, int b) { return r < 40 && g < 40 && b < 40; };
    auto light = [](int r, int g, int b) { return r > 180 && g > 180 && b > 180; };
    auto green = [](int r, int g, int b) { return g > 150 && g > r + 25 && g > b + 25; };
    // A copy is taken once it shows what the step waits for: the strip's
    // text before S, the message after it.
    auto ready = [&](const std::string& name, const Shot& s) {
        if (s.width == 0) return false;
        if (name == "before") return count(s, s.height - 20, s.height, light) > 20;
        return count(s, 0, s.height, green) > 20;
    };
    ASSERT_EQ(drive_shots(d, 350, "grey.toml",
                          "titled '| whitted |'\n"
                          "xdotool mousemove --window $w 390 10\n"
                          "shot before\n"
                          "xdotool windowfocus --sync $w key s\n"
                          "saved 1\n"
                          "shot after\n"
                          "xdotool windowfocus --sync $w key Escape\n",
                          ready),
              0);
    expect_no_timeouts(d);
    const Shot before = read_shot(d, "before"), after = read_shot(d, "after");
    ASSERT_GT(before.width, 0) << rt::test::read_text(d / "before.geometry");
    ASSERT_EQ(after.width, before.width);
    const int h = before.height;
    // The strip: the bottom 20 rows mostly dark, with text in them; the scene's grey above.
    EXPECT_GT(count(before, h - 20, h, dark), before.width * 20 / 2);
    EXPECT_GT(count(before, h - 20, h, light), 20) << "no text in the status strip";
    EXPECT_EQ(count(before, h / 2, h / 2 + 1, dark), 0) << "the scene's grey is not above the strip";
    EXPECT_EQ(count(before, 0, h, green), 0);
    EXPECT_GT(count(after, 0, h, green), 20) << "no message after S";
}

// Item 7: in a 400-pixel window the reload error stopped mid-message at the
// window's edge. It wraps: its red text takes several lines.
TEST(Window, TheReloadErrorWrapsToTheWindow) {
    REQUIRE_WINDOW();
    const fs::path d = temp_dir("wrap");
    std::ofstream(d / "live.toml") << "[render]\nwidth = 400\nheight = 300\nspp = 1\nbackground = [0.2, 0.2, 0.2]\n";
    std::ofstream(d / "broken.toml") << "[render]\nwidht = 400\n";
    auto red = [](int r, int g, int b) { return r > 180 && g < 150 && b < 140; };
    // A copy is taken once the error's red text is on the screen.
    auto ready = [&](const std::string&, const Shot& s) { return s.width > 0 && count(s, 0, s.height, red) > 20; };
    ASSERT_EQ(drive_shots(d, 360, "live.toml",
                          "rendered 1\n"
                          "xdotool mousemove --window $w 390 10\n"
                          "cp broken.toml live.toml\n"
                          "titled 'error:'\n"
                          "shot error\n"
                          "xdotool windowfocus --sync $w key Escape\n",
                          ready),
              0);
    expect_no_timeouts(d);
    const Shot s = read_shot(d, "error");
    ASSERT_GT(s.width, 0) << rt::test::read_text(d / "error.geometry");
    EXPECT_GE(bands(s, red), 3) << "the error is not wrapped: " << rt::test::read_text(d / "log.txt");
}
