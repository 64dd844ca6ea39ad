#pragma once
// Width-generic floats, in the style of Embree's vfloat<N> and Mitsuba 3's
// Float type parameter: a kernel written once over Float<N>, Mask<N> and
// Vec3<N> is one ray at N = 1, a packet of N rays at N = 4 or 8, or one ray
// against N boxes (bvh/wide.h). Each
// operation is the IEEE one lane by lane (no fused multiply-add, no
// approximate reciprocal), so lane k of a packet computes bit for bit what
// N = 1 computes for ray k: the packet tests prove it (Aggregate.PacketsEqualSingleRays,
// Camera.APacketEqualsOneAtATime). N = 4 is SSE where the CPU has it
// (every x86-64), N = 8 is AVX in the copies compiled for AVX2 and AVX-512
// (app/isa.h), and the portable loop of the primary template serves any
// other N; each is a specialisation of the same three types, not a new
// kernel. (16 lanes of AVX-512 are not written: the avx512 copy runs 8.)
//
// min and max have one NaN rule at every width, x86's MINPS / MAXPS:
// min(a, b) = a < b ? a : b and max(a, b) = a > b ? a : b, so a NaN in
// either operand gives b. The slab test depends on it (math/aabb.h).
#include <cmath>
#include <cstdint>

#include <glm/vec3.hpp>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#include <xmmintrin.h>
#define RT_SSE 1
#else
#define RT_SSE 0
#endif
#if defined(__AVX2__)
#include <immintrin.h>
#define RT_AVX 1
#else
#define RT_AVX 0
#endif

namespace rt {

// The packet width of this copy of the program (app/isa.h): the lanes of
// one vector register of floats, 8 where the copy is compiled for AVX2 (and
// for AVX-512, which runs the same 8 lanes), else 4. Camera rays and
// shadow rays travel in packets of this many; the answers do not depend on it.
inline constexpr int packet_width = RT_AVX ? 8 : 4;

// N lanes of float and of bool: the portable form (a loop per operation,
// which compilers vectorise where they can). Mask<N> keeps lane k in bit k.
template <int N>
struct Float {
    float v[N];
    Float() = default;
    Float(float x) {
        for (int k = 0; k < N; ++k) v[k] = x;
    }
    template <class F>
    static Float from(F&& f) {  // lane k = f(k)
        Float r;
        for (int k = 0; k < N; ++k) r.v[k] = f(k);
        return r;
    }
    static Float load(const float* p) {  // lane k = p[k]
        Float r;
        for (int k = 0; k < N; ++k) r.v[k] = p[k];
        return r;
    }
    float lane(int k) const { return v[k]; }
    void store(float* out) const {
        for (int k = 0; k < N; ++k) out[k] = v[k];
    }
};
template <int N>
struct Mask {
    unsigned m = 0;
    template <class F>
    static Mask from(F&& f) {  // lane k = f(k)
        Mask r;
        for (int k = 0; k < N; ++k) r.m |= unsigned(bool(f(k))) << k;
        return r;
    }
    unsigned bits() const { return m; }
};

#define RT_SIMD_LOOP_OP(op)                                             \
    template <int N>                                                    \
    inline Float<N> operator op(const Float<N>& a, const Float<N>& b) { \
        Float<N> r;                                                     \
        for (int k = 0; k < N; ++k) r.v[k] = a.v[k] op b.v[k];          \
        return r;                                                       \
    }
RT_SIMD_LOOP_OP(+)
RT_SIMD_LOOP_OP(-)
RT_SIMD_LOOP_OP(*)
RT_SIMD_LOOP_OP(/)
#undef RT_SIMD_LOOP_OP
#define RT_SIMD_LOOP_CMP(op)                                                \
    template <int N>                                                        \
    inline Mask<N> operator op(const Float<N>& a, const Float<N>& b) {      \
        Mask<N> r;                                                          \
        for (int k = 0; k < N; ++k) r.m |= unsigned(a.v[k] op b.v[k]) << k; \
        return r;                                                           \
    }
RT_SIMD_LOOP_CMP(<)
RT_SIMD_LOOP_CMP(<=)
RT_SIMD_LOOP_CMP(>)
RT_SIMD_LOOP_CMP(>=)
#undef RT_SIMD_LOOP_CMP
template <int N>
inline Float<N> sqrt(const Float<N>& a) {
    return Float<N>::from([&](int k) { return std::sqrt(a.v[k]); });
}
template <int N>
inline Float<N> min(const Float<N>& a, const Float<N>& b) {
    return Float<N>::from([&](int k) { return a.v[k] < b.v[k] ? a.v[k] : b.v[k]; });
}
template <int N>
inline Float<N> max(const Float<N>& a, const Float<N>& b) {
    return Float<N>::from([&](int k) { return a.v[k] > b.v[k] ? a.v[k] : b.v[k]; });
}
template <int N>
inline Float<N> abs(const Float<N>& a) {  // std::fabs per lane: the sign bit cleared
    return Float<N>::from([&](int k) { return std::fabs(a.v[k]); });
}
template <int N>
inline Float<N> select(const Mask<N>& m, const Float<N>& a, const Float<N>& b) {  // lane k: m ? a : b
    return Float<N>::from([&](int k) { return (m.m >> k) & 1u ? a.v[k] : b.v[k]; });
}
// out[k] = lane k rounded toward zero, for lanes in int's range.
template <int N>
inline void truncate(const Float<N>& a, int* out) {
    for (int k = 0; k < N; ++k) out[k] = int(a.v[k]);
}
template <int N>
inline Mask<N> operator&(const Mask<N>& a, const Mask<N>& b) {
    return {a.m & b.m};
}
template <int N>
inline Mask<N> operator|(const Mask<N>& a, const Mask<N>& b) {
    return {a.m | b.m};
}
template <int N>
inline Mask<N> operator~(const Mask<N>& a) {
    return {~a.m & ((1u << N) - 1u)};
}

// One lane: plain float and bool, what the scalar code always was.
template <>
struct Float<1> {
    float v;
    Float() = default;
    Float(float x) : v(x) {}
    template <class F>
    static Float from(F&& f) {
        return f(0);
    }
    static Float load(const float* p) { return *p; }
    float lane(int) const { return v; }
    void store(float* out) const { *out = v; }
};
template <>
struct Mask<1> {
    bool m = false;
    Mask() = default;
    Mask(bool b) : m(b) {}
    template <class F>
    static Mask from(F&& f) {
        return bool(f(0));
    }
    unsigned bits() const { return m ? 1u : 0u; }
};
inline void truncate(Float<1> a, int* out) { *out = int(a.v); }
inline Float<1> operator+(Float<1> a, Float<1> b) { return a.v + b.v; }
inline Float<1> operator-(Float<1> a, Float<1> b) { return a.v - b.v; }
inline Float<1> operator*(Float<1> a, Float<1> b) { return a.v * b.v; }
inline Float<1> operator/(Float<1> a, Float<1> b) { return a.v / b.v; }
inline Mask<1> operator<(Float<1> a, Float<1> b) { return a.v < b.v; }
inline Mask<1> operator<=(Float<1> a, Float<1> b) { return a.v <= b.v; }
inline Mask<1> operator>(Float<1> a, Float<1> b) { return a.v > b.v; }
inline Mask<1> operator>=(Float<1> a, Float<1> b) { return a.v >= b.v; }
inline Float<1> sqrt(Float<1> a) { return std::sqrt(a.v); }
inline Float<1> min(Float<1> a, Float<1> b) { return a.v < b.v ? a.v : b.v; }
inline Float<1> max(Float<1> a, Float<1> b) { return a.v > b.v ? a.v : b.v; }
inline Float<1> abs(Float<1> a) { return std::fabs(a.v); }
inline Float<1> select(Mask<1> m, Float<1> a, Float<1> b) { return m.m ? a : b; }
inline Mask<1> operator&(Mask<1> a, Mask<1> b) { return a.m && b.m; }
inline Mask<1> operator|(Mask<1> a, Mask<1> b) { return a.m || b.m; }
inline Mask<1> operator~(Mask<1> a) { return !a.m; }

#if RT_SSE
// Four lanes of SSE.
template <>
struct Float<4> {
    __m128 v;
    Float() = default;
    Float(__m128 x) : v(x) {}
    Float(float x) : v(_mm_set1_ps(x)) {}
    template <class F>
    static Float from(F&& f) {
        return _mm_setr_ps(f(0), f(1), f(2), f(3));
    }
    static Float load(const float* p) { return _mm_loadu_ps(p); }
    float lane(int k) const {
        alignas(16) float a[4];
        _mm_store_ps(a, v);
        return a[k];
    }
    void store(float* out) const { _mm_storeu_ps(out, v); }
};
template <>
struct Mask<4> {
    __m128 m;
    Mask() = default;
    Mask(__m128 x) : m(x) {}
    template <class F>
    static Mask from(F&& f) {
        return _mm_castsi128_ps(_mm_setr_epi32(-int(bool(f(0))), -int(bool(f(1))), -int(bool(f(2))), -int(bool(f(3)))));
    }
    unsigned bits() const { return unsigned(_mm_movemask_ps(m)); }
};
inline void truncate(Float<4> a, int* out) { _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm_cvttps_epi32(a.v)); }
// Lanes rearranged: lane 0 = a's lane A, lane 1 = lane B, and so on (SHUFPS).
template <int A, int B, int C, int D>
inline Float<4> shuffle(Float<4> a) {
    return _mm_shuffle_ps(a.v, a.v, _MM_SHUFFLE(D, C, B, A));
}
inline Float<4> operator+(Float<4> a, Float<4> b) { return _mm_add_ps(a.v, b.v); }
inline Float<4> operator-(Float<4> a, Float<4> b) { return _mm_sub_ps(a.v, b.v); }
inline Float<4> operator*(Float<4> a, Float<4> b) { return _mm_mul_ps(a.v, b.v); }
inline Float<4> operator/(Float<4> a, Float<4> b) { return _mm_div_ps(a.v, b.v); }
inline Mask<4> operator<(Float<4> a, Float<4> b) { return _mm_cmplt_ps(a.v, b.v); }
inline Mask<4> operator<=(Float<4> a, Float<4> b) { return _mm_cmple_ps(a.v, b.v); }
inline Mask<4> operator>(Float<4> a, Float<4> b) { return _mm_cmpgt_ps(a.v, b.v); }
inline Mask<4> operator>=(Float<4> a, Float<4> b) { return _mm_cmpge_ps(a.v, b.v); }
inline Float<4> sqrt(Float<4> a) { return _mm_sqrt_ps(a.v); }
inline Float<4> min(Float<4> a, Float<4> b) { return _mm_min_ps(a.v, b.v); }
inline Float<4> max(Float<4> a, Float<4> b) { return _mm_max_ps(a.v, b.v); }
inline Float<4> abs(Float<4> a) { return _mm_andnot_ps(_mm_set1_ps(-0.0f), a.v); }
inline Float<4> select(Mask<4> m, Float<4> a, Float<4> b) {
    return _mm_or_ps(_mm_and_ps(m.m, a.v), _mm_andnot_ps(m.m, b.v));
}
inline Mask<4> operator&(Mask<4> a, Mask<4> b) { return _mm_and_ps(a.m, b.m); }
inline Mask<4> operator|(Mask<4> a, Mask<4> b) { return _mm_or_ps(a.m, b.m); }
inline Mask<4> operator~(Mask<4> a) { return _mm_xor_ps(a.m, _mm_castsi128_ps(_mm_set1_epi32(-1))); }
#if RT_AVX
// Eight lanes of AVX: the same operations as SSE's four, lane by lane.
template <>
struct Float<8> {
    __m256 v;
    Float() = default;
    Float(__m256 x) : v(x) {}
    Float(float x) : v(_mm256_set1_ps(x)) {}
    template <class F>
    static Float from(F&& f) {
        return _mm256_setr_ps(f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7));
    }
    static Float load(const float* p) { return _mm256_loadu_ps(p); }
    float lane(int k) const {
        alignas(32) float a[8];
        _mm256_store_ps(a, v);
        return a[k];
    }
    void store(float* out) const { _mm256_storeu_ps(out, v); }
};
template <>
struct Mask<8> {
    __m256 m;
    Mask() = default;
    Mask(__m256 x) : m(x) {}
    template <class F>
    static Mask from(F&& f) {
        return _mm256_castsi256_ps(_mm256_setr_epi32(-int(bool(f(0))), -int(bool(f(1))), -int(bool(f(2))),
                                                     -int(bool(f(3))), -int(bool(f(4))), -int(bool(f(5))),
                                                     -int(bool(f(6))), -int(bool(f(7)))));
    }
    unsigned bits() const { return unsigned(_mm256_movemask_ps(m)); }
};
inline void truncate(Float<8> a, int* out) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), _mm256_cvttps_epi32(a.v));
}
inline Float<8> operator+(Float<8> a, Float<8> b) { return _mm256_add_ps(a.v, b.v); }
inline Float<8> operator-(Float<8> a, Float<8> b) { return _mm256_sub_ps(a.v, b.v); }
inline Float<8> operator*(Float<8> a, Float<8> b) { return _mm256_mul_ps(a.v, b.v); }
inline Float<8> operator/(Float<8> a, Float<8> b) { return _mm256_div_ps(a.v, b.v); }
inline Mask<8> operator<(Float<8> a, Float<8> b) { return _mm256_cmp_ps(a.v, b.v, _CMP_LT_OQ); }
inline Mask<8> operator<=(Float<8> a, Float<8> b) { return _mm256_cmp_ps(a.v, b.v, _CMP_LE_OQ); }
inline Mask<8> operator>(Float<8> a, Float<8> b) { return _mm256_cmp_ps(a.v, b.v, _CMP_GT_OQ); }
inline Mask<8> operator>=(Float<8> a, Float<8> b) { return _mm256_cmp_ps(a.v, b.v, _CMP_GE_OQ); }
inline Float<8> sqrt(Float<8> a) { return _mm256_sqrt_ps(a.v); }
inline Float<8> min(Float<8> a, Float<8> b) { return _mm256_min_ps(a.v, b.v); }
inline Float<8> max(Float<8> a, Float<8> b) { return _mm256_max_ps(a.v, b.v); }
inline Float<8> abs(Float<8> a) { return _mm256_andnot_ps(_mm256_set1_ps(-0.0f), a.v); }
inline Float<8> select(Mask<8> m, Float<8> a, Float<8> b) { return _mm256_blendv_ps(b.v, a.v, m.m); }
inline Mask<8> operator&(Mask<8> a, Mask<8> b) { return _mm256_and_ps(a.m, b.m); }
inline Mask<8> operator|(Mask<8> a, Mask<8> b) { return _mm256_or_ps(a.m, b.m); }
inline Mask<8> operator~(Mask<8> a) { return _mm256_xor_ps(a.m, _mm256_castsi256_ps(_mm256_set1_epi32(-1))); }
#endif
#else
template <int A, int B, int C, int D>
inline Float<4> shuffle(const Float<4>& a) {
    constexpr int from[4] = {A, B, C, D};
    return Float<4>::from([&](int k) { return a.v[from[k]]; });
}
#endif

// N lanes of double, for the exact tests' first steps: the portable loop,
// and SSE2 at N = 2. Comparisons give lane masks as bits (bit k = lane k).
template <int N>
struct Double {
    double v[N];
    template <class F>
    static Double from(F&& f) {
        Double r;
        for (int k = 0; k < N; ++k) r.v[k] = f(k);
        return r;
    }
    double lane(int k) const { return v[k]; }
};
#define RT_SIMD_LOOP_OP(op)                                                \
    template <int N>                                                       \
    inline Double<N> operator op(const Double<N>& a, const Double<N>& b) { \
        return Double<N>::from([&](int k) { return a.v[k] op b.v[k]; });   \
    }
RT_SIMD_LOOP_OP(+)
RT_SIMD_LOOP_OP(-)
RT_SIMD_LOOP_OP(*)
#undef RT_SIMD_LOOP_OP
template <int N>
inline unsigned greater_bits(const Double<N>& a, const Double<N>& b) {
    unsigned m = 0;
    for (int k = 0; k < N; ++k) m |= unsigned(a.v[k] > b.v[k]) << k;
    return m;
}
template <int N>
inline unsigned greater_equal_bits(const Double<N>& a, const Double<N>& b) {
    unsigned m = 0;
    for (int k = 0; k < N; ++k) m |= unsigned(a.v[k] >= b.v[k]) << k;
    return m;
}
#if RT_SSE
template <>
struct Double<2> {
    __m128d v;
    Double() = default;
    Double(__m128d x) : v(x) {}
    template <class F>
    static Double from(F&& f) {
        return _mm_setr_pd(f(0), f(1));
    }
    double lane(int k) const {
        alignas(16) double a[2];
        _mm_store_pd(a, v);
        return a[k];
    }
};
inline Double<2> operator+(Double<2> a, Double<2> b) { return _mm_add_pd(a.v, b.v); }
inline Double<2> operator-(Double<2> a, Double<2> b) { return _mm_sub_pd(a.v, b.v); }
inline Double<2> operator*(Double<2> a, Double<2> b) { return _mm_mul_pd(a.v, b.v); }
inline unsigned greater_bits(Double<2> a, Double<2> b) { return unsigned(_mm_movemask_pd(_mm_cmpgt_pd(a.v, b.v))); }
inline unsigned greater_equal_bits(Double<2> a, Double<2> b) {
    return unsigned(_mm_movemask_pd(_mm_cmpge_pd(a.v, b.v)));
}
#endif
// Lanes [2 half, 2 half + 1] of a as doubles (exact).
template <int N>
inline Double<2> widen_half(const Float<N>& a, int half) {
    return Double<2>::from([&](int k) { return double(a.lane(2 * half + k)); });
}
#if RT_SSE
template <>
inline Double<2> widen_half(const Float<4>& a, int half) {
    return _mm_cvtps_pd(half ? _mm_movehl_ps(a.v, a.v) : a.v);
}
#endif
#if RT_AVX
template <>
inline Double<2> widen_half(const Float<8>& a, int half) {
    const __m128 q = (half & 2) ? _mm256_extractf128_ps(a.v, 1) : _mm256_castps256_ps128(a.v);
    return _mm_cvtps_pd((half & 1) ? _mm_movehl_ps(q, q) : q);
}
#endif

// The set bits of a lane mask (at most 8 lanes): the POPCNT instruction
// where the copy has it, else a table per four lanes (std::popcount is a
// library call on baseline x86-64, 5 % of a render).
inline unsigned lane_count(unsigned lanes) {
#if defined(__POPCNT__)
    return unsigned(__builtin_popcount(lanes));
#else
    constexpr unsigned long long nibble = 0x4332322132212110ull;
    return unsigned(((nibble >> (4 * (lanes & 15u))) & 15u) + ((nibble >> (4 * ((lanes >> 4) & 15u))) & 15u));
#endif
}

template <int N>
inline bool any(const Mask<N>& m) {
    return m.bits() != 0;
}
template <int N>
inline bool all(const Mask<N>& m) {
    return m.bits() == (1u << N) - 1u;
}

// Three components of N lanes each: N points or directions by component.
template <int N>
struct Vec3 {
    Float<N> x, y, z;
    Vec3() = default;
    Vec3(Float<N> x_, Float<N> y_, Float<N> z_) : x(x_), y(y_), z(z_) {}
    explicit Vec3(const glm::vec3& p) : x(p.x), y(p.y), z(p.z) {}  // every lane the same point
    Float<N>& operator[](int a) { return a == 0 ? x : (a == 1 ? y : z); }
    const Float<N>& operator[](int a) const { return a == 0 ? x : (a == 1 ? y : z); }
    // Lane k = f(k), a glm::vec3.
    template <class F>
    static Vec3 from(F&& f) {
        return {Float<N>::from([&](int k) { return f(k).x; }), Float<N>::from([&](int k) { return f(k).y; }),
                Float<N>::from([&](int k) { return f(k).z; })};
    }
    glm::vec3 lane(int k) const { return {x.lane(k), y.lane(k), z.lane(k)}; }
};
template <int N>
inline Vec3<N> operator+(const Vec3<N>& a, const Vec3<N>& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <int N>
inline Vec3<N> operator-(const Vec3<N>& a, const Vec3<N>& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <int N>
inline Vec3<N> operator*(const Vec3<N>& a, const Float<N>& s) {
    return {a.x * s, a.y * s, a.z * s};
}
template <int N>
inline Vec3<N> operator*(const Float<N>& s, const Vec3<N>& a) {
    return {s * a.x, s * a.y, s * a.z};
}
template <int N>
inline Vec3<N> operator/(const Vec3<N>& a, const Float<N>& s) {
    return {a.x / s, a.y / s, a.z / s};
}
// In glm::dot's order: (x x' + y y') + z z'.
template <int N>
inline Float<N> dot(const Vec3<N>& a, const Vec3<N>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

}  // namespace rt
