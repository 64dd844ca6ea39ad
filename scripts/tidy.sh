#!/usr/bin/env bash
# Static checks of the core (CI): clang-format's layout on every C++ file,
# then clang-tidy's small set (.clang-tidy: likely bugs, needless copies) on
# each of Raytracer/core's sources, with build/compile_commands.json. Any
# finding fails. Needs clang-format and clang-tidy (scripts/test.sh --ci
# installs them) and a configured build/ (scripts/setup.sh).
set -euo pipefail
usage="Usage: scripts/tidy.sh  clang-format and clang-tidy checks of the C++ sources (no arguments)"
case "${1:-}" in
  "") ;;
  -h|--help) echo "$usage"; exit 0 ;;
  *) echo "tidy.sh: unknown argument $1" >&2; echo "$usage" >&2; exit 2 ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
git ls-files '*.cpp' '*.h' | xargs clang-format --dry-run --Werror
echo "tidy: clang-format: every file as .clang-format lays it out"
[ -f build/compile_commands.json ] || { echo "tidy.sh: build/compile_commands.json is missing: run scripts/setup.sh" >&2; exit 2; }
# As many at a time as the machine has cores. The build's GCC-only flags
# (-Wno-restrict) are unknown to clang-tidy's Clang: an error under CI's
# -Werror, unless that warning is off.
# The baseline copy's commands only: the wide copies compile the same files
# again (app/isa.h), which would triple the time for the same findings.
db=$(mktemp -d)
trap 'rm -rf "$db"' EXIT
python3 - build/compile_commands.json "$db/compile_commands.json" <<'PY'
import json, re, sys
entries = [e for e in json.load(open(sys.argv[1])) if not re.search(r"_avx\w*\.dir/", e.get("output", "") + e["command"])]
# The test binaries' precompiled header is GCC's, which Clang cannot read
# (a core file compiled into rt_tests carries it): without it the file
# includes what it needs itself.
for e in entries:
    e["command"] = re.sub(r" -Winvalid-pch| -include \S*cmake_pch\.hxx", "", e["command"])
json.dump(entries, open(sys.argv[2], "w"))
PY
git ls-files 'Raytracer/core/*.cpp' |
  xargs -P "$(nproc)" -n 1 clang-tidy -p "$db" --quiet --extra-arg=-Wno-unknown-warning-option 2>/dev/null
echo "tidy: clang-tidy: no finding in Raytracer/core"
