#!/usr/bin/env bash
# Fuzzes with libFuzzer under AddressSanitizer and UndefinedBehaviorSanitizer,
# built with Debian's clang in build-fuzz/:
#   fuzz_scene  the scene loader and the OBJ files a scene names (parse,
#               prepare, a tiny render), for SECONDS; seeded with the shipped
#               scenes, tests/fuzz/seeds/*.toml (a scene with an OBJ part
#               after a line "#OBJ") and the kept regressions;
#   fuzz_merge  --merge's readers (sidecars and PFM files), for SECONDS / 2;
#               seeded with tests/fuzz/seeds/*.slice and its kept regressions.
# Usage: scripts/fuzz.sh [SECONDS]   (default 60)
# A finding is written to build-fuzz/findings/ and fails the run: copy it into
# tests/fuzz/regressions/ (scene) or tests/fuzz/regressions-merge/ (merge);
# the suite replays both folders. Then fix it.
set -euo pipefail
usage="Usage: scripts/fuzz.sh [SECONDS]  fuzzes the scene loader for SECONDS (default 60) and --merge's readers for half as long"
case "${1:-}" in
  ""|[0-9]|[0-9]*[0-9]) [ -z "${1:-}" ] || [[ "$1" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: SECONDS must be a number, not $1" >&2; exit 2; } ;;
  -h|--help) echo "$usage"; exit 0 ;;
  *) echo "fuzz.sh: unknown argument $1" >&2; echo "$usage" >&2; exit 2 ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-60}
build="$root/build-fuzz"
# libclang-rt-dev: the sanitizer and fuzzer runtimes, a Recommends of clang that
# an install without recommends leaves out.
"$root/scripts/setup.sh" clang libclang-rt-dev >/dev/null
cmake --preset fuzz -S "$root" >/dev/null  # CMakePresets.json
cmake --build "$build" --target fuzz_scene fuzz_merge
mkdir -p "$build/findings"
status=0
# fuzz TARGET SECONDS SEED... : one target's run, its figures on one line.
fuzz() {
  local target=$1 time=$2
  shift 2
  local corpus="$build/corpus-$target"
  mkdir -p "$corpus"
  for seed in "$@"; do [ -f "$seed" ] && cp "$seed" "$corpus/"; done
  local s=0
  "$build/tests/fuzz/$target" -max_total_time="$time" -max_len=4096 -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
    -artifact_prefix="$build/findings/$target-" "$corpus" > "$build/$target.log" 2>&1 || s=$?
  local runs cov
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$build/$target.log" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$build/$target.log" | tail -n 1 || echo "cov: ?")
  echo "fuzz: $target: $runs executions in $time s, $cov (edges and features), corpus $(ls "$corpus" | wc -l) inputs; log $build/$target.log"
  if [ "$s" -ne 0 ]; then tail -n 40 "$build/$target.log"; status=1; fi
}
fuzz fuzz_scene "$seconds" "$root"/scenes/*.toml "$root"/tests/fuzz/seeds/*.toml "$root"/tests/fuzz/regressions/*
fuzz fuzz_merge "$((seconds / 2 > 0 ? seconds / 2 : 1))" "$root"/tests/fuzz/seeds/*.slice "$root"/tests/fuzz/regressions-merge/*
if [ "$status" -ne 0 ] || [ -n "$(ls -A "$build/findings")" ]; then
  echo "fuzz: FINDINGS in $build/findings (copy each into tests/fuzz/regressions/ or regressions-merge/)"
  exit 1
fi
