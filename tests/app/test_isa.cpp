// The copies of the program for each instruction set (app/isa.h): each one
// the CPU runs gives the golden images' exact bits, one it cannot run is
// refused before it starts, and --version and --stats name the one running.
#include <bit>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "helpers.h"
#include "io/image_file.h"
#include "isa.h"
#include "process.h"

namespace fs = std::filesystem;
using namespace rt;
using namespace rt::test;

namespace {

// tests/golden/bits.txt's hash for a scene.
std::string golden_bits(const std::string& scene) {
    std::ifstream bits(source_path("tests/golden/bits.txt"));
    for (std::string name, hex; bits >> name >> hex;)
        if (name == scene) return hex;
    return "";
}

// FNV-1a over the linear floats' bytes, top row first: what
// Golden.MatchesTheStoredImage computes in-process.
std::string fnv_bits(const Image& image) {
    std::uint64_t v = 0xcbf29ce484222325ull;
    for (const glm::vec3& px : image.pixels)
        for (int c = 0; c < 3; ++c) {
            const auto u = std::bit_cast<std::uint32_t>(px[c]);
            for (int byte = 0; byte < 4; ++byte) v = (v ^ ((u >> (8 * byte)) & 0xffu)) * 0x100000001b3ull;
        }
    char got[17];
    std::snprintf(got, sizeof got, "%016llx", static_cast<unsigned long long>(v));
    return got;
}

// The copies this build holds: RT_ISA_LIST ("sse2, avx2, avx512"), or an
// RT_NATIVE build's one copy, named by the flags this file shares with it.
bool built(const std::string& isa) {
    const std::string list = RT_ISA_LIST;
    if (list.find("RT_NATIVE") != std::string::npos) return isa == app::isa_names[int(app::compiled_isa())];
    return list.find(isa) != std::string::npos;
}
const std::string baseline = app::isa_names[int(app::compiled_isa())];  // sse2, unless RT_NATIVE

}  // namespace

class IsaGolden : public ::testing::TestWithParam<const char*> {};

TEST_P(IsaGolden, EveryCopyThisCpuRunsGivesTheGoldenBits) {
    const std::string scene = GetParam();
    const fs::path d = temp_dir();
    int ran = 0;
    for (int i = 0; i < app::isa_count; ++i) {
        const std::string isa = app::isa_names[i];
        if (!built(isa) || !app::cpu_has(app::Isa(i))) continue;
        const fs::path out = d / (isa + ".pfm");
        const Result r =
            run(scene + " --isa " + isa + " --width 96 --height 72 --spp 4 --headless -o \"" + out.string() + "\"", d);
        ASSERT_EQ(r.status, 0) << isa << ": " << r.err;
        EXPECT_EQ(fnv_bits(read_pfm(out.string())), golden_bits(scene)) << isa << " copy, scene " << scene;
        ++ran;
    }
    EXPECT_GE(ran, 1);  // the baseline copy always
}

INSTANTIATE_TEST_SUITE_P(Scenes, IsaGolden, ::testing::Values("default", "original", "original-next", "cornell"));

TEST(Isa, ACopyTheCpuCannotRunIsRefusedBeforeItStarts) {
    const fs::path d = temp_dir();
    for (int i = 0; i < app::isa_count; ++i) {
        const std::string isa = app::isa_names[i];
        if (!built(isa) || app::cpu_has(app::Isa(i))) continue;
        const Result r =
            run("--isa " + isa + " --headless --width 8 --height 8 -o \"" + (d / "x.png").string() + "\"", d);
        EXPECT_EQ(r.status, 1) << isa;
        EXPECT_NE(r.err.find("this CPU cannot run it"), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(d / "x.png"));
        const Result e = run("--version", d, "RT_ISA=" + isa + " ");
        EXPECT_EQ(e.status, 1);
        EXPECT_NE(e.err.find("error: RT_ISA " + isa + ": this CPU cannot run it"), std::string::npos) << e.err;
    }
    for (int i = 0; i < app::isa_count; ++i) {
        const std::string isa = app::isa_names[i];
        if (built(isa)) continue;  // an RT_NATIVE build holds one copy
        const Result r = run("--isa " + isa + " --version", d);
        EXPECT_EQ(r.status, 1);
        EXPECT_NE(r.err.find("this build has no " + isa + " copy"), std::string::npos) << r.err;
    }
    const Result u = run("--isa avx3 --version", d);
    EXPECT_EQ(u.status, 1);
    EXPECT_NE(u.err.find("unknown instruction set; choose sse2, avx2 or avx512"), std::string::npos) << u.err;
}

TEST(Isa, VersionAndStatsNameTheCopyAndHowItWasChosen) {
    const fs::path d = temp_dir();
    const Result v = run("--isa " + baseline + " --version", d);
    EXPECT_EQ(v.status, 0);
    EXPECT_NE(v.out.find("instruction set " + baseline + " (from --isa); this binary holds " + RT_ISA_LIST),
              std::string::npos)
        << v.out;
    const Result e = run("--version", d, "RT_ISA=" + baseline + " ");
    EXPECT_NE(e.out.find("instruction set " + baseline + " (from RT_ISA)"), std::string::npos) << e.out;
    // --isa wins over RT_ISA; --stats names the copy in its threads line and raw line.
    const Result s =
        run("--isa=" + baseline + " --stats --headless --width 8 --height 8 -o \"" + (d / "x.png").string() + "\"", d,
            "RT_ISA=avx3 ");
    EXPECT_EQ(s.status, 0) << s.err;
    EXPECT_NE(s.out.find("(" + baseline + " (from --isa), denormals"), std::string::npos) << s.out;
    EXPECT_NE(s.out.find(" isa=" + baseline + " "), std::string::npos) << s.out;
    // Without a request: the widest copy the CPU runs.
    std::string widest = baseline;
    for (int i = 0; i < app::isa_count; ++i)
        if (built(app::isa_names[i]) && app::cpu_has(app::Isa(i))) widest = app::isa_names[i];
    const Result w = run("--version", d);
    EXPECT_NE(w.out.find("instruction set " + widest + " (the widest copy this CPU runs)"), std::string::npos) << w.out;
}
