#pragma once
// The one way the core runs work side by side (pbrt-v4's ParallelFor,
// yocto-gl's parallel_for): how many workers a `threads` setting means, and
// running them. Render, BVH build, mesh normals, PNG encoding and the
// benchmark peers all go through here.
#include <algorithm>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace rt {

// Workers for a `threads` setting: the count itself when positive, else all
// hardware threads (at least 1).
inline int worker_count(int threads) {
    return threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
}

// f(k) for k in [0, workers), each on its own thread, k = 0 on the calling
// one; returns once all are done. The first exception a worker throws is
// rethrown here (the others run to their end).
template <class F>
void run_workers(int workers, F&& f) {
    std::exception_ptr failure;
    std::mutex failure_mutex;
    auto guarded = [&](int k) {
        try {
            f(k);
        } catch (...) {
            const std::lock_guard lock(failure_mutex);
            if (!failure) failure = std::current_exception();
        }
    };
    {
        std::vector<std::jthread> pool;
        for (int k = 1; k < workers; ++k) pool.emplace_back(guarded, k);
        guarded(0);
    }
    if (failure) std::rethrow_exception(failure);
}

// f(begin, end) over [0, n) cut into `parts` contiguous ranges (at least 1),
// each on its own worker.
template <class F>
void parallel_parts(std::size_t n, int parts, F&& f) {
    const auto p = std::size_t(std::max(1, parts));
    run_workers(int(p), [&](int k) { f(n * std::size_t(k) / p, n * (std::size_t(k) + 1) / p); });
}

}  // namespace rt
