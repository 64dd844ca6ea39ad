#!/usr/bin/env bash
# The scale sweep: 1,000 to 1,000,000 spheres on the original scene, cost per
# ray, build time and memory per object, with charts. Options: bench/scale.sh --help
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
exec python3 "$here/scale.py" "$@"
