// The CMJ sampler's real property: sample s of n lies in its own 1-D stratum
// of width 1 / (m k) in x and in y, and in its own cell of the m x k grid,
// where m = floor(sqrt(n)) and k = ceil(n / m); for n = m k every stratum holds
// exactly one sample. And a pattern never changes: images depend on it.
#include <bit>
#include <cmath>
#include <set>

#include <random>

#include <gtest/gtest.h>

#include "io/names.h"
#include "sampling/sampler.h"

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
                const auto sx = std::uint64_t(std::floor(double(p.x) * strata)),
                           sy = std::uint64_t(std::floor(double(p.y) * strata));
                const auto cell =
                    std::uint64_t(std::floor(double(p.x) * m)) * k + std::uint64_t(std::floor(double(p.y) * k));
                ASSERT_TRUE(xs.insert(sx).second)
                    << "n " << n << " pattern " << pattern << " s " << s << ": x stratum " << sx << " taken";
                ASSERT_TRUE(ys.insert(sy).second)
                    << "n " << n << " pattern " << pattern << " s " << s << ": y stratum " << sy << " taken";
                ASSERT_TRUE(cells.insert(cell).second)
                    << "n " << n << " pattern " << pattern << " s " << s << ": cell taken";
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
                const auto cell =
                    std::uint64_t(std::floor(double(p.x) * m)) * k + std::uint64_t(std::floor(double(p.y) * k));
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
                        const auto fx = std::uint64_t(std::floor(double(p.x) * m * a)),
                                   fy = std::uint64_t(std::floor(double(p.y) * k * b));
                        ASSERT_TRUE(fine.insert(fx * k * b + fy).second)
                            << "n " << n << " S " << S << " s " << s << " j " << j;
                        ASSERT_TRUE(coarse.insert((fx / a) * k + fy / b).second)
                            << "n " << n << " S " << S << " s " << s << " j " << j;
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
        s = detail::permute(s, m * k, pattern * 0x51633e2du);  // over m k cells, not n: see sampling/sampler.h
        const std::uint32_t sx = detail::permute(s % m, m, pattern * 0x68bc21ebu);
        const std::uint32_t sy = detail::permute(s / m, k, pattern * 0x02e5be93u);
        const float jx = detail::randfloat(s, pattern * 0x967a889bu), jy = detail::randfloat(s, pattern * 0x368cc8b7u);
        return glm::vec2(in_stratum((s % m) * k + sy, jx, m * k), in_stratum((s / m) * m + sx, jy, m * k));
    };
    std::vector<std::uint32_t> patterns;
    for (std::uint32_t i = 0; i < 40; ++i) patterns.push_back(i * 0x9e3779b9u);
    // pattern = (2^32 - 1) / key mod 2^32 gives that permutation the key
    // 2^32 - 1 (keys are odd: Newton's iteration inverts them mod 2^32).
    auto inverse = [](std::uint32_t k) {
        std::uint32_t x = k;
        for (int r = 0; r < 5; ++r) x *= 2u - k * x;
        return x;
    };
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
                ASSERT_EQ(tabulated(s), textbook(s, n, pattern))
                    << "tabulated, n " << n << " pattern " << pattern << " s " << s;
            }
            ASSERT_EQ(fast(n - 1), textbook(n - 1, n, pattern));
        }
    }
}

// --- The four samplers behind --sampler ---------------------------------

namespace {

const char* name_of(SamplerKind k) { return name(k); }
constexpr SamplerKind all_kinds[] = {SamplerKind::Random, SamplerKind::Stratified, SamplerKind::Cmj,
                                     SamplerKind::Sobol};

// Points per cell of a cols x rows grid of the unit square.
std::vector<int> histogram(const std::vector<glm::vec2>& pts, int cols, int rows) {
    std::vector<int> h(std::size_t(cols * rows), 0);
    for (const glm::vec2& p : pts) ++h[std::size_t(int(p.y * float(rows)) * cols + int(p.x * float(cols)))];
    return h;
}

// Every prefix of 2^j points has one point in each cell of every dyadic
// grid of 2^j cells (2^a x 2^(j - a)).
bool prefixes_are_nets(const std::vector<glm::vec2>& pts) {
    for (std::size_t n = 1; n <= pts.size(); n *= 2) {
        const int j = std::countr_zero(n);
        const std::vector<glm::vec2> prefix(pts.begin(), pts.begin() + std::ptrdiff_t(n));
        for (int a = 0; a <= j; ++a)
            for (int c : histogram(prefix, 1 << a, 1 << (j - a)))
                if (c != 1) return false;
    }
    return true;
}

}  // namespace

// Burley's shuffled, scrambled Sobol' points are a (0,2)-sequence: every
// power-of-two prefix is a (0,m,2)-net, for every seed. Independent random
// points are not (the naive sampler clumps): the same check fails on them.
TEST(Sampler, SobolPrefixesAreElementaryNets) {
    for (std::uint64_t pixel : {0ull, 1ull, 0x123456789abcdefull, ~0ull}) {
        const PixelSampler sobol(SamplerKind::Sobol, 1024, hash(7, pixel)),
            random(SamplerKind::Random, 1024, hash(7, pixel));
        std::vector<glm::vec2> s, r;
        for (std::uint32_t i = 0; i < 1024; ++i) {
            s.push_back(sobol(i));
            r.push_back(random(i));
        }
        EXPECT_TRUE(prefixes_are_nets(s)) << "pixel " << pixel;
        EXPECT_FALSE(prefixes_are_nets(r)) << "pixel " << pixel;
    }
    // The light samples' Sobol' points (index s n + j): a pixel's S n samples too.
    const LightGrid g(4, 256, SamplerKind::Sobol);
    std::vector<glm::vec2> pts;
    for (std::uint32_t s = 0; s < 256; ++s)
        for (std::uint32_t j = 0; j < 4; ++j) pts.push_back(light_sample(g, j, s, 0xfeedfacecafebeefull));
    EXPECT_TRUE(prefixes_are_nets(pts));
}

// sobol_sample skips the bit reversals that cancel and reads Sobol's second
// dimension from byte tables: the same bits as the composition it replaces,
// owen_scramble(reverse_bits(index)) and owen_scramble(sobol_y(index)) with
// sobol_y's loop over the bits of the index, for indices of every length.
TEST(Sampler, SobolEqualsTheTextbookComposition) {
    std::mt19937 rng(11);
    for (int k = 0; k < 200000; ++k) {
        const std::uint32_t i = k < 70000 ? std::uint32_t(k) : std::uint32_t(rng()) >> (rng() % 32);
        const std::uint32_t seed = std::uint32_t(rng());
        const std::uint32_t index = detail::owen_scramble(i, seed * 0x9e3779b9u + 0x7f4a7c15u);
        const std::uint32_t x = detail::owen_scramble(detail::reverse_bits(index), seed * 0x2c1b3c6du + 0x297a2d39u);
        const std::uint32_t y = detail::owen_scramble(detail::sobol_y(index), seed * 0x85ebca6bu + 0xc2b2ae35u);
        ASSERT_EQ(detail::sobol_y_reversed(i), detail::reverse_bits(detail::sobol_y(i))) << i;
        ASSERT_EQ(sobol_sample(i, seed), glm::vec2(float(x >> 8) * 0x1p-24f, float(y >> 8) * 0x1p-24f))
            << "index " << i << ", seed " << seed;
    }
}

// Jittered stratification: for n = m k, one sample in each cell of the
// m x k grid; and every sampler keeps every sample inside [0, 1)^2.
TEST(Sampler, StratifiedPutsOneSampleInEachCell) {
    for (std::uint32_t n : {1u, 4u, 6u, 12u, 16u, 20u, 64u}) {
        std::uint32_t m, k;
        grid(n, m, k);
        ASSERT_EQ(m * k, n);
        for (std::uint64_t pixel = 0; pixel < 50; ++pixel) {
            const PixelSampler st(SamplerKind::Stratified, n, hash(3, pixel));
            std::vector<glm::vec2> pts;
            for (std::uint32_t s = 0; s < n; ++s) pts.push_back(st(s));
            for (int c : histogram(pts, int(m), int(k))) ASSERT_EQ(c, 1) << "n " << n << " pixel " << pixel;
        }
    }
}

// Each sampler is unbiased: over many pixels (and patterns), film and light
// samples fill the unit square uniformly, also where n leaves cells of the
// grid empty (stratified and CMJ then choose which per pixel). A bin of
// an 8 x 8 histogram holds N / 64 points, give or take 5 standard deviations.
TEST(Sampler, EverySamplerIsUniform) {
    for (SamplerKind kind : all_kinds)
        for (std::uint32_t n : {1u, 3u, 5u, 8u, 10u}) {
            std::vector<glm::vec2> film, light;
            const LightGrid g(n, 3, kind);
            for (std::uint64_t pixel = 0; pixel < 4000; ++pixel) {
                const PixelSampler ps(kind, n, hash(11, pixel));
                for (std::uint32_t s = 0; s < n; ++s) {
                    film.push_back(ps(s));
                    light.push_back(light_sample(g, s % n, s % 3, hash(13, pixel)));
                }
            }
            for (const auto* pts : {&film, &light}) {
                for (const glm::vec2& p : *pts) {
                    ASSERT_TRUE(p.x >= 0.0f && p.x < 1.0f && p.y >= 0.0f && p.y < 1.0f) << name_of(kind);
                }
                const double expect = double(pts->size()) / 64.0, sd = std::sqrt(expect * (1.0 - 1.0 / 64.0));
                for (int c : histogram(*pts, 8, 8))
                    EXPECT_NEAR(double(c), expect, 5.0 * sd)
                        << name_of(kind) << " n " << n << (pts == &film ? " film" : " light");
            }
        }
}

// Progressive samplers: a sample does not depend on how many the pixel will
// take (spp), nor a light sample on the pixel's camera samples (S), so the
// window's + goes on from the samples done. CMJ's and the stratified grid's
// patterns are built for n and change with it (there + restarts).
TEST(Sampler, ProgressiveSamplersKeepTheirSamplesAsSamplesGrow) {
    for (SamplerKind kind : all_kinds) {
        const PixelSampler few(kind, 8, 0x9abcdefull), many(kind, 1024, 0x9abcdefull);
        const LightGrid g8(4, 8, kind), g1024(4, 1024, kind);
        bool same = true;
        for (std::uint32_t s = 0; s < 8; ++s) {
            same = same && few(s) == many(s);
            for (std::uint32_t j = 0; j < 4; ++j)
                same = same && light_sample(g8, j, s, 77) == light_sample(g1024, j, s, 77);
        }
        EXPECT_EQ(same, progressive(kind)) << name_of(kind);
    }
}
