// libFuzzer target for --merge's readers: sidecars and PFM files (scripts/fuzz.sh builds and runs it).
#include <cstddef>
#include <cstdint>

#include "fuzz_one.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    rt::fuzz::run_merge({reinterpret_cast<const char*>(data), size});
    return 0;
}
