// The entry of rt_tests_avx2 and rt_tests_avx512: the tests of the packet
// and width-generic kernels compiled into a wide copy (tests/CMakeLists.txt).
// This file is compiled for the baseline. A CPU that cannot run the copy
// exits with 77, which ctest reports as skipped, before any of the copy's
// code runs: the check is a constructor of the highest priority, ahead of
// the test files' own static constructors (which register the tests).
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include <gtest/gtest.h>

#include "isa.h"

namespace {

__attribute__((constructor(101))) void refuse_what_the_cpu_cannot_run() {
    const rt::app::Isa isa = std::strcmp(RT_TEST_ISA, "avx512") == 0 ? rt::app::Isa::avx512 : rt::app::Isa::avx2;
    if (!rt::app::cpu_has(isa)) {
        std::printf("this CPU cannot run the %s copy: skipped\n", RT_TEST_ISA);
        std::fflush(stdout);
        _exit(77);
    }
}

}  // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
