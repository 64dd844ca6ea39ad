// math/simd.h: every width computes lane by lane what one lane computes.
// N = 8 and 3 are the portable primary template (no specialisation), N = 4
// is SSE on x86-64; each is checked against N = 1 on values that include
// NaN, infinities, signed zeros and denormals.
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "math/simd.h"

using namespace rt;

namespace {

const std::vector<float> values = {0.0f,
                                   -0.0f,
                                   1.0f,
                                   -2.5f,
                                   3.75f,
                                   1e-40f,  // denormal
                                   std::numeric_limits<float>::infinity(),
                                   -std::numeric_limits<float>::infinity(),
                                   std::numeric_limits<float>::quiet_NaN(),
                                   1e30f,
                                   7.0f};

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <int N>
void check_against_one_lane() {
    const int n = int(values.size());
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            // Lane k holds values[(i + k) % n] and values[(j + 2k) % n].
            auto a_of = [&](int k) { return values[std::size_t((i + k) % n)]; };
            auto b_of = [&](int k) { return values[std::size_t((j + 2 * k) % n)]; };
            const Float<N> a = Float<N>::from(a_of), b = Float<N>::from(b_of);
            const Float<N> sum = a + b, diff = a - b, prod = a * b, quot = a / b, lo = min(a, b), hi = max(a, b);
            const Float<N> root = sqrt(a);
            const Mask<N> less = a < b, greater_equal = a >= b;
            const Float<N> picked = select(less, a, b);
            for (int k = 0; k < N; ++k) {
                const Float<1> x = a_of(k), y = b_of(k);
                SCOPED_TRACE(::testing::Message() << "N " << N << ", lane " << k << ": " << x.v << ", " << y.v);
                EXPECT_TRUE(same_bits(sum.lane(k), (x + y).v));
                EXPECT_TRUE(same_bits(diff.lane(k), (x - y).v));
                EXPECT_TRUE(same_bits(prod.lane(k), (x * y).v));
                EXPECT_TRUE(same_bits(quot.lane(k), (x / y).v));
                EXPECT_TRUE(same_bits(lo.lane(k), min(x, y).v));
                EXPECT_TRUE(same_bits(hi.lane(k), max(x, y).v));
                EXPECT_TRUE(same_bits(root.lane(k), sqrt(x).v));
                EXPECT_EQ((less.bits() >> k) & 1u, (x < y).bits());
                EXPECT_EQ((greater_equal.bits() >> k) & 1u, (x >= y).bits());
                EXPECT_TRUE(same_bits(picked.lane(k), select(x < y, x, y).v));
            }
        }
}

}  // namespace

TEST(Simd, EveryWidthComputesWhatOneLaneComputes) {
    check_against_one_lane<1>();
    check_against_one_lane<3>();
    check_against_one_lane<4>();
    check_against_one_lane<8>();
}

// x86's rule at every width: a NaN in either operand of min or max gives
// the second operand (the slab test relies on it, math/aabb.h).
TEST(Simd, MinAndMaxGiveTheSecondOperandForNaN) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(min(Float<1>(nan), Float<1>(2.0f)).v, 2.0f);
    EXPECT_TRUE(std::isnan(min(Float<1>(2.0f), Float<1>(nan)).v));
    EXPECT_EQ(min(Float<4>(nan), Float<4>(2.0f)).lane(3), 2.0f);
    EXPECT_TRUE(std::isnan(max(Float<4>(2.0f), Float<4>(nan)).lane(0)));
    EXPECT_EQ(max(Float<8>(nan), Float<8>(-1.0f)).lane(7), -1.0f);
}

// What the BVH builder uses: loads, masks from a rule, truncation, shuffles.
TEST(Simd, LoadMaskTruncateAndShuffle) {
    const float p[8] = {1.5f, -2.5f, 3.9f, 0.25f, 5.0f, 6.0f, 7.0f, 8.0f};
    const Float<4> v = Float<4>::load(p);
    const Float<8> w = Float<8>::load(p);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(v.lane(k), p[k]);
    for (int k = 0; k < 8; ++k) EXPECT_EQ(w.lane(k), p[k]);
    EXPECT_EQ(Mask<4>::from([](int k) { return k < 3; }).bits(), 7u);
    EXPECT_EQ(Mask<8>::from([](int k) { return k % 2 == 1; }).bits(), 0xaau);
    EXPECT_EQ(Mask<1>::from([](int) { return true; }).bits(), 1u);
    int out[8];
    truncate(v, out);
    EXPECT_EQ(out[0], 1);
    EXPECT_EQ(out[1], -2);
    EXPECT_EQ(out[2], 3);
    EXPECT_EQ(out[3], 0);
    truncate(w, out);
    EXPECT_EQ(out[7], 8);
    const Float<4> s = shuffle<1, 2, 3, 0>(v);
    EXPECT_EQ(s.lane(0), p[1]);
    EXPECT_EQ(s.lane(2), p[3]);
    EXPECT_EQ(s.lane(3), p[0]);
}
