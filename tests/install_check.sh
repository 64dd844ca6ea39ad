#!/usr/bin/env bash
# cmake --install into a temporary prefix: the program, every scene file, a
# desktop entry that desktop-file-validate accepts (when installed) and its
# icon; the installed program finds its scenes from any working directory.
# Usage: tests/install_check.sh BUILD_DIR
set -euo pipefail
build=$1
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" > /dev/null
for f in bin/raytracer share/raytracer/scenes/default.toml share/raytracer/scenes/original.toml share/raytracer/scenes/README.md share/raytracer/scenes/models/spot.obj \
         share/applications/raytracer.desktop share/icons/hicolor/256x256/apps/raytracer.png; do
  [ -e "$prefix/$f" ] || { echo "not installed: $f"; exit 1; }
done
if command -v desktop-file-validate > /dev/null; then desktop-file-validate "$prefix/share/applications/raytracer.desktop"; fi
grep -q '^Exec=raytracer %f$' "$prefix/share/applications/raytracer.desktop"
cd "$(mktemp -d)"
"$prefix/bin/raytracer" default --headless --width 32 --height 18 --spp 1 -o x.png > /dev/null
[ -s x.png ]
# A scene that names files beside it (its OBJ models) renders from the installed copy too.
"$prefix/bin/raytracer" bunny --headless --width 32 --height 18 --spp 1 -o b.png > /dev/null
[ -s b.png ]
echo "install check: 1 passed, 0 failed"
