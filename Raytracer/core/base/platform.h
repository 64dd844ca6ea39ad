#pragma once
// Compiler and CPU particulars, in one place: inlining hints for the hot
// loop, and the float mode of the render threads.

// RT_ALWAYS_INLINE: a small test inlined into a traversal loop whatever the
// compiler's size heuristics say; RT_NOINLINE: a rare branch kept out of it.
#if defined(__GNUC__)
#define RT_ALWAYS_INLINE inline __attribute__((always_inline))
#define RT_NOINLINE __attribute__((noinline))
#elif defined(_MSC_VER)
#define RT_ALWAYS_INLINE __forceinline
#define RT_NOINLINE __declspec(noinline)
#else
#define RT_ALWAYS_INLINE inline
#define RT_NOINLINE
#endif

#if defined(__SSE2__) || defined(_M_X64)
#include <xmmintrin.h>
#define RT_HAS_MXCSR 1
#else
#define RT_HAS_MXCSR 0
#endif

namespace rt {

// The float mode of the calling thread while it renders: flush-to-zero and
// denormals-are-zero when asked (x86's MXCSR bits 15 and 6), put back as it
// was on leaving, so the caller's own arithmetic (the builder, the tests'
// brute force) keeps IEEE denormals. Elsewhere it does nothing.
class FloatMode {
public:
    explicit FloatMode([[maybe_unused]] bool flush) {
#if RT_HAS_MXCSR
        saved_ = _mm_getcsr();
        if (flush) _mm_setcsr(saved_ | 0x8040u);
#endif
    }
    ~FloatMode() {
#if RT_HAS_MXCSR
        _mm_setcsr(saved_);
#endif
    }
    FloatMode(const FloatMode&) = delete;
    FloatMode& operator=(const FloatMode&) = delete;

private:
    [[maybe_unused]] unsigned saved_ = 0;
};

}  // namespace rt
