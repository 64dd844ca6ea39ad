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
for f in bin/raytracer share/raytracer/scenes/default.toml share/raytracer/scenes/original.toml share/raytracer/scenes/README.md share/raytracer/scenes/models/spot.obj share/raytracer/scenes/maps/sky.hdr \
         share/applications/raytracer.desktop share/icons/hicolor/256x256/apps/raytracer.png; do
  [ -e "$prefix/$f" ] || { echo "not installed: $f"; exit 1; }
done
if command -v desktop-file-validate > /dev/null; then desktop-file-validate "$prefix/share/applications/raytracer.desktop"; fi
grep -q '^Exec=raytracer %f$' "$prefix/share/applications/raytracer.desktop"
# The desktop entry claims the scenes' own MIME type, never every TOML file:
# with the prefix's MIME database (which the install refreshed) ahead of the
# system's, a shipped scene and a *.scene.toml file are
# application/x-raytracer-scene, opened by raytracer.desktop; a Cargo.toml is
# application/toml, not opened by it.
[ -f "$prefix/share/mime/packages/raytracer-scene.xml" ] || { echo "not installed: share/mime/packages/raytracer-scene.xml"; exit 1; }
! grep -q 'application/toml' "$prefix/share/applications/raytracer.desktop" || { echo "the desktop entry claims application/toml"; exit 1; }
# Outside a desktop session xdg-mime reads the MIME database through
# mimetype (libfile-mimeinfo-perl, which scripts/test.sh installs); without
# it, it asks file(1), which knows only its own types.
if command -v xdg-mime > /dev/null && command -v update-mime-database > /dev/null && command -v update-desktop-database > /dev/null \
   && { [ -n "${XDG_CURRENT_DESKTOP:-}" ] || command -v mimetype > /dev/null; }; then
  home=$(mktemp -d)
  files=$(mktemp -d)
  trap 'rm -rf "$prefix" "$home" "$files"' EXIT
  export XDG_DATA_DIRS="$prefix/share:/usr/share" XDG_DATA_HOME="$home/data" XDG_CONFIG_HOME="$home/config"
  [ -f "$prefix/share/mime/mime.cache" ] || { echo "the install did not refresh the MIME database"; exit 1; }
  printf '[package]\nname = "x"\n' > "$files/Cargo.toml"
  printf '[render]\nwidth = 8\n' > "$files/mine.scene.toml"
  for f in "$prefix/share/raytracer/scenes/cornell.toml" "$files/mine.scene.toml"; do
    type=$(xdg-mime query filetype "$f")
    [ "$type" = application/x-raytracer-scene ] || { echo "$f is $type, not application/x-raytracer-scene"; exit 1; }
  done
  type=$(xdg-mime query filetype "$files/Cargo.toml")
  [ "$type" = application/toml ] || { echo "Cargo.toml is $type, not application/toml"; exit 1; }
  [ "$(xdg-mime query default application/x-raytracer-scene)" = raytracer.desktop ] || { echo "scenes do not open with raytracer.desktop"; exit 1; }
  [ "$(xdg-mime query default application/toml)" != raytracer.desktop ] || { echo "every TOML file opens with raytracer.desktop"; exit 1; }
else
  echo "install check: xdg-mime, update-mime-database, update-desktop-database or (outside a desktop) mimetype missing: MIME type not checked"
fi
cd "$(mktemp -d)"
"$prefix/bin/raytracer" default --headless --width 32 --height 18 --spp 1 -o x.png > /dev/null
[ -s x.png ]
# A scene that names files beside it (its OBJ models) renders from the installed copy too.
"$prefix/bin/raytracer" bunny --headless --width 32 --height 18 --spp 1 -o b.png > /dev/null
[ -s b.png ]
echo "install check: 1 passed, 0 failed"
