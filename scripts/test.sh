#!/usr/bin/env bash
# Sets up and builds (scripts/setup.sh, plus what the window tests need), then
# runs every test through ctest. CI runs exactly this (.ci/run).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh" xvfb xauth xdotool python3 python3-matplotlib
ctest --test-dir "$root/build" --output-on-failure --parallel 2
