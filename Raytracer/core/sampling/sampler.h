#pragma once
// Counter-based randomness: every number is a pure function of (seed, pixel,
// sample, dimension), so an image does not depend on thread count or tile order.
#include <cmath>
#include <cstdint>

#include <glm/vec2.hpp>

namespace rt {

// How a pixel's samples and its light samples are placed. Each is seeded
// per pixel, so images stay bit-identical across threads.
enum class SamplerKind : std::uint8_t {
    Random,      // independent uniform samples
    Stratified,  // jittered: one sample in each cell of an m x k grid
    Cmj,         // Kensler's correlated multi-jittered sampling, nested light samples (the default)
    Sobol,       // Owen-scrambled, shuffled Sobol' (0,2)-sequence (Burley 2020)
};

// Any prefix of the samples is as well placed as the whole: samples
// already taken stay valid when more are asked for (the window's +).
constexpr bool progressive(SamplerKind k) { return k == SamplerKind::Random || k == SamplerKind::Sobol; }

// SplitMix64's finaliser: a bijective 64-bit mix with full avalanche.
constexpr std::uint64_t mix64(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

// hash(a, b) = mix64(a ^ hash_inner(b)): a caller with few b tabulates the inner half.
constexpr std::uint64_t hash_inner(std::uint64_t b) { return mix64(b + 0x9e3779b97f4a7c15ull); }
constexpr std::uint64_t hash(std::uint64_t a, std::uint64_t b) { return mix64(a ^ hash_inner(b)); }

// Uniform in [0, 1), 24 random bits.
inline float to_unit_float(std::uint64_t bits) { return float(bits >> 40) * 0x1p-24f; }

namespace detail {
// The smallest 2^j - 1 >= l - 1: the mask of permute()'s cycle walk.
inline std::uint32_t permute_mask(std::uint32_t l) {
    std::uint32_t w = l - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    return w;
}
// Kensler's cycle walk: a pseudo-random permutation of [0, l) applied to
// i < l, before permute()'s final offset. w = permute_mask(l).
inline std::uint32_t walk(std::uint32_t i, std::uint32_t l, std::uint32_t w, std::uint32_t p) {
    do {
        i ^= p;
        i *= 0xe170893du;
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i *= 0x0929eb3fu;
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i *= 1u | p >> 27;
        i *= 0x6935fa69u;
        i ^= (i & w) >> 11;
        i *= 0x74dcb303u;
        i ^= (i & w) >> 2;
        i *= 0x9e501cc3u;
        i ^= (i & w) >> 2;
        i *= 0xc860a3dfu;
        i &= w;
        i ^= i >> 5;
    } while (i >= l);
    return i;
}
inline std::uint32_t permute(std::uint32_t i, std::uint32_t l, std::uint32_t p) {
    return (walk(i, l, permute_mask(l), p) + p) % l;
}
constexpr std::uint32_t reverse_bits(std::uint32_t x) {
    x = (x << 16) | (x >> 16);
    x = ((x & 0x00ff00ffu) << 8) | ((x & 0xff00ff00u) >> 8);
    x = ((x & 0x0f0f0f0fu) << 4) | ((x & 0xf0f0f0f0u) >> 4);
    x = ((x & 0x33333333u) << 2) | ((x & 0xccccccccu) >> 2);
    return ((x & 0x55555555u) << 1) | ((x & 0xaaaaaaaau) >> 1);
}
// Owen scrambling of a 32-bit fraction by a hash (Burley, "Practical
// Hash-based Owen Scrambling", JCGT 9(4), 2020, after Laine and Karras):
// each bit flipped by a function of the bits above it, so every dyadic
// interval maps onto one of its own size. owen_core works on the reversed
// bits (the highest bit of the fraction is bit 0), so a caller holding them
// reversed skips the two reversals.
constexpr std::uint32_t owen_core(std::uint32_t x, std::uint32_t seed) {
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}
constexpr std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed) {
    return reverse_bits(owen_core(reverse_bits(x), seed));
}
// Sobol's second dimension as a 32-bit fraction (the first is the bit
// reversal of i): bit k of i adds column v_k, v_0 = 2^31, v_{k+1} = v_k ^ (v_k >> 1).
constexpr std::uint32_t sobol_y(std::uint32_t i) {
    std::uint32_t r = 0;
    for (std::uint32_t v = 1u << 31; i; i >>= 1, v ^= v >> 1)
        if (i & 1u) r ^= v;
    return r;
}
// reverse_bits(sobol_y(i)) a byte of i at a time: table b holds the XOR of
// the reversed columns of byte b's set bits (4 KiB, made at compile time).
// The same bits as the loop, without its branch per bit of i.
struct SobolYTables {
    std::uint32_t t[4][256];
};
constexpr SobolYTables make_sobol_y_tables() {
    SobolYTables m{};
    for (std::uint32_t b = 0; b < 4; ++b)
        for (std::uint32_t byte = 0; byte < 256; ++byte) m.t[b][byte] = reverse_bits(sobol_y(byte << (8 * b)));
    return m;
}
inline constexpr SobolYTables sobol_y_tables = make_sobol_y_tables();
inline std::uint32_t sobol_y_reversed(std::uint32_t i) {
    const auto& t = sobol_y_tables.t;
    return t[0][i & 255u] ^ t[1][(i >> 8) & 255u] ^ t[2][(i >> 16) & 255u] ^ t[3][i >> 24];
}
inline float randfloat(std::uint32_t i, std::uint32_t p) {
    i ^= p;
    i ^= i >> 17;
    i ^= i >> 10;
    i *= 0xb36534e5u;
    i ^= i >> 12;
    i ^= i >> 21;
    i *= 0x93fc4795u;
    i ^= 0xdf6e307fu;
    i ^= i >> 17;
    i *= 1u | p >> 18;
    return float(i >> 8) * 0x1p-24f;
}
}  // namespace detail

// (a + j) / strata as a float inside stratum a, [a, a + 1) / strata, for j in
// [0, 1): in float, a + j rounds up to a + 1 once a passes 2^(24 - bits of j)
// (seen at n = 256 and 1024), so the sum runs in double, and a result rounded
// across either edge of the stratum steps one float back inside.
inline float in_stratum(std::uint32_t a, float j, std::uint32_t strata) {
    float f = float((double(a) + double(j)) / double(strata));
    if (double(f) * strata >= double(a) + 1.0) [[unlikely]]
        f = std::nextafter(f, 0.0f);
    if (double(f) * strata < double(a)) [[unlikely]]
        f = std::nextafter(f, 1.0f);  // j ~ 0 rounded below the lower edge
    return f;
}

namespace detail {
// Two uniform floats in [0, 1) from one 64-bit hash (24 bits each).
inline glm::vec2 uniform2(std::uint64_t h) { return {to_unit_float(h), to_unit_float(h << 24)}; }
// A point jittered by h inside cell `cell` (row-major) of an m x k grid.
inline glm::vec2 jittered(std::uint32_t cell, std::uint32_t m, std::uint32_t k, std::uint64_t h) {
    return {in_stratum(cell % m, to_unit_float(h), m), in_stratum(cell / m, to_unit_float(h << 24), k)};
}
}  // namespace detail

// The m x k grid of n samples: m = floor(sqrt(n)), k = ceil(n / m).
struct Grid {
    std::uint32_t m = 1, k = 1;
    explicit Grid(std::uint32_t n) {
        while ((m + 1) * (m + 1) <= n) ++m;
        k = (n + m - 1) / m;
    }
};

// Kensler's correlated multi-jittered sampling ("Correlated Multi-Jittered
// Sampling", Pixar Technical Memo 13-01): sample s of n in the unit square on
// an m x k grid, m = floor(sqrt(n)), k = ceil(n / m). Each sample has its own
// grid cell and its own 1-D stratum of width 1 / (m k) in x and in y: for
// n = m k (squares, and n = m (m + 1)) every stratum holds exactly one
// sample, otherwise at most one. `pattern` decorrelates pixels.
// One change from the memo: the sample index is permuted over all m k cells,
// not over [0, n), so when n < m k the cells left empty differ from pixel to
// pixel. Permuted over [0, n), the last cells of the grid are empty in every
// pixel, and that part of each pixel is never sampled (n = 32: 3 of 35 cells;
// Sampler.EverySamplerIsUniform). For n = m k nothing changes.
//
// CmjPattern: the n samples of one pattern, cmj_sample(s, n, pattern) for s in [0, n),
// with what depends only on n and the pattern (the grid, the permutations'
// masks and keys) computed once: a pixel builds one and draws its samples.
class CmjPattern {
public:
    CmjPattern(std::uint32_t n, std::uint32_t pattern)
        : m_(Grid(n).m),
          k_(Grid(n).k),
          inv_m_((std::uint64_t(1) << 32) / m_ + ((std::uint64_t(1) << 32) % m_ != 0)),
          s_(m_ * k_, pattern * 0x51633e2du),
          x_(m_, pattern * 0x68bc21ebu),
          y_(k_, pattern * 0x02e5be93u),
          pjx_(pattern * 0x967a889bu),
          pjy_(pattern * 0x368cc8b7u) {}

    glm::vec2 operator()(std::uint32_t s) const {
        s = s_(s);
        // s / m by multiplication: floor(s ceil(2^32 / m) / 2^32) is exact
        // for s, m <= 2^16 (the error s / 2^32 stays below 1 / m).
        const auto row = std::uint32_t((std::uint64_t(s) * inv_m_) >> 32), col = s - row * m_;
        const std::uint32_t sx = tabulated_ ? xt_[col] : x_(col), sy = tabulated_ ? yt_[row] : y_(row);
        const float jx = detail::randfloat(s, pjx_);
        const float jy = detail::randfloat(s, pjy_);
        // x = (s % m + (sy + jx) / k) / m and y = (s / m + (sx + jy) / m) / k.
        return {in_stratum(col * k_ + sy, jx, m_ * k_), in_stratum(row * m_ + sx, jy, m_ * k_)};
    }

    // The x and y permutations tabulated (m + k walks once instead of two
    // per sample), when both fit and the caller draws at least m + k samples:
    // the same values, so the same samples.
    void tabulate(std::uint32_t samples) {
        if (samples < m_ + k_ || m_ > table_size || k_ > table_size) return;
        for (std::uint32_t i = 0; i < m_; ++i) xt_[i] = std::uint16_t(x_(i));
        for (std::uint32_t i = 0; i < k_; ++i) yt_[i] = std::uint16_t(y_(i));
        tabulated_ = true;
    }

private:
    static constexpr std::uint32_t table_size = 32;  // m, k <= 32: up to 1024 samples
    // detail::permute(i, l, p) with its mask and p % l computed once: the
    // final (i + p) % l as one compare (i < l), unless i + p wraps.
    struct Permutation {
        std::uint32_t l, w, p, p_mod_l;
        Permutation(std::uint32_t l, std::uint32_t p) : l(l), w(detail::permute_mask(l)), p(p), p_mod_l(p % l) {}
        std::uint32_t operator()(std::uint32_t i) const {
            i = detail::walk(i, l, w, p);
            if (i + p < p) [[unlikely]]
                return (i + p) % l;  // wrapped around 2^32
            const std::uint32_t r = i + p_mod_l;
            return r >= l ? r - l : r;
        }
    };
    std::uint32_t m_, k_;
    std::uint64_t inv_m_;  // ceil(2^32 / m)
    Permutation s_, x_, y_;
    std::uint32_t pjx_, pjy_;
    bool tabulated_ = false;
    std::uint16_t xt_[table_size], yt_[table_size];  // x_(i), y_(i) once tabulated
};

inline glm::vec2 cmj_sample(std::uint32_t s, std::uint32_t n, std::uint32_t pattern) {
    return CmjPattern(n, pattern)(s);
}

// Point i of the 2-D Sobol' (0,2)-sequence, shuffled and scrambled as Burley
// 2020 does: the index Owen-scrambled (a different order per seed, so two
// dimensions drawn with different seeds are not correlated) and each
// coordinate Owen-scrambled. Every prefix of 2^j points has one point in each
// of the 2^j cells of any dyadic grid of that size (1 x 2^j, ..., 2^j x 1).
inline glm::vec2 sobol_sample(std::uint32_t i, std::uint32_t seed) {
    const std::uint32_t index = detail::owen_scramble(i, seed * 0x9e3779b9u + 0x7f4a7c15u);
    // x = owen_scramble(reverse_bits(index)), y = owen_scramble(sobol_y(index)),
    // each without the reversals that cancel.
    const std::uint32_t x = detail::reverse_bits(detail::owen_core(index, seed * 0x2c1b3c6du + 0x297a2d39u));
    const std::uint32_t y =
        detail::reverse_bits(detail::owen_core(detail::sobol_y_reversed(index), seed * 0x85ebca6bu + 0xc2b2ae35u));
    return {float(x >> 8) * 0x1p-24f, float(y >> 8) * 0x1p-24f};
}

// Sample s of n of one pixel's 2-D film pattern in the unit square, for each
// kind; `pattern` (the pixel's hash) decorrelates pixels. draws: how many
// samples the caller takes (CMJ then tabulates its permutations: same values).
class PixelSampler {
public:
    PixelSampler(SamplerKind kind, std::uint32_t n, std::uint64_t pattern, std::uint32_t draws = 1)
        : kind_(kind),
          pattern_(pattern),
          grid_(kind == SamplerKind::Stratified ? n : 1),
          cmj_(kind == SamplerKind::Cmj ? n : 1, std::uint32_t(pattern)) {
        if (kind == SamplerKind::Cmj) cmj_.tabulate(draws);
        full_ = n == grid_.m * grid_.k;
    }

    glm::vec2 operator()(std::uint32_t s) const {
        if (kind_ == SamplerKind::Cmj) return cmj_(s);
        if (kind_ == SamplerKind::Sobol) return sobol_sample(s, std::uint32_t(pattern_ >> 32));
        const std::uint64_t h = mix64(pattern_ ^ (std::uint64_t(s) + 1) * 0xd6e8feb86659fd93ull);
        if (kind_ == SamplerKind::Random) return detail::uniform2(h);
        // Stratified: n of the m k cells, all of them when n = m k, else n chosen per pixel.
        const std::uint32_t cell = full_ ? s : detail::permute(s, grid_.m * grid_.k, std::uint32_t(pattern_ >> 32));
        return detail::jittered(cell, grid_.m, grid_.k, h);
    }

private:
    SamplerKind kind_;
    bool full_ = true;  // stratified: n fills the grid
    std::uint64_t pattern_;
    Grid grid_;
    CmjPattern cmj_;
};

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
//
// The other samplers place light samples as they place film samples, one
// pattern per light and path (key): random, independent; stratified, sample
// j in its own cell of the m x k grid (n of the cells chosen per key when n
// < m k), jittered, with no nesting across camera samples; Sobol', point s n
// + j of the sequence, so a pixel's S n samples are a prefix of it and stay
// well placed as S grows (progressive).
struct LightGrid {
    std::uint32_t n, S;  // light samples per shading point, camera samples per pixel
    Grid cells, subs;    // m x k cells, a x b sub-cells
    SamplerKind kind = SamplerKind::Cmj;
    LightGrid(std::uint32_t n, std::uint32_t S, SamplerKind kind = SamplerKind::Cmj)
        : n(n), S(S), cells(n), subs(S), kind(kind) {}
};

// g once per shading point (not per sample).
inline glm::vec2 light_sample(const LightGrid& g, std::uint32_t j, std::uint32_t s, std::uint64_t key) {
    const std::uint32_t n = g.n, S = g.S, m = g.cells.m, k = g.cells.k, a = g.subs.m, b = g.subs.k;
    const auto p = std::uint32_t(key), q = std::uint32_t(key >> 32);
    if (g.kind == SamplerKind::Sobol) [[unlikely]]
        return sobol_sample(s * n + j, p ^ q);
    const std::uint64_t h = mix64(key ^ (std::uint64_t(j) << 32 | s) * 0x94d049bb133111ebull);
    if (g.kind == SamplerKind::Random) [[unlikely]]
        return detail::uniform2(h);
    const std::uint32_t cell = n == m * k ? j : detail::permute(j, m * k, p * 0x51633e2du);
    if (g.kind == SamplerKind::Stratified) [[unlikely]]
        return detail::jittered(cell, m, k, h);
    const std::uint32_t sub = S == 1 ? 0 : detail::permute(s, a * b, (q ^ (cell * 0x9e3779b9u)) * 0x68bc21ebu);
    return {in_stratum((cell % m) * a + sub % a, to_unit_float(h), m * a),
            in_stratum((cell / m) * b + sub / a, to_unit_float(h << 24), k * b)};
}

}  // namespace rt
