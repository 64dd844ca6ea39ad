#!/usr/bin/env bash
# Installs what is missing (Debian/Ubuntu, as root or through sudo), then
# configures and builds the Release tree in build/. Safe to run again: it
# installs nothing that is there and rebuilds only what changed.
# Usage: scripts/setup.sh [extra packages...]
set -euo pipefail
usage="Usage: scripts/setup.sh [PACKAGE...]  installs what is missing (and PACKAGEs), then builds Release in build/"
for a in "$@"; do
  case "$a" in
    -h|--help) echo "$usage"; exit 0 ;;
    -*) echo "setup.sh: unknown option $a" >&2; echo "$usage" >&2; exit 2 ;;
  esac
done
root=$(cd "$(dirname "$0")/.." && pwd)

packages=(g++ cmake ninja-build pkg-config libsfml-dev libglm-dev libgtest-dev
          libtomlplusplus-dev libcli11-dev libstb-dev zlib1g-dev libtinyobjloader-dev libopenexr-dev fonts-dejavu-core "$@")

if command -v dpkg-query >/dev/null 2>&1; then
  missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing ${missing[*]}"
    sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
else
  echo "setup: not a Debian/Ubuntu system; install the dependencies as Setup.md says, then build with CMake." >&2
fi

generator=()
command -v ninja >/dev/null 2>&1 && [ ! -f "$root/build/CMakeCache.txt" ] && generator=(-G Ninja)
# CMake's own lines are hidden (its compiler checks, SFML's "Looking for
# gethostbyname"), but not the project's, which say what it builds or skips
# (rtpeer without Embree, the window without SFML), nor warnings and errors
# (on stderr).
# CI (CI=true) treats warnings as errors, as its other builds do (CMakePresets.json).
werror=()
[ "${CI:-}" = true ] && werror=(-DCMAKE_COMPILE_WARNING_AS_ERROR=ON)
cmake -S "$root" -B "$root/build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "${werror[@]}" | { grep -E "^-- raytracer: " | sed 's/^-- //' || true; }
# RT_TARGET=raytracer builds the program alone (scripts/render.sh); default: everything.
cmake --build "$root/build" --parallel ${RT_TARGET:+--target "$RT_TARGET"}
