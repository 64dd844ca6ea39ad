// The program's entry: picks the copy of the program (app/isa.h) for this
// CPU, or the one --isa or RT_ISA names, and runs it. Compiled for the
// baseline instruction set only: nothing here may need more, since it runs
// before the choice. A copy the CPU cannot run is refused here, never started.
#include <cstdio>
#include <string>

#include "isa.h"

#ifndef RT_HAS_AVX2
#define RT_HAS_AVX2 0
#endif
#ifndef RT_HAS_AVX512
#define RT_HAS_AVX512 0
#endif

namespace rt::app {
int program(int argc, char** argv);
}
#if RT_HAS_AVX2
namespace rt_avx2::app {
int program(int argc, char** argv);
void set_isa_choice(const char* how);
}  // namespace rt_avx2::app
#endif
#if RT_HAS_AVX512
namespace rt_avx512::app {
int program(int argc, char** argv);
void set_isa_choice(const char* how);
}  // namespace rt_avx512::app
#endif

namespace {

using rt::app::Isa;

// The baseline copy is the one compiled with this file's flags: sse2, or
// what -march=native gave an RT_NATIVE build (its only copy).
bool built(Isa isa) {
    if (isa == rt::app::compiled_isa()) return true;
    switch (isa) {
        case Isa::sse2:
            return false;
        case Isa::avx2:
            return RT_HAS_AVX2 != 0;
        case Isa::avx512:
            return RT_HAS_AVX512 != 0;
    }
    return false;
}

// "sse2, avx2": the copies this binary holds that this CPU runs.
std::string runnable() {
    std::string s;
    for (int i = 0; i < rt::app::isa_count; ++i)
        if (built(Isa(i)) && rt::app::cpu_has(Isa(i))) s += std::string(s.empty() ? "" : ", ") + rt::app::isa_names[i];
    return s;
}

int start(Isa isa, int argc, char** argv, const char* how) {
    if (isa != rt::app::compiled_isa()) {
#if RT_HAS_AVX512
        if (isa == Isa::avx512) {
            rt_avx512::app::set_isa_choice(how);
            return rt_avx512::app::program(argc, argv);
        }
#endif
#if RT_HAS_AVX2
        if (isa == Isa::avx2) {
            rt_avx2::app::set_isa_choice(how);
            return rt_avx2::app::program(argc, argv);
        }
#endif
    }
    rt::app::set_isa_choice(how);
    return rt::app::program(argc, argv);
}

}  // namespace

int main(int argc, char** argv) {
    const rt::app::IsaRequest want = rt::app::isa_request(argc, argv);
    if (want.source.empty()) {
        for (int i = rt::app::isa_count - 1; i >= 0; --i)
            if (built(Isa(i)) && rt::app::cpu_has(Isa(i))) return start(Isa(i), argc, argv, "widest");
        return start(rt::app::compiled_isa(), argc, argv, "widest");
    }
    for (int i = 0; i < rt::app::isa_count; ++i) {
        if (want.name != rt::app::isa_names[i]) continue;
        if (!built(Isa(i))) {
            std::fprintf(stderr,
                         "error: %s %s: this build has no %s copy (it has: %s); see RT_ISA_VARIANTS in Setup.md\n",
                         want.source.c_str(), want.name.c_str(), want.name.c_str(), runnable().c_str());
            return 1;
        }
        if (!rt::app::cpu_has(Isa(i))) {
            std::fprintf(stderr, "error: %s %s: this CPU cannot run it (it runs: %s)\n", want.source.c_str(),
                         want.name.c_str(), runnable().c_str());
            return 1;
        }
        return start(Isa(i), argc, argv, want.source.c_str());
    }
    std::fprintf(stderr, "error: %s %s: unknown instruction set; choose sse2, avx2 or avx512 (this CPU runs: %s)\n",
                 want.source.c_str(), want.name.c_str(), runnable().c_str());
    return 1;
}
