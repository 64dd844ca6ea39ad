// Output files: a failed, interrupted or impossible write keeps the old file,
// leaves no temporary file and says why; the program checks its output before
// it renders, and exits with 128 + the signal when one stops it.
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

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

fs::path fresh_dir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const fs::path d = fs::temp_directory_path() / (std::string("rt_output_") + info->name());
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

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
        const fs::path d = fresh_dir();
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
    const fs::path d = fresh_dir();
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
    const fs::path d = fresh_dir();
    const std::string name = std::string(251, 'n') + ".pfm";
    ASSERT_EQ(name.size(), 255u);
    write_image((d / name).string(), noise(4, 4), {});
    EXPECT_EQ(read_pfm((d / name).string()).width, 4);
    EXPECT_EQ(names_in(d), std::vector<std::string>{name});
}

// check_writable says, before any render, why an output cannot be written.
TEST(Output, CheckWritableSaysWhyNot) {
    const fs::path d = fresh_dir();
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
    Scene s = parse_scene(
        "[materials]\nm = {}\n[[random_spheres]]\ncount = 100000000\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n"
        "radius = 0.1\nmaterial = \"m\"\n[render]\nwidth = 16384\nheight = 16384\n",
        "big.toml");
    const MemoryEstimate e = estimate_memory(s, false);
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
