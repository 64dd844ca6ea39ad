#!/usr/bin/env bash
# Re-renders the golden images that tests/test_render.cpp compares against.
# Run it only after a change that is meant to change the pictures, look at the
# new images, and commit them with a message that says why they changed.
# Usage: tests/golden/regenerate.sh [path/to/raytracer]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
app=${1:-$here/../../build/raytracer}
for scene in default original original-next cornell; do
  "$app" "$here/../../scenes/$scene.toml" --headless --width 96 --height 72 --spp 4 --output "$here/$scene.png"
done
