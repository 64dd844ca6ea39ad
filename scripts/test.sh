#!/usr/bin/env bash
# Sets up and builds (scripts/setup.sh, plus what the window tests need), then
# runs every test through ctest: the Release suite (292 tests, 83 s of
# ctest on the AMD EPYC family 26 model 2, 2 cores, December 24, 2026, in a
# built tree, its longest test the benchmark pipeline's smoke test, which
# starts first; building first takes a few minutes).
#   scripts/test.sh --ci   also runs clang-format's and clang-tidy's checks
#                          (scripts/tidy.sh); the suite again in build-asan/
#                          under AddressSanitizer + UndefinedBehaviorSanitizer
#                          with RT_DCHECK's checks on, the counters compiled
#                          out (RT_STATS=OFF) and this CPU's instruction set
#                          (RT_NATIVE=ON, -march=native); the preview under
#                          ThreadSanitizer (scripts/tsan.sh); 20 s of fuzzing
#                          the scene loader with its OBJ files and 10 s of
#                          --merge's readers (scripts/fuzz.sh).
#                          CI runs this form (.ci/run) in a fresh clone.
set -euo pipefail
usage="Usage: scripts/test.sh [--ci]  the Release suite; --ci adds the static checks and the sanitizer (ASan+UBSan, RT_DCHECK, RT_STATS=OFF, -march=native), TSan and fuzz jobs"
case "${1:-}" in
  ""|--ci) ;;
  -h|--help) echo "$usage"; exit 0 ;;
  *) echo "test.sh: unknown argument $1" >&2; echo "$usage" >&2; exit 2 ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
ci=0
[ "${1:-}" = "--ci" ] && ci=1
extra=()
[ "$ci" = 1 ] && extra=(clang libclang-rt-dev libembree-dev clang-format clang-tidy)  # Embree stays optional; CI builds and smoke-tests bench/rtpeer with it
# libfile-mimeinfo-perl: xdg-mime's lookup in the shared MIME database
# outside a desktop session (its mimetype command; without it xdg-mime asks
# file(1), which knows no scene type), for the install test.
"$root/scripts/setup.sh" xvfb xauth xdotool python3 python3-matplotlib desktop-file-utils xdg-utils shared-mime-info \
  libfile-mimeinfo-perl "${extra[@]}"
ctest --test-dir "$root/build" --output-on-failure --parallel 2
[ "$ci" = 1 ] || exit 0

# One job: runs it, times it, stops CI at the first failure.
jobs_passed=0
job() {
  local name=$1 start
  shift
  start=$(date +%s)
  echo "ci: $name ..."
  "$@"
  echo "ci: $name passed in $(($(date +%s) - start)) s"
  jobs_passed=$((jobs_passed + 1))
}
# The suite in another configuration (a preset of CMakePresets.json, built in
# build-PRESET/, warnings as errors); tests labelled heavy run in Release only.
suite() {
  local preset=$1
  cmake --preset "$preset" -S "$root" >/dev/null
  # What these suites run: the tests and the program (the bench programs are
  # built and smoke-tested by the Release suite; compiling them again under
  # each set of flags cost CI a minute).
  cmake --build "$root/build-$preset" --parallel --target rt_tests raytracer
  # The watertight mesh test shoots a twentieth of its 10 million rays here;
  # the Release suite above shoots them all.
  RT_TEST_FEWER_RAYS=1 ctest --test-dir "$root/build-$preset" --output-on-failure --parallel 2 -LE heavy "${ctest_extra[@]}"
}
ctest_extra=()
job "static checks" bash "$root/scripts/tidy.sh"
# One build for four checks (a build of each cost CI two and a half to six
# minutes on the AMD EPYC): AddressSanitizer and UndefinedBehaviorSanitizer;
# RT_DCHECK's checks (compiled without NDEBUG, as a Debug build has them);
# the counters compiled out (RT_STATS=OFF); and this CPU's instruction set
# (RT_NATIVE=ON: AVX2, AVX-512 where it has them), under which the golden
# images' exact bits (tests/golden/bits.txt) must come out the same. The
# Release suite above has the counters on, at baseline x86-64.
asan_suite() (
  export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1 UBSAN_OPTIONS=print_stacktrace=1
  # What the system's X11 and OpenGL libraries keep until exit is not reported.
  export LSAN_OPTIONS="suppressions=$root/tests/lsan.supp"
  # LeakSanitizer's own tracer has crashed at a window test's exit ("Tracer
  # caught signal 11" while it stopped Mesa's threads; exit 1 after a clean
  # run): the window tests run such a run again (tests/test_window.cpp,
  # on_display), and a failing test runs once more. A real leak or memory
  # error fails every try.
  ctest_extra=(--repeat until-pass:2)
  # The preset builds with -g1: line tables, all a sanitizer's report needs,
  # at a fraction of full debug info's compile time.
  suite asan
)
job "ASan + UBSan, RT_DCHECK, RT_STATS=OFF, RT_NATIVE=ON suite" asan_suite
job "TSan preview" bash "$root/scripts/tsan.sh"
# Twenty seconds find what a change to the loader breaks early (the seeds
# and kept regressions replay in the suite); longer runs are by hand:
# scripts/fuzz.sh 600.
job "fuzz 20 + 10 s" bash "$root/scripts/fuzz.sh" 20
echo "ci: $jobs_passed passed, 0 failed"
