#pragma once
// Counter-based randomness: every number is a pure function of (seed, pixel,
// sample, dimension), so an image does not depend on thread count or tile order.
#include <cmath>
#include <cstdint>

#include <glm/vec2.hpp>

namespace rt {

// SplitMix64's finaliser: a bijective 64-bit mix with full avalanche.
inline std::uint64_t mix64(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

inline std::uint64_t hash(std::uint64_t a, std::uint64_t b) { return mix64(a ^ mix64(b + 0x9e3779b97f4a7c15ull)); }

// Uniform in [0, 1), 24 random bits.
inline float to_unit_float(std::uint64_t bits) { return float(bits >> 40) * 0x1p-24f; }

// Kensler's correlated multi-jittered sampling ("Correlated Multi-Jittered
// Sampling", Pixar Technical Memo 13-01): sample s of n in the unit square on
// an m x k grid, m = floor(sqrt(n)), k = ceil(n / m). Each sample has its own
// grid cell and its own 1-D stratum of width 1 / (m k) in x and in y: for
// n = m k (squares, and n = m (m + 1)) every stratum holds exactly one
// sample, otherwise at most one. `pattern` decorrelates pixels.
namespace detail {
inline std::uint32_t permute(std::uint32_t i, std::uint32_t l, std::uint32_t p) {
    std::uint32_t w = l - 1;
    w |= w >> 1; w |= w >> 2; w |= w >> 4; w |= w >> 8; w |= w >> 16;
    do {
        i ^= p; i *= 0xe170893du; i ^= p >> 16; i ^= (i & w) >> 4;
        i ^= p >> 8; i *= 0x0929eb3fu; i ^= p >> 23; i ^= (i & w) >> 1;
        i *= 1u | p >> 27; i *= 0x6935fa69u; i ^= (i & w) >> 11; i *= 0x74dcb303u;
        i ^= (i & w) >> 2; i *= 0x9e501cc3u; i ^= (i & w) >> 2; i *= 0xc860a3dfu;
        i &= w; i ^= i >> 5;
    } while (i >= l);
    return (i + p) % l;
}
inline float randfloat(std::uint32_t i, std::uint32_t p) {
    i ^= p; i ^= i >> 17; i ^= i >> 10; i *= 0xb36534e5u; i ^= i >> 12; i ^= i >> 21;
    i *= 0x93fc4795u; i ^= 0xdf6e307fu; i ^= i >> 17; i *= 1u | p >> 18;
    return float(i >> 8) * 0x1p-24f;
}
}  // namespace detail

// (a + j) / strata as a float inside stratum a, [a, a + 1) / strata, for j in
// [0, 1): in float, a + j rounds up to a + 1 once a passes 2^(24 - bits of j)
// (seen at n = 256 and 1024), so the sum runs in double, and a result rounded
// across either edge of the stratum steps one float back inside.
inline float in_stratum(std::uint32_t a, float j, std::uint32_t strata) {
    float f = float((double(a) + double(j)) / double(strata));
    if (double(f) * strata >= double(a) + 1.0) f = std::nextafter(f, 0.0f);
    if (double(f) * strata < double(a)) f = std::nextafter(f, 1.0f);  // j ~ 0 rounded below the lower edge
    return f;
}

inline glm::vec2 cmj_sample(std::uint32_t s, std::uint32_t n, std::uint32_t pattern) {
    std::uint32_t m = 1;
    while ((m + 1) * (m + 1) <= n) ++m;  // m = floor(sqrt(n))
    const std::uint32_t k = (n + m - 1) / m;
    s = detail::permute(s, n, pattern * 0x51633e2du);
    const std::uint32_t sx = detail::permute(s % m, m, pattern * 0x68bc21ebu);
    const std::uint32_t sy = detail::permute(s / m, k, pattern * 0x02e5be93u);
    const float jx = detail::randfloat(s, pattern * 0x967a889bu);
    const float jy = detail::randfloat(s, pattern * 0x368cc8b7u);
    // x = (s % m + (sy + jx) / k) / m and y = (s / m + (sx + jy) / m) / k.
    return {in_stratum((s % m) * k + sy, jx, m * k), in_stratum((s / m) * m + sx, jy, m * k)};
}

// Multi-jittered sampling (Chiu, Shirley and Wang, "Multi-Jittered
// Sampling", Graphics Gems IV) of a whole set at once, for light samples:
// the n points of one pattern in out[0, n), on the grid of cmj_sample and
// with its two properties (own cell of the m x k grid, own 1-D stratum of
// 1 / (m k) in x and y: exactly one each for n = m k), but every column and
// row permuted on its own (Kensler's CMJ shares one permutation). Over a
// smooth integrand its error falls as n^-1 or faster, CMJ's as n^-0.8
// (measured at n = 256..16384, f = sin(x) exp(y), 128 patterns: 1.0e-5
// against 1.2e-4 at 16384). The permutations are drawn once per set
// (Fisher-Yates), about 100 instructions a point where per-point hashed
// permutations took 320. n <= max_pattern.
inline constexpr std::uint32_t max_pattern = 4096;

inline void mj_pattern(std::uint32_t n, std::uint64_t seed, glm::vec2* out) {
    std::uint32_t m = 1;
    while ((m + 1) * (m + 1) <= n) ++m;
    const std::uint32_t k = (n + m - 1) / m, cells = m * k;
    // Random 32-bit numbers, two per SplitMix64 step.
    std::uint64_t state = seed, bits = 0;
    bool half = false;
    auto next = [&] {
        half = !half;
        if (half) bits = mix64(state += 0x9e3779b97f4a7c15ull);
        return half ? std::uint32_t(bits >> 32) : std::uint32_t(bits);
    };
    auto below = [&](std::uint32_t bound) { return std::uint32_t((std::uint64_t(next()) * bound) >> 32); };
    constexpr std::uint32_t most_cells = max_pattern + 64;  // m k < n + m
    std::uint16_t cell_x[most_cells], cell_y[most_cells];  // the substratum of cell (c, r) = c + m r
    // Each column c: a permutation of the rows' x substrata; each row r: of the columns' y substrata.
    for (std::uint32_t c = 0; c < m; ++c)
        for (std::uint32_t r = 0; r < k; ++r) {
            const std::uint32_t j = below(r + 1);
            cell_x[c + m * r] = cell_x[c + m * j];
            cell_x[c + m * j] = std::uint16_t(r);
        }
    for (std::uint32_t r = 0; r < k; ++r)
        for (std::uint32_t c = 0; c < m; ++c) {
            const std::uint32_t j = below(c + 1);
            cell_y[c + m * r] = cell_y[j + m * r];
            cell_y[j + m * r] = std::uint16_t(c);
        }
    // Which n of the m k cells: all, in order, when n = m k (callers sum the
    // whole set); otherwise a random n of them, in random order.
    std::uint16_t order[most_cells];
    for (std::uint32_t i = 0; i < cells; ++i) {
        if (n == cells) {
            order[i] = std::uint16_t(i);
            continue;
        }
        const std::uint32_t j = below(i + 1);
        order[i] = order[j];
        order[j] = std::uint16_t(i);
    }
    for (std::uint32_t i = 0; i < n; ++i) {
        const std::uint32_t cell = order[i], c = cell % m, r = cell / m;
        const std::uint64_t h = mix64(state += 0x9e3779b97f4a7c15ull);
        out[i] = {in_stratum(c * k + cell_x[cell], to_unit_float(h), cells),
                  in_stratum(r * m + cell_y[cell], to_unit_float(h << 24), cells)};
    }
}

}  // namespace rt
