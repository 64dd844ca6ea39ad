#!/usr/bin/env bash
# Whitted against path tracing on scenes/cornell and scenes/default: each
# one's error against a path-traced reference and its render time, from 1 to
# 256 samples per pixel; bench/integrators.py says what it runs and writes
# (--help), and bench/integrators_plot.py draws the chart and finds where the
# two cross. About 5 minutes on 2 cores (the references most of it).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
python3 "$here/integrators.py" "$@"
out=bench/results/integrators
for ((i = 1; i <= $#; i++)); do [ "${!i}" = "--out" ] && { j=$((i + 1)); out=${!j}; }; done
python3 "$here/integrators_plot.py" --out "$out"
