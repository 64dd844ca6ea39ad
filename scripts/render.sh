#!/usr/bin/env bash
# Sets up and builds (scripts/setup.sh), then renders a scene: scenes/default
# unless a scene is given. Any raytracer option may follow, e.g.
#   scripts/render.sh original --spheres 300 --stats
set -euo pipefail
usage="Usage: scripts/render.sh [SCENE] [raytracer options]  sets up, builds the program and renders SCENE (default: default); raytracer --help lists the options"
case "${1:-}" in
  -h|--help) echo "$usage"; exit 0 ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
RT_TARGET=raytracer "$root/scripts/setup.sh"
scene=default
if [ $# -gt 0 ] && [[ "$1" != -* ]]; then scene=$1; shift; fi
exec "$root/build/raytracer" "$scene" "$@"
