#!/usr/bin/env bash
# Sets up and builds (scripts/setup.sh), then renders a scene: scenes/default
# unless a scene is given. Any raytracer option may follow, e.g.
#   scripts/render.sh original --spheres 300 --stats
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
scene=default
if [ $# -gt 0 ] && [[ "$1" != -* ]]; then scene=$1; shift; fi
exec "$root/build/raytracer" "$scene" "$@"
