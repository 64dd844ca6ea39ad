#!/usr/bin/env bash
# Where methods fail: runs build/rtstability (the naive method and ours
# against the parameter that breaks the naive one; built when missing) into
# OUT/stability.csv, then draws the charts beside it (bench/stability.py).
# Usage: bench/stability.sh [--rays N] [--out DIR] [--app PATH/TO/rtstability]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
rays=2000
out="$root/bench/results/stability"
app="$root/build/rtstability"
usage="Usage: bench/stability.sh [--rays N] [--out DIR] [--app PATH]  (default 2000 rays per point, bench/results/stability)"
while [ $# -gt 0 ]; do
  case "$1" in
    --rays) rays=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --app) app=$2; shift 2 ;;
    -h|--help) echo "$usage"; exit 0 ;;
    *) echo "stability.sh: unknown option $1" >&2; echo "$usage" >&2; exit 2 ;;
  esac
done
[ -x "$app" ] || RT_TARGET=rtstability bash "$root/scripts/setup.sh"
mkdir -p "$out"
"$app" --rays "$rays" > "$out/stability.csv"
python3 "$root/bench/stability.py" "$out/stability.csv"
