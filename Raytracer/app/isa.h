#pragma once
// The instruction sets one binary holds (CMake: RT_ISA_VARIANTS): the whole
// program compiled once per set, each copy in a namespace of its own
// (rt, rt_avx2, rt_avx512), one of them chosen at start by app/isa_main.cpp.
// Embree and Google Highway dispatch the same way, per kernel; here the copy
// is the whole program, so nothing inside it pays for a choice per call.
// Header-only: the dispatcher and every copy read the request the same way.
#include <cstdlib>
#include <cstring>
#include <string>

namespace rt::app {

// Narrowest first. sse2 is the x86-64 baseline every 64-bit x86 CPU runs.
enum class Isa { sse2, avx2, avx512 };
inline constexpr const char* isa_names[] = {"sse2", "avx2", "avx512"};
inline constexpr int isa_count = 3;

// What this translation unit is compiled for: the baseline copy's name
// (sse2, unless the build is RT_NATIVE's one copy for this machine).
inline constexpr Isa compiled_isa() {
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && \
    defined(__AVX512CD__)
    return Isa::avx512;
#elif defined(__AVX2__) && defined(__FMA__) && defined(__BMI__) && defined(__BMI2__) && defined(__POPCNT__)
    return Isa::avx2;
#else
    return Isa::sse2;
#endif
}

// Whether this CPU, and the operating system (which must save the wide
// registers: __builtin_cpu_supports checks XGETBV), run code compiled for
// isa: the features the CMake flags of its variant enable.
inline bool cpu_has(Isa isa) {
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
    __builtin_cpu_init();
    const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
                      __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2") &&
                      __builtin_cpu_supports("popcnt");
    switch (isa) {
        case Isa::sse2:
            return true;
        case Isa::avx2:
            return avx2;
        case Isa::avx512:
            return avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                   __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
                   __builtin_cpu_supports("avx512cd");
    }
    return false;
#else
    return isa == Isa::sse2;
#endif
}

// What the user asked for: --isa NAME or --isa=NAME on the command line
// (the last one wins, as CLI11 reads it), else the environment's RT_ISA
// (for the tests), else nothing (source empty: the widest the CPU has).
struct IsaRequest {
    std::string name;
    std::string source;  // "--isa", "RT_ISA" or ""
};
inline IsaRequest isa_request(int argc, char** argv) {
    IsaRequest r;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--") == 0) break;
        if (std::strcmp(argv[i], "--isa") == 0 && i + 1 < argc) {
            r = {argv[i + 1], "--isa"};
            ++i;
        } else if (std::strncmp(argv[i], "--isa=", 6) == 0) {
            r = {argv[i] + 6, "--isa"};
        }
    }
    if (r.source.empty())
        if (const char* env = std::getenv("RT_ISA"); env && *env) r = {env, "RT_ISA"};
    return r;
}

// How the running copy was chosen, for --version and --stats: "--isa",
// "RT_ISA" or "widest" (what the CPU has); empty when no dispatcher ran
// (the tests call the baseline copy directly). Each copy has its own,
// set by the dispatcher before it starts the copy (app/report.cpp).
void set_isa_choice(const char* how);
const char* isa_choice();

}  // namespace rt::app
