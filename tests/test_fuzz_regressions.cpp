// Every input the fuzzer (or a person) found to crash, replayed as it was
// found: tests/fuzz/regressions/*.toml must each end in InputError or render.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "fuzz/fuzz_one.h"
#include "helpers.h"

TEST(FuzzRegressions, EveryKeptInputRunsCleanly) {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(rt::test::source_path("tests/fuzz/regressions"))) {
        std::ifstream in(e.path(), std::ios::binary);
        std::stringstream text;
        text << in.rdbuf();
        SCOPED_TRACE(e.path().filename().string());
        rt::fuzz::run_one(text.str());
        ++n;
    }
    EXPECT_GE(n, 4);
}
