#!/usr/bin/env bash
# --time beside the scene's own settings at the same wall time, against a
# path-traced reference (bench/budget.py says how).
#   --quick   two scenes, a 256-spp reference, a 2 s budget, into
#             bench/results/quick/budget (the committed results stay)
# Other options go to bench/budget.py (--scenes, --budgets, --size, --ref-spp, --out, --app).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ "${1:-}" = "--quick" ]; then
  shift
  exec python3 "$here/budget.py" --scenes first,cornell --budgets 2 --ref-spp 256 --out "$here/results/quick/budget" "$@"
fi
exec python3 "$here/budget.py" "$@"
