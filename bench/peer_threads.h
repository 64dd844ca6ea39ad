#pragma once
// What both Embree peers (rtpeer, rtmeshpeer) time their rays with: the
// float mode Embree asks for, and a loop split over threads.
#include <chrono>
#include <cstddef>
#include <thread>
#include <vector>

#include <pmmintrin.h>
#include <xmmintrin.h>

namespace rt::bench {

// Flush-to-zero and denormals-are-zero, as Embree asks, on the calling thread.
inline void set_ftz() {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

// Runs f(i) for i in [0, n) on `threads` threads (contiguous ranges, each
// thread with set_ftz()); returns seconds.
template <class F>
double parallel(std::size_t n, int threads, F f) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> pool;
    for (int k = 0; k < threads; ++k)
        pool.emplace_back([&, k] {
            set_ftz();
            const std::size_t a = n * std::size_t(k) / std::size_t(threads),
                              b = n * std::size_t(k + 1) / std::size_t(threads);
            for (std::size_t i = a; i < b; ++i) f(i);
        });
    for (auto& t : pool) t.join();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace rt::bench
