#!/usr/bin/env bash
# Whitted against path tracing on scenes/cornell and scenes/default: each
# one's error against a path-traced reference and its render time, from 1 to
# 256 samples per pixel; bench/integrators.py says what it runs and writes
# (--help), and bench/integrators_plot.py draws the chart and finds where the
# two cross. About 3 minutes on 2 cores (the references most of it).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out="$here/results/integrators"
out_given=0 quick=0
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  case "${args[i]}" in
    -h|--help) exec python3 "$here/integrators.py" --help ;;
    --out) out=${args[i + 1]:-}; out_given=1 ;;
    --out=*) out=${args[i]#--out=}; out_given=1 ;;
    --quick) quick=1 ;;
  esac
done
# --quick writes apart, as integrators.py does: the committed results stay as they are.
[ "$quick" = 1 ] && [ "$out_given" = 0 ] && out="$here/results/quick/integrators"
python3 "$here/integrators.py" "$@"
python3 "$here/integrators_plot.py" --out "$out"
