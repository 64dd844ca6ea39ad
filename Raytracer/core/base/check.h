#pragma once
// Checks of internal invariants (not of input: input errors throw InputError).
// RT_CHECK stays on in Release builds: use it where it is cheap, off the
// per-ray paths. RT_DCHECK is compiled only without NDEBUG (Debug builds, as CI
// runs one), for checks inside the hot loops. A failed check prints the
// condition and its place and aborts: it is a bug, not a user's mistake.
#include <cstdio>
#include <cstdlib>

namespace rt {

[[noreturn]] inline void check_failed(const char* condition, const char* file, int line) {
    std::fprintf(stderr, "%s:%d: internal check failed: %s\n", file, line, condition);
    std::abort();
}

}  // namespace rt

#define RT_CHECK(condition) ((condition) ? (void)0 : ::rt::check_failed(#condition, __FILE__, __LINE__))
#ifdef NDEBUG
#define RT_DCHECK(condition) ((void)0)
#else
#define RT_DCHECK(condition) RT_CHECK(condition)
#endif
