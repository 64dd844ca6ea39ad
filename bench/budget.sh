#!/usr/bin/env bash
# --time and --error against an oracle (the best run of a sweep of every
# method) and the scene's own settings, against a path-traced reference
# (bench/budget.py says how; about 30 minutes on the AMD EPYC family 25
# model 1). --frontier FILE reruns the choices on a kept sweep (2 minutes);
# --extend METHODS carries its methods on to a longer budget.
#   --quick   cornell at 16 x 16, a 256-spp reference, a 0.3 s budget and
#             a 0.5 target, into bench/results/quick/budget (the committed
#             results stay; seconds)
# Other options go to bench/budget.py (--scenes, --budgets, --targets, --size, --ref-spp, --out, --app).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ "${1:-}" = "--quick" ]; then
  shift
  exec python3 "$here/budget.py" --scenes cornell --size 16 --budgets 0.3 --targets 0.5 --ref-spp 256 --out "$here/results/quick/budget" "$@"
fi
exec python3 "$here/budget.py" "$@"
