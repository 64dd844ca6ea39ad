#!/usr/bin/env bash
# ThreadSanitizer check of the renderer and the preview window: builds the
# app with -fsanitize=thread in build-tsan/, renders headless on 2 threads
# (the original scene with 20,000 spheres and the bunny: threaded BVH builds),
# drives a real window under Xvfb (drag, O, B, +, R, H, S, -, wheel, live
# reloads: one finished, one slow one cancelled by the next save, Esc) and
# prints the races found in our code.
# Races that TSan reports inside Mesa's software rasterizer (its own threads,
# at GL context teardown) are suppressed by tests/tsan.supp.
# Needs what scripts/test.sh installs (xvfb, xdotool).
set -euo pipefail
usage="Usage: scripts/tsan.sh  the renderer and the preview window under ThreadSanitizer (no arguments)"
case "${1:-}" in
  "") ;;
  -h|--help) echo "$usage"; exit 0 ;;
  *) echo "tsan.sh: unknown argument $1" >&2; echo "$usage" >&2; exit 2 ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build-tsan"
cmake --preset tsan -S "$root" >/dev/null  # CMakePresets.json
cmake --build "$build" --target raytracer --parallel
out=$(mktemp -d)
cp "$root/scenes/default.toml" "$out/live.toml"
cat > "$out/drive.sh" <<EOS
cd "$out"
export TSAN_OPTIONS="halt_on_error=0 suppressions=$root/tests/tsan.supp"
"$build/raytracer" live.toml --width 320 --height 180 --spp 16 > "$out/stdout.txt" 2>> "$out/tsan.txt" & pid=\$!
w=\$(timeout 60 xdotool search --sync --onlyvisible --name raytracer | head -n 1)
sleep 2
xdotool mousemove --window \$w 100 100 mousedown 1 mousemove --window \$w 140 110 mousemove --window \$w 180 120 mouseup 1
sleep 2
for k in o b plus r h s minus b b; do xdotool windowfocus --sync \$w key \$k; sleep 1.5; done
xdotool click --window \$w 4; sleep 1
# Live reloads on the loader thread beside the render: one that finishes,
# then a slow one (200,000 more spheres) replaced by the next save.
cp live.toml next.toml; echo "# saved again" >> next.toml; mv next.toml live.toml; sleep 2
cp live.toml next.toml; printf '[[random_spheres]]\ncount = 200000\nmin = [-3, 0, 0]\nmax = [3, 2, 6]\nradius = 0.01\nmaterial = "red"\n' >> next.toml
mv next.toml live.toml; sleep 0.4
cp "$root/scenes/default.toml" next.toml; mv next.toml live.toml; sleep 2
xdotool windowfocus --sync \$w key Escape
wait \$pid
EOS
status=0
TSAN_OPTIONS="halt_on_error=0 suppressions=$root/tests/tsan.supp" "$build/raytracer" original --headless --threads 2 \
  --spheres 20000 --width 96 --height 96 --spp 2 -o "$out/headless.png" > "$out/headless.txt" 2> "$out/tsan.txt" || status=$?
# The bunny: its mesh's BVH and the scene's build on 2 threads (20,000 spheres
# above and 69,451 triangles here are past the size where builds share out).
TSAN_OPTIONS="halt_on_error=0 suppressions=$root/tests/tsan.supp" "$build/raytracer" bunny --headless --threads 2 \
  --width 48 --height 48 --spp 1 -o "$out/bunny.png" >> "$out/headless.txt" 2>> "$out/tsan.txt" || status=$?
xvfb-run -a -s '-screen 0 1024x768x24' bash "$out/drive.sh" || status=$?
# drive.sh appended the window's report to the same log (2>>).
races=$(grep -c "WARNING: ThreadSanitizer" "$out/tsan.txt" || true)
echo "tsan: exit status $status, $races report(s) outside the suppressions; the log is $out/tsan.txt"
[ "$status" -eq 0 ] && [ "$races" -eq 0 ]
