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

// The m x k grid of n samples: m = floor(sqrt(n)), k = ceil(n / m).
struct Grid {
    std::uint32_t m = 1, k = 1;
    explicit Grid(std::uint32_t n) {
        while ((m + 1) * (m + 1) <= n) ++m;
        k = (n + m - 1) / m;
    }
};

inline glm::vec2 cmj_sample(std::uint32_t s, std::uint32_t n, std::uint32_t pattern) {
    const Grid g(n);
    const std::uint32_t m = g.m, k = g.k;
    s = detail::permute(s, n, pattern * 0x51633e2du);
    const std::uint32_t sx = detail::permute(s % m, m, pattern * 0x68bc21ebu);
    const std::uint32_t sy = detail::permute(s / m, k, pattern * 0x02e5be93u);
    const float jx = detail::randfloat(s, pattern * 0x967a889bu);
    const float jy = detail::randfloat(s, pattern * 0x368cc8b7u);
    // x = (s % m + (sy + jx) / k) / m and y = (s / m + (sx + jy) / m) / k.
    return {in_stratum((s % m) * k + sy, jx, m * k), in_stratum((s / m) * m + sx, jy, m * k)};
}

// The random stream of a path: stream identifies the pixel and the branches
// taken to this point (mirror, refraction), not the camera sample, which is
// `sample`; light samples are stratified across a pixel's samples with it.
struct PathKey {
    std::uint64_t stream = 0;
    std::uint32_t sample = 0;
    PathKey branch(std::uint64_t which) const { return {hash(stream, which), sample}; }
};

// Light samples, stratified at two levels (nested jittering): light sample
// j of n at camera sample s of S (a pixel's samples). The light's unit square
// has an m x k grid of cells for the n samples of one shading point (m =
// floor(sqrt(n)), k = ceil(n / m), as cmj_sample), each cell an a x b grid
// of sub-cells for the S samples of the pixel (a = floor(sqrt(S)), b =
// ceil(S / a)). Sample j takes its own cell (n = m k: every cell once); within
// it camera sample s takes its own sub-cell (a permutation per cell; S = a b:
// every sub-cell once), jittered. So each shading point's n points are
// stratified, and a pixel's S n points together are stratified on the fine
// grid: one shadow ray per shading point at 16 samples per pixel gives 16
// stratified light samples per pixel. key: the pixel, the branches taken and
// the light, never the sample (that is s).
struct LightGrid {
    std::uint32_t n, S;  // light samples per shading point, camera samples per pixel
    Grid cells, subs;    // m x k cells, a x b sub-cells
    LightGrid(std::uint32_t n, std::uint32_t S) : n(n), S(S), cells(n), subs(S) {}
};

// g once per shading point (not per sample).
inline glm::vec2 light_sample(const LightGrid& g, std::uint32_t j, std::uint32_t s, std::uint64_t key) {
    const std::uint32_t n = g.n, S = g.S, m = g.cells.m, k = g.cells.k, a = g.subs.m, b = g.subs.k;
    const auto p = std::uint32_t(key), q = std::uint32_t(key >> 32);
    const std::uint32_t cell = n == m * k ? j : detail::permute(j, m * k, p * 0x51633e2du);
    const std::uint32_t sub = S == 1 ? 0 : detail::permute(s, a * b, (q ^ (cell * 0x9e3779b9u)) * 0x68bc21ebu);
    const std::uint64_t h = mix64(key ^ (std::uint64_t(j) << 32 | s) * 0x94d049bb133111ebull);
    return {in_stratum((cell % m) * a + sub % a, to_unit_float(h), m * a),
            in_stratum((cell / m) * b + sub / a, to_unit_float(h << 24), k * b)};
}

}  // namespace rt
