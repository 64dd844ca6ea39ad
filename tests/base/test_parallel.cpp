// base/parallel.h: the one worker-count rule and the one way to run workers.
#include <atomic>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "base/parallel.h"

using namespace rt;

TEST(Parallel, WorkerCountIsTheSettingOrEveryHardwareThread) {
    EXPECT_EQ(worker_count(3), 3);
    EXPECT_EQ(worker_count(1), 1);
    EXPECT_GE(worker_count(0), 1);
    EXPECT_EQ(worker_count(0), worker_count(-1));
}

TEST(Parallel, EveryWorkerRunsOnceAndTheFirstErrorComesBack) {
    std::vector<std::atomic<int>> runs(5);
    run_workers(5, [&](int k) { ++runs[std::size_t(k)]; });
    for (const auto& r : runs) EXPECT_EQ(r.load(), 1);
    std::atomic<int> finished{0};
    EXPECT_THROW(run_workers(4,
                             [&](int k) {
                                 if (k == 2) throw std::runtime_error("worker 2");
                                 ++finished;
                             }),
                 std::runtime_error);
    EXPECT_EQ(finished.load(), 3);  // the others ran to their end
}

TEST(Parallel, PartsCoverTheRangeOnce) {
    for (int parts : {1, 2, 3, 7}) {
        std::vector<int> hits(100, 0);
        std::atomic<int> calls{0};
        parallel_parts(hits.size(), parts, [&](std::size_t a, std::size_t b) {
            ++calls;
            for (std::size_t i = a; i < b; ++i) ++hits[i];
        });
        EXPECT_EQ(calls.load(), parts);
        for (int h : hits) EXPECT_EQ(h, 1) << parts << " parts";
    }
}
