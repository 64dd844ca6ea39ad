#!/usr/bin/env bash
# --time and --error against an oracle (the best run of a sweep of every
# method) and the scene's own settings, against a path-traced reference
# (bench/budget.py says how; about 40 minutes).
#   --quick   two scenes at 32 x 32, a 256-spp reference, a 1 s budget and
#             a 0.3 target, into bench/results/quick/budget (the committed
#             results stay)
# Other options go to bench/budget.py (--scenes, --budgets, --targets, --size, --ref-spp, --out, --app).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ "${1:-}" = "--quick" ]; then
  shift
  exec python3 "$here/budget.py" --scenes first,cornell --size 32 --budgets 1 --targets 0.3 --ref-spp 256 --out "$here/results/quick/budget" "$@"
fi
exec python3 "$here/budget.py" "$@"
