// Every input the fuzzers (or a person) found to crash, replayed as it was
// found, and the seeds they start from: tests/fuzz/regressions/* and
// tests/fuzz/seeds/*.toml through the scene target (each must end in
// InputError or render), tests/fuzz/regressions-merge/* and
// tests/fuzz/seeds/*.slice through the merge target (InputError or a merge).
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "fuzz/fuzz_one.h"
#include "helpers.h"

namespace {

// Runs each file of folder whose name ends in ext (any, when empty) through f; their count.
template <class F>
int replay(const std::string& folder, const std::string& ext, F f) {
    int n = 0;
    const std::filesystem::path dir = rt::test::source_path(folder);
    if (!std::filesystem::exists(dir)) return 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        if ((!ext.empty() && e.path().extension() != ext) || e.path().filename() == ".gitkeep") continue;
        std::ifstream in(e.path(), std::ios::binary);
        std::stringstream text;
        text << in.rdbuf();
        SCOPED_TRACE(e.path().filename().string());
        f(text.str());
        ++n;
    }
    return n;
}

}  // namespace

TEST(FuzzRegressions, EveryKeptInputRunsCleanly) {
    EXPECT_GE(replay("tests/fuzz/regressions", "", rt::fuzz::run_one), 4);
    EXPECT_GE(replay("tests/fuzz/seeds", ".toml", rt::fuzz::run_one), 1);
    replay("tests/fuzz/regressions-merge", "", rt::fuzz::run_merge);
    EXPECT_GE(replay("tests/fuzz/seeds", ".slice", rt::fuzz::run_merge), 2);
}

// The seeds reach what they are for: the mesh seeds' OBJ loads (a fuzzer
// mutating it starts inside the OBJ reader), the material seed's .mtl too, and the one-slice merge seed merges.
TEST(FuzzRegressions, TheSeedsReachTheirReaders) {
    replay("tests/fuzz/seeds", ".toml", [](const std::string& input) {
        bool found = false;
        const auto [text, rest] = rt::fuzz::split(input, "OBJ", found);
        ASSERT_TRUE(found);
        bool has_mtl = false;
        const auto [obj, mtl] = rt::fuzz::split(rest, "MTL", has_mtl);
        rt::fuzz::put_file("fuzz.obj", obj, true);
        rt::fuzz::put_file("fuzz.mtl", mtl, has_mtl);
        const rt::test::Loaded s = rt::parse_scene(text, (rt::fuzz::work_dir() / "fuzz.toml").string());
        EXPECT_EQ(s.meshes().size(), 1u);
        EXPECT_EQ(s.meshes()[0]->triangle_count(), 5u);
        // The material seed reaches the .mtl reader: its three materials beside [materials]' one.
        if (has_mtl) {
            EXPECT_EQ(s.materials.size(), 4u);
        }
    });
    const std::filesystem::path merged = rt::fuzz::work_dir() / "merged.pfm";
    std::filesystem::remove(merged);
    replay("tests/fuzz/seeds", ".slice", [&](const std::string& input) {
        if (input.find("slice 1 1") != std::string::npos) rt::fuzz::run_merge(input);
    });
    EXPECT_TRUE(std::filesystem::exists(merged));
}
