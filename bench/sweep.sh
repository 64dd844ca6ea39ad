#!/usr/bin/env bash
# The batch benchmark: runs the raytracer as separate processes over sphere
# counts, structure modes and builders, with repeats, one CSV row per run.
# Builds the app (Release) first when it is not built. Options: bench/sweep.sh --help
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
exec python3 "$here/sweep.py" "$@"
