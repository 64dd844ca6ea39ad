// libFuzzer target for the scene loader, OBJ files included (scripts/fuzz.sh builds and runs it).
#include <cstddef>
#include <cstdint>

#include "fuzz_one.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    rt::fuzz::run_one({reinterpret_cast<const char*>(data), size});
    return 0;
}
