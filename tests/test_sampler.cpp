// The CMJ sampler's real property: sample s of n lies in its own 1-D stratum
// of width 1 / (m k) in x and in y, and in its own cell of the m x k grid,
// where m = floor(sqrt(n)) and k = ceil(n / m); for n = m k every stratum holds
// exactly one sample. And a pattern never changes: images depend on it.
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "sampler.h"

using namespace rt;

namespace {

void grid(std::uint32_t n, std::uint32_t& m, std::uint32_t& k) {
    m = std::uint32_t(std::floor(std::sqrt(double(n))));
    while ((m + 1) * (m + 1) <= n) ++m;
    while (m * m > n) --m;
    k = (n + m - 1) / m;
}

using SampleFn = glm::vec2 (*)(std::uint32_t, std::uint32_t, std::uint32_t);

void check_strata(SampleFn sample) {
    std::vector<std::uint32_t> counts;
    for (std::uint32_t n = 1; n <= 72; ++n) counts.push_back(n);
    for (std::uint32_t n : {100u, 255u, 256u, 257u, 1000u, 1024u, 4096u}) counts.push_back(n);
    for (std::uint32_t n : counts) {
        std::uint32_t m, k;
        grid(n, m, k);
        const std::uint32_t strata = m * k;
        for (std::uint32_t pattern = 0; pattern < 64; ++pattern) {
            std::set<std::uint64_t> xs, ys, cells;
            for (std::uint32_t s = 0; s < n; ++s) {
                const glm::vec2 p = sample(s, n, pattern * 0x9e3779b9u);
                ASSERT_GE(p.x, 0.0f);
                ASSERT_LT(p.x, 1.0f);
                ASSERT_GE(p.y, 0.0f);
                ASSERT_LT(p.y, 1.0f);
                // double(p) * strata is exact: 24 bits times at most 2^13.
                const auto sx = std::uint64_t(std::floor(double(p.x) * strata)), sy = std::uint64_t(std::floor(double(p.y) * strata));
                const auto cell = std::uint64_t(std::floor(double(p.x) * m)) * k + std::uint64_t(std::floor(double(p.y) * k));
                ASSERT_TRUE(xs.insert(sx).second) << "n " << n << " pattern " << pattern << " s " << s << ": x stratum " << sx << " taken";
                ASSERT_TRUE(ys.insert(sy).second) << "n " << n << " pattern " << pattern << " s " << s << ": y stratum " << sy << " taken";
                ASSERT_TRUE(cells.insert(cell).second) << "n " << n << " pattern " << pattern << " s " << s << ": cell taken";
            }
        }
    }
}

}  // namespace

TEST(Sampler, EachSampleHasItsOwnStratumInEveryProjection) { check_strata(cmj_sample); }
TEST(Sampler, MultiJitteredLightSamplesHaveTheSameStrata) {
    check_strata([](std::uint32_t s, std::uint32_t n, std::uint32_t pattern) {
        glm::vec2 u[max_pattern];
        mj_pattern(n, pattern, u);
        return u[s];
    });
}

// Golden values: a change here changes every image (and the golden images).
TEST(Sampler, PatternsAreStable) {
    const glm::vec2 a = cmj_sample(0, 8, 12345u), b = cmj_sample(7, 8, 12345u), c = cmj_sample(100, 1024, 0xdeadbeefu);
    EXPECT_EQ(a, glm::vec2(0x1.5462a6p-2f, 0x1.056622p-1f));
    EXPECT_EQ(b, glm::vec2(0x1.a23cbap-1f, 0x1.5735f4p-1f));
    EXPECT_EQ(c, glm::vec2(0x1.7b0f1ep-2f, 0x1.883d8ap-4f));
}
