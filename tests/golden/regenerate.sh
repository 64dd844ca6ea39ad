#!/usr/bin/env bash
# Re-renders the golden images that tests/test_render.cpp compares against:
# NAME.png (compared within a step of 8-bit rounding) and, in bits.txt, the
# FNV-1a hash of the linear float image's bits (compared exactly: every
# build, whatever its instruction set, must give these bits).
# Run it only after a change that is meant to change the pictures, look at the
# new images, and commit them with a message that says why they changed.
# Usage: tests/golden/regenerate.sh [path/to/raytracer]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
app=${1:-$here/../../build/raytracer}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
: > "$tmp/bits.txt"
for scene in default original original-next cornell; do
  "$app" "$here/../../scenes/$scene.toml" --headless --width 96 --height 72 --spp 4 --output "$here/$scene.png"
  "$app" "$here/../../scenes/$scene.toml" --headless --width 96 --height 72 --spp 4 --output "$tmp/$scene.pfm"
  python3 - "$tmp/$scene.pfm" "$scene" >> "$tmp/bits.txt" <<'PY'
import struct, sys
data = open(sys.argv[1], 'rb').read()
# "PF\n<w> <h>\n-1\n" then little-endian float rows, bottom row first.
parts = data.split(b'\n', 3)
w, h = map(int, parts[1].split())
rows = parts[3]
stride = w * 12
top_first = b''.join(rows[y * stride:(y + 1) * stride] for y in reversed(range(h)))
v = 0xcbf29ce484222325
for byte in top_first:
    v = ((v ^ byte) * 0x100000001b3) & 0xffffffffffffffff
print(sys.argv[2], format(v, '016x'))
PY
done
mv "$tmp/bits.txt" "$here/bits.txt"
