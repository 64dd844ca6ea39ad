#pragma once
// What both Embree peers (rtpeer, rtmeshpeer) time their rays with: the
// float mode Embree asks for, and a loop split over threads.
#include <chrono>
#include <cstddef>

#include "base/parallel.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

namespace rt::bench {

// Flush-to-zero and denormals-are-zero, as Embree asks, on the calling thread.
inline void set_ftz() {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

// Runs f(i) for i in [0, n) on `threads` workers (contiguous ranges, each
// with set_ftz(); base/parallel.h); returns seconds.
template <class F>
double parallel(std::size_t n, int threads, F f) {
    const auto t0 = std::chrono::steady_clock::now();
    parallel_parts(n, threads, [&](std::size_t a, std::size_t b) {
        const unsigned saved = _mm_getcsr();  // part 0 runs on the caller, whose mode stays its own
        set_ftz();
        for (std::size_t i = a; i < b; ++i) f(i);
        _mm_setcsr(saved);
    });
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace rt::bench
