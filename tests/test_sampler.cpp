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
// Light samples: with one camera sample per pixel, a shading point's n
// samples have the strata of a jittered m x k grid, one per cell.
TEST(Sampler, LightSamplesTakeOneCellEachPerShadingPoint) {
    for (std::uint32_t n : {1u, 2u, 3u, 4u, 5u, 7u, 9u, 12u, 16u, 30u, 64u, 100u}) {
        std::uint32_t m, k;
        grid(n, m, k);
        for (std::uint64_t key = 0; key < 32; ++key) {
            std::set<std::uint64_t> cells;
            for (std::uint32_t j = 0; j < n; ++j) {
                const glm::vec2 p = light_sample(LightGrid(n, 1), j, 0, mix64(key));
                ASSERT_TRUE(p.x >= 0.0f && p.x < 1.0f && p.y >= 0.0f && p.y < 1.0f);
                const auto cell = std::uint64_t(std::floor(double(p.x) * m)) * k + std::uint64_t(std::floor(double(p.y) * k));
                ASSERT_TRUE(cells.insert(cell).second) << "n " << n << " key " << key << " j " << j;
            }
        }
    }
}

// And over a pixel's S camera samples, the S n points take one sub-cell each
// of the fine (m a) x (k b) grid, while each camera sample's n points still
// take one cell each of the coarse grid.
TEST(Sampler, LightSamplesAreStratifiedOverThePixelsSamples) {
    for (std::uint32_t n : {1u, 2u, 4u, 6u, 9u}) {
        for (std::uint32_t S : {2u, 4u, 5u, 8u, 16u, 20u}) {
            std::uint32_t m, k, a, b;
            grid(n, m, k);
            grid(S, a, b);
            for (std::uint64_t key = 0; key < 16; ++key) {
                std::set<std::uint64_t> fine;
                for (std::uint32_t s = 0; s < S; ++s) {
                    std::set<std::uint64_t> coarse;
                    for (std::uint32_t j = 0; j < n; ++j) {
                        const glm::vec2 p = light_sample(LightGrid(n, S), j, s, mix64(key + 99));
                        const auto fx = std::uint64_t(std::floor(double(p.x) * m * a)), fy = std::uint64_t(std::floor(double(p.y) * k * b));
                        ASSERT_TRUE(fine.insert(fx * k * b + fy).second) << "n " << n << " S " << S << " s " << s << " j " << j;
                        ASSERT_TRUE(coarse.insert((fx / a) * k + fy / b).second) << "n " << n << " S " << S << " s " << s << " j " << j;
                    }
                }
            }
        }
    }
}

// Golden values: a change here changes every image (and the golden images).
TEST(Sampler, PatternsAreStable) {
    const glm::vec2 a = cmj_sample(0, 8, 12345u), b = cmj_sample(7, 8, 12345u), c = cmj_sample(100, 1024, 0xdeadbeefu);
    EXPECT_EQ(a, glm::vec2(0x1.5462a6p-2f, 0x1.056622p-1f));
    EXPECT_EQ(b, glm::vec2(0x1.a23cbap-1f, 0x1.5735f4p-1f));
    EXPECT_EQ(c, glm::vec2(0x1.7b0f1ep-2f, 0x1.883d8ap-4f));
}

// CmjPattern precomputes what depends on n and the pattern and replaces the
// integer divisions by multiplications and compares: it must give Kensler's
// construction exactly, here written out with % and / per sample, for every
// n the options allow at the ends of its range (65536 = the most samples per
// pixel) and for patterns whose permutation keys make i + p wrap around 2^32.
TEST(Sampler, PrecomputedPatternEqualsTheTextbookFormula) {
    auto textbook = [](std::uint32_t s, std::uint32_t n, std::uint32_t pattern) {
        std::uint32_t m, k;
        grid(n, m, k);
        s = detail::permute(s, n, pattern * 0x51633e2du);
        const std::uint32_t sx = detail::permute(s % m, m, pattern * 0x68bc21ebu);
        const std::uint32_t sy = detail::permute(s / m, k, pattern * 0x02e5be93u);
        const float jx = detail::randfloat(s, pattern * 0x967a889bu), jy = detail::randfloat(s, pattern * 0x368cc8b7u);
        return glm::vec2(in_stratum((s % m) * k + sy, jx, m * k), in_stratum((s / m) * m + sx, jy, m * k));
    };
    std::vector<std::uint32_t> patterns;
    for (std::uint32_t i = 0; i < 40; ++i) patterns.push_back(i * 0x9e3779b9u);
    // pattern = (2^32 - 1) / key mod 2^32 gives that permutation the key
    // 2^32 - 1 (keys are odd: Newton's iteration inverts them mod 2^32).
    auto inverse = [](std::uint32_t k) { std::uint32_t x = k; for (int r = 0; r < 5; ++r) x *= 2u - k * x; return x; };
    for (std::uint32_t key : {0x51633e2du, 0x68bc21ebu, 0x02e5be93u}) {
        ASSERT_EQ(key * inverse(key), 1u);
        patterns.push_back(0xffffffffu * inverse(key));
    }
    for (std::uint32_t n : {1u, 2u, 3u, 5u, 8u, 16u, 17u, 63u, 64u, 100u, 1000u, 1024u, 65535u, 65536u}) {
        for (std::uint32_t pattern : patterns) {
            const CmjPattern fast(n, pattern);
            CmjPattern tabulated(n, pattern);
            tabulated.tabulate(n);  // permutations tabulated where m, k <= 32
            const std::uint32_t step = n > 4096 ? 97 : 1;
            for (std::uint32_t s = 0; s < n; s += step) {
                ASSERT_EQ(fast(s), textbook(s, n, pattern)) << "n " << n << " pattern " << pattern << " s " << s;
                ASSERT_EQ(tabulated(s), textbook(s, n, pattern)) << "tabulated, n " << n << " pattern " << pattern << " s " << s;
            }
            ASSERT_EQ(fast(n - 1), textbook(n - 1, n, pattern));
        }
    }
}
