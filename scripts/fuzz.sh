#!/usr/bin/env bash
# Fuzzes the scene loader (parse, prepare, a tiny render) with libFuzzer under
# AddressSanitizer and UndefinedBehaviorSanitizer, seeded with the shipped
# scenes and the kept regressions. Builds with Debian's clang in build-fuzz/.
# Usage: scripts/fuzz.sh [SECONDS]   (default 60)
# A finding is written to build-fuzz/findings/ and fails the run: copy it into
# tests/fuzz/regressions/ (the suite replays that folder), then fix it.
set -euo pipefail
usage="Usage: scripts/fuzz.sh [SECONDS]  fuzzes the scene loader for SECONDS (default 60)"
case "${1:-}" in
  ""|[0-9]|[0-9]*[0-9]) [ -z "${1:-}" ] || [[ "$1" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: SECONDS must be a number, not $1" >&2; exit 2; } ;;
  -h|--help) echo "$usage"; exit 0 ;;
  *) echo "fuzz.sh: unknown argument $1" >&2; echo "$usage" >&2; exit 2 ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-60}
build="$root/build-fuzz"
"$root/scripts/setup.sh" clang >/dev/null
CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRT_BUILD_TESTS=OFF -DRT_FUZZ=ON \
  "-DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined" >/dev/null
cmake --build "$build" --target fuzz_scene
corpus="$build/corpus"
mkdir -p "$corpus" "$build/findings"
cp "$root"/scenes/*.toml "$root"/tests/fuzz/regressions/* "$corpus/"
status=0
"$build/tests/fuzz/fuzz_scene" -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
  -artifact_prefix="$build/findings/" "$corpus" > "$build/fuzz.log" 2>&1 || status=$?
runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$build/fuzz.log" | grep -o '[0-9]*$' || echo "?")
cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$build/fuzz.log" | tail -n 1 || echo "cov: ?")
echo "fuzz: $runs executions in $seconds s, $cov (edges and features), corpus $(ls "$corpus" | wc -l) inputs; log $build/fuzz.log"
if [ "$status" -ne 0 ] || [ -n "$(ls -A "$build/findings")" ]; then
  tail -n 40 "$build/fuzz.log"
  echo "fuzz: FINDINGS in $build/findings (copy each into tests/fuzz/regressions/)"
  exit 1
fi
