// Image files and output files: our PNG writer read back by stb and zlib,
// PFM round trips, the tone curve; a failed, interrupted or impossible write keeps the old file,
// leaves no temporary file and says why; the program checks its output before
// it renders, and exits with 128 + the signal when one stops it.
#include <atomic>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <stb_image.h>
#include <zlib.h>

#include "base/error.h"
#include "helpers.h"
#include "io/atomic_file.h"
#include "io/image_file.h"
#include "io/scene_loader.h"
#include "scene/memory_estimate.h"

#ifndef _WIN32
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <csignal>
#endif

namespace fs = std::filesystem;
using namespace rt;

namespace {

fs::path output_dir() { return test::fresh_dir("rt_output_"); }

std::vector<std::string> names_in(const fs::path& d) {
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(d)) v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
}

Image noise(int w, int h) {
    Image img(w, h);
    std::uint32_t x = 1;
    for (glm::vec3& p : img.pixels)
        for (int c = 0; c < 3; ++c) p[c] = float((x = x * 1664525u + 1013904223u) >> 8) * 0x1p-24f;
    return img;
}

std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace

#ifndef _WIN32
// A full disk, made real with RLIMIT_FSIZE in a child process (writes past
// the limit fail with EFBIG once SIGXFSZ is ignored). The limit falls inside
// the last buffer of the file: before, stb ignored failed writes and the
// PFM's ofstream lost its last buffer at close; the truncated temporary file
// was renamed over the good one with exit 0.
TEST(Output, FullDiskKeepsTheOldFileAndSaysWhy) {
    for (const char* ext : {".pfm", ".png"}) {
        const fs::path d = output_dir();
        const fs::path target = d / (std::string("image") + ext);
        std::ofstream(target) << "the old image";
        const Image img = noise(96, 64);
        // The size of a complete file, to put the limit 100 bytes before its end.
        const fs::path probe = d / (std::string("probe") + ext);
        write_image(probe.string(), img, {});
        const auto size = fs::file_size(probe);
        fs::remove(probe);
        ASSERT_GT(size, 4096u);
        const pid_t pid = fork();
        ASSERT_GE(pid, 0);
        if (pid == 0) {
            std::signal(SIGXFSZ, SIG_IGN);
            const rlimit lim{rlim_t(size - 100), rlim_t(size - 100)};
            setrlimit(RLIMIT_FSIZE, &lim);
            const std::string e = error_of([&] { write_image(target.string(), img, {}); });
            const bool ok = e.find(target.string() + ": error: cannot write the file: " + std::strerror(EFBIG)) !=
                            std::string::npos;
            if (!ok) std::fprintf(stderr, "said: %s\n", e.c_str());
            _exit(ok ? 0 : 1);
        }
        int status = 0;
        waitpid(pid, &status, 0);
        ASSERT_TRUE(WIFEXITED(status)) << ext;
        EXPECT_EQ(WEXITSTATUS(status), 0) << ext << ": no error, or not the system's reason";
        EXPECT_EQ(test::read_text(target), "the old image") << ext;
        EXPECT_EQ(names_in(d), std::vector<std::string>{target.filename().string()})
            << ext << ": a temporary file was left";
    }
}
#endif

// The cancel flag (raised by a signal) stops a write between chunks: no new
// file, the old one kept, no temporary file.
TEST(Output, CancelledWriteLeavesTheOldFile) {
    const fs::path d = output_dir();
    const fs::path target = d / "image.pfm";
    std::ofstream(target) << "old";
    std::atomic<bool> cancel{true};
    EXPECT_THROW(write_image(target.string(), noise(64, 64), {}, &cancel), Cancelled);
    EXPECT_EQ(test::read_text(target), "old");
    EXPECT_EQ(names_in(d), std::vector<std::string>{"image.pfm"});
    cancel = false;
    write_image(target.string(), noise(64, 64), {}, &cancel);
    EXPECT_EQ(read_pfm(target.string()).width, 64);
}

// Temporary names are short and fixed-length: a target name of 255 bytes (the
// longest most file systems take) is written. Before, the temporary name was
// the target's plus up to 14 bytes, so names of 242 to 255 bytes failed.
TEST(Output, EveryLegalNameCanBeWritten) {
    const fs::path d = output_dir();
    const std::string name = std::string(251, 'n') + ".pfm";
    ASSERT_EQ(name.size(), 255u);
    write_image((d / name).string(), noise(4, 4), {});
    EXPECT_EQ(read_pfm((d / name).string()).width, 4);
    EXPECT_EQ(names_in(d), std::vector<std::string>{name});
}

// check_writable says, before any render, why an output cannot be written.
TEST(Output, CheckWritableSaysWhyNot) {
    const fs::path d = output_dir();
    std::ofstream(d / "file") << "x";
    fs::create_directories(d / "folder.png");
    struct Case {
        fs::path target;
        std::string words;
    } cases[] = {
        {d / "missing" / "x.png", "the folder " + (d / "missing").string() + " does not exist"},
        {d / "file" / "x.png", (d / "file").string() + " is a file, not a folder"},
        {d / "file" / "sub" / "x.png", (d / "file").string() + " is a file, not a folder"},
        {d / "folder.png", "is a folder, not a file"},
        {d / (std::string(252, 'n') + ".png"), std::string("cannot create the file: ") + std::strerror(ENAMETOOLONG)},
#ifdef __linux__
        {"/proc/x.png", "cannot create a file in /proc: the folder does not accept new files"},
#endif
    };
    for (const Case& c : cases) {
        const std::string e = error_of([&] { check_writable(c.target.string()); });
        EXPECT_NE(e.find(c.words), std::string::npos) << c.target << " said: " << e;
    }
#ifndef _WIN32
    if (geteuid() != 0) {  // root writes into read-only folders
        fs::create_directories(d / "ro");
        fs::permissions(d / "ro", fs::perms::owner_read | fs::perms::owner_exec);
        const std::string e = error_of([&] { check_writable((d / "ro" / "x.png").string()); });
        EXPECT_NE(e.find(std::strerror(EACCES)), std::string::npos) << e;
        fs::permissions(d / "ro", fs::perms::owner_all);
    }
#endif
    // A writable target, existing or not: nothing is left behind, nothing changed.
    check_writable((d / "new.png").string());
    check_writable((d / "file").string());
    EXPECT_EQ(test::read_text(d / "file"), "x");
    EXPECT_EQ(names_in(d), (std::vector<std::string>{"file", "folder.png"}));
}

// The memory check: the estimate grows with spheres and pixels, and a render
// over the limit is refused with what it needs and what to lower.
TEST(Memory, EstimateAndRefusal) {
    test::Loaded s = parse_scene(
        "[materials]\nm = {}\n[[random_spheres]]\ncount = 100000000\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n"
        "radius = 0.1\nmaterial = \"m\"\n[render]\nwidth = 16384\nheight = 16384\n",
        "big.toml");
    const MemoryEstimate e = estimate_memory(s, s.render, false);
    EXPECT_EQ(e.objects, 100000000u);
    EXPECT_GE(e.scene, 100000000ull * 100);
    EXPECT_GE(e.image, 16384ull * 16384 * 24);  // the sums and the image, 12 bytes a pixel each
    try {
        check_memory(e, {4ull << 30, "under a test limit"}, "big.toml");
        FAIL() << "no error";
    } catch (const InputError& err) {
        const std::string m = err.what();
        EXPECT_NE(m.find("big.toml: error: this render needs about " + format_bytes(e.total())), std::string::npos)
            << m;
        EXPECT_NE(m.find("more than this process has left: 4.0 GB under a test limit"), std::string::npos) << m;
        EXPECT_NE(m.find("Lower --spheres"), std::string::npos) << m;
    }
    EXPECT_NO_THROW(check_memory(e, {e.total(), "exactly enough"}, "big.toml"));
    const MemoryLimit here = memory_limit();
    EXPECT_GT(here.bytes, 0u);
    EXPECT_NE(here.source, "(no limit)") << "physical memory always limits";
}

// Our PNG writer (Sub filter, zlib parts deflated in parallel and joined):
// stb's decoder reads back exactly encode_channel() of every channel, for
// sizes from one pixel to images of several parts (and part boundaries at
// odd rows), with values covering every byte from 0 to 255, NaN and
// infinity included.
TEST(ImageFiles, PngRoundTripsEveryByte) {
    const std::filesystem::path d = std::filesystem::temp_directory_path() / "rt_png_test";
    std::filesystem::create_directories(d);
    const ToneMap tm{1.0f, 1.0f};  // linear: value v / 255 encodes to byte v
    int sizes[][2] = {{1, 1}, {2, 1}, {1, 2}, {3, 5}, {17, 129}, {640, 257}, {1000, 1000}};
    for (auto [w, h] : sizes) {
        Image img(w, h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c) img.at(x, y)[c] = float((x * 7 + y * 13 + c * 101) % 258) / 255.0f;
        img.at(0, 0) = {NAN, INFINITY, -1.0f};
        const std::string path = (d / "t.png").string();
        write_image(path, img, tm);
        int iw = 0, ih = 0, n = 0;
        unsigned char* p = stbi_load(path.c_str(), &iw, &ih, &n, 3);
        ASSERT_NE(p, nullptr) << w << " x " << h << ": " << stbi_failure_reason();
        ASSERT_EQ(iw, w);
        ASSERT_EQ(ih, h);
        int wrong = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c)
                    wrong += p[(std::size_t(y) * w + x) * 3 + c] != encode_channel(img.at(x, y)[c], tm);
        stbi_image_free(p);
        EXPECT_EQ(wrong, 0) << w << " x " << h;
        // stb skips the checksums; zlib checks them: the IDAT stream's Adler-32
        // (combined from the parts) and every chunk's CRC.
        std::ifstream f(path, std::ios::binary);
        const std::vector<unsigned char> png((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        std::size_t at = 8;
        bool inflated = false;
        while (at + 12 <= png.size()) {
            const std::size_t len = std::size_t(png[at]) << 24 | std::size_t(png[at + 1]) << 16 |
                                    std::size_t(png[at + 2]) << 8 | png[at + 3];
            ASSERT_LE(at + 12 + len, png.size());
            const unsigned char* type = &png[at + 4];
            const uLong crc = crc32(crc32(0L, Z_NULL, 0), type, uInt(len + 4));
            const uLong stored = uLong(png[at + 8 + len]) << 24 | uLong(png[at + 9 + len]) << 16 |
                                 uLong(png[at + 10 + len]) << 8 | png[at + 11 + len];
            EXPECT_EQ(crc, stored) << std::string(reinterpret_cast<const char*>(type), 4);
            if (std::memcmp(type, "IDAT", 4) == 0) {
                std::vector<unsigned char> raw(std::size_t(h) * (std::size_t(w) * 3 + 1));
                uLongf n = uLongf(raw.size());
                EXPECT_EQ(uncompress(raw.data(), &n, type + 4, uLong(len)), Z_OK) << w << " x " << h;
                EXPECT_EQ(n, raw.size());
                inflated = true;
            }
            at += 12 + len;
        }
        EXPECT_TRUE(inflated);
    }
    std::filesystem::remove_all(d);
}

// A write that fails (here: the target is a folder, so the rename fails)
// throws InputError naming the target and leaves no temporary file behind.
TEST(ImageFiles, FailedWriteLeavesNothingBehind) {
    const std::filesystem::path d = std::filesystem::temp_directory_path() / "rt_image_write_test";
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d / "taken.png");
    Image img(4, 3);
    try {
        write_image((d / "taken.png").string(), img, {});
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.loc().file, (d / "taken.png").string());
    }
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(d)) files += e.is_regular_file();
    EXPECT_EQ(files, 0);
    // And a good write round-trips through PFM exactly.
    img.at(1, 2) = {0.25f, 1e-3f, 7.5f};
    write_image((d / "ok.pfm").string(), img, {});
    const Image back = read_pfm((d / "ok.pfm").string());
    EXPECT_TRUE(test::same_bits(img, back));
    std::filesystem::remove_all(d);
}

TEST(ImageFiles, ToneCurveIsTheOriginals) {
    const ToneMap tm{2.0f, 2.2f};
    EXPECT_EQ(encode_channel(0.0f, tm), 0);
    EXPECT_EQ(encode_channel(-1.0f, tm), 0);
    EXPECT_EQ(encode_channel(std::nanf(""), tm), 0);
    EXPECT_EQ(encode_channel(std::pow(2.0f, 2.2f), tm), 255);  // the encoded white point
    EXPECT_EQ(encode_channel(1e9f, tm), 255);
    // L = 0.0455 encodes to 31, as a wall pixel of the original's N = 0 image.
    EXPECT_EQ(encode_channel(0.0455f, tm), 31);
}

// OpenEXR (io/exr.h): float channels keep every bit of every float (NaN
// payloads, infinities, denormals, -0 included); half channels hold the
// nearest half of each value (ties to the even one; past 65520 infinity),
// checked against the two halves on either side; the image reads back the
// right way up; a file that is not EXR, or too large, is refused by name.
#if RT_HAVE_OPENEXR
namespace {

// A half's value from its bits (IEEE 754 binary16), in double.
double half_value(std::uint16_t h) {
    const int e = (h >> 10) & 31, m = h & 1023;
    const double s = (h & 0x8000) ? -1.0 : 1.0;
    if (e == 31) return m ? NAN : s * INFINITY;
    return s * (e ? std::ldexp(1024 + m, e - 25) : std::ldexp(m, -24));
}

// The nearest half of x by search over every finite half: the reference.
double nearest_half(float x) {
    double best = half_value(0x7c00), gap = INFINITY;  // beyond the largest half's reach: infinity
    std::uint16_t best_bits = 0x7c00;
    for (std::uint32_t b = 0; b < 0x7c00; ++b) {
        const double v = half_value(std::uint16_t(b)) * (x < 0 ? -1 : 1);
        const double d = std::fabs(v - double(x));
        if (d < gap || (d == gap && (b & 1) == 0 && (best_bits & 1))) {
            gap = d;
            best = v;
            best_bits = std::uint16_t(b);
        }
    }
    // Past 65504 + half its last step (65520) the value rounds to infinity.
    if (std::fabs(double(x)) >= 65520.0) return x < 0 ? -INFINITY : INFINITY;
    return best;
}

}  // namespace

TEST(ImageFiles, ExrFloatKeepsEveryBit) {
    const fs::path d = output_dir();
    Image img(37, 23);
    std::uint32_t x = 7;
    for (glm::vec3& p : img.pixels)
        for (int c = 0; c < 3; ++c) p[c] = std::bit_cast<float>(x = x * 1664525u + 1013904223u);
    const float special[] = {0.0f,
                             -0.0f,
                             INFINITY,
                             -INFINITY,
                             0x1p-149f,
                             -0x1p-130f,
                             3.4e38f,
                             std::bit_cast<float>(0x7fc01234u),
                             std::bit_cast<float>(0xffa00001u)};
    for (std::size_t i = 0; i < std::size(special); ++i) img.pixels[i] = glm::vec3(special[i]);
    img.at(36, 22) = {1.0f, 2.0f, 3.0f};  // the last pixel: bottom right
    write_image((d / "a.exr").string(), img, {}, nullptr, 0, ExrPixel::Float);
    const Image back = read_linear_image((d / "a.exr").string());
    ASSERT_EQ(back.width, 37);
    ASSERT_EQ(back.height, 23);
    EXPECT_EQ(std::memcmp(back.pixels.data(), img.pixels.data(), img.pixels.size() * sizeof(glm::vec3)), 0);
    EXPECT_EQ(back.at(36, 22), glm::vec3(1.0f, 2.0f, 3.0f));
    EXPECT_EQ(names_in(d), std::vector<std::string>{"a.exr"});
}

TEST(ImageFiles, ExrHalfIsTheNearestHalf) {
    const fs::path d = output_dir();
    std::vector<float> values = {0.0f,     1.0f,     65504.0f,   65519.0f,        65520.0f,          1e6f,
                                 0x1p-24f, 0x1p-25f, 0x1.8p-24f, 1.0f + 0x1p-11f, 1.0f + 0x1.8p-10f, -2.5f,
                                 0.1f,     1e-8f,    -1e-5f};  // ties among them
    std::uint32_t x = 3;
    while (values.size() < 600) {  // spread over the half range's exponents
        x = x * 1664525u + 1013904223u;
        values.push_back(std::ldexp(float(x >> 8) * 0x1p-24f, int(x % 44) - 27) * ((x >> 7) & 1 ? -1.0f : 1.0f));
    }
    Image img(int(values.size()) / 3, 3);
    for (std::size_t i = 0; i < values.size(); ++i) img.pixels[i / 3][int(i % 3)] = values[i];
    write_image((d / "h.exr").string(), img, {}, nullptr, 0, ExrPixel::Half);
    const Image back = read_linear_image((d / "h.exr").string());
    ASSERT_EQ(back.pixels.size(), img.pixels.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
        const double want = nearest_half(values[i]), got = back.pixels[i / 3][int(i % 3)];
        EXPECT_EQ(got, want) << "value " << values[i];
    }
}

TEST(ImageFiles, ExrThatIsNotOneIsRefusedByName) {
    const fs::path d = output_dir();
    std::ofstream(d / "bad.exr") << "not an exr file at all";
    try {
        read_linear_image((d / "bad.exr").string());
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("bad.exr"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("not a readable OpenEXR file"), std::string::npos) << e.what();
    }
    write_image((d / "big.exr").string(), noise(64, 64), {});
    try {
        read_linear_image((d / "big.exr").string(), nullptr, 1000);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("more than this program reads"), std::string::npos) << e.what();
    }
    // A truncated file: the first half of a good one.
    const std::string good = test::read_text(d / "big.exr");
    std::ofstream(d / "cut.exr", std::ios::binary) << good.substr(0, good.size() / 2);
    EXPECT_THROW(read_linear_image((d / "cut.exr").string()), InputError);
}
#endif
