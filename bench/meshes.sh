#!/usr/bin/env bash
# Triangle meshes against Embree and instancing against copies:
#   bench/meshes.sh [--quick] [--out DIR] [--app RAYTRACER] [--peer RTMESHPEER]
#                   [--isa sse2,avx2,avx512|all]
#   (default bench/results/meshes, build/raytracer, build/rtmeshpeer)
# --isa: the instruction-set copies to measure (app/isa.h), each a value of
#    the CSVs' isa column; all = every copy this CPU runs. Default: the copy
#    the app chooses (the widest). rtmeshpeer holds one copy, so a copy other
#    than sse2 runs build/rtmeshpeer_ISA, built here when missing or stale.
# 1. build/rtmeshpeer on the bunny (framed, and with scenes/bunny.toml's
#    camera) and on a UV sphere of about 1,000,000 triangles: camera rays at
#    1000 x 1000, 8 spp on 1 and 2 threads, builds, memory -> OUT/peer.csv.
# 2. scenes/herd.toml (1,000 instances of one cow) against the same scene
#    with each entry naming its own copy of the file (1,000 meshes loaded and
#    built): wall time, load, build and render ms, peak memory, 3 runs each
#    -> OUT/instancing.csv. The copies go to a temporary folder (180 MB).
# 3. The triangle series: UV spheres of 1,000 to 4,000,000 triangles, framed,
#    500 x 500 camera rays at 4 spp, 1 run each: cost per ray, build time
#    and memory against the triangle count, ours beside Embree
#    -> OUT/series.csv and its chart OUT/series.png / .svg (bench/meshes_plot.py;
#    one per copy, series_ISA.png, when more than one is measured).
# --quick: 200 x 200, 1 spp, 1 run, a 10,000-triangle sphere, 20 copies, a
#    series of 1,000 and 10,000 triangles (CI), written to
#    bench/results/quick/meshes unless --out is given.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out="$root/bench/results/meshes"
quick=0
out_given=0
peer="$root/build/rtmeshpeer"
peer_given=0
isa_spec=""
app="$root/build/raytracer"
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1; shift ;;
    --out) out=$2; out_given=1; shift 2 ;;
    --app) app=$2; shift 2 ;;
    --peer) peer=$2; peer_given=1; shift 2 ;;
    --isa) isa_spec=$2; shift 2 ;;
    -h|--help) sed -n 2,24p "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "meshes.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[ "$quick" = 1 ] && [ "$out_given" = 0 ] && out="$root/bench/results/quick/meshes"
echo "meshes: writing to $out"
[ -x "$app" ] || { echo "meshes.sh: $app is missing (build it: bash scripts/setup.sh)" >&2; exit 1; }
# The copies to run: the app's own choice by default, else each named one it
# accepts (it refuses a copy this CPU cannot run; "all" skips those).
if [ -z "$isa_spec" ]; then
  isas=$("$app" --version | sed -n 's/^instruction set \([a-z0-9]*\).*/\1/p')
elif [ "$isa_spec" = all ]; then
  isas=""
  for i in sse2 avx2 avx512; do "$app" --isa "$i" --version > /dev/null 2>&1 && isas="$isas $i"; done
else
  isas=${isa_spec//,/ }
  for i in $isas; do "$app" --isa "$i" --version > /dev/null || exit 1; done
fi
holds=$("$app" --version | sed -n 's/.*this binary holds //p')
# The peer of copy $1: rtmeshpeer is the baseline copy, rtmeshpeer_ISA the others.
peer_of() {
  if [ "$peer_given" = 1 ]; then echo "$peer"; return; fi
  local p="$root/build/rtmeshpeer"
  # A build of one copy (RT_NATIVE, MSVC) has no _ISA peers: its rtmeshpeer is that copy.
  case "$holds" in *,*) [ "$1" = sse2 ] || p="$root/build/rtmeshpeer_$1" ;; esac
  if [ -f "$root/build/build.ninja" ]; then  # built when missing or older than its sources
    cmake --build "$root/build" --target "$(basename "$p")" > /dev/null || true
  fi
  echo "$p"
}
for i in $isas; do
  p=$(peer_of "$i")
  [ -x "$p" ] || { echo "meshes.sh: $p is missing (it needs Embree: bash scripts/setup.sh libembree-dev)" >&2; exit 1; }
done
echo "meshes: instruction sets:$(printf ' %s' $isas)"
mkdir -p "$out"
size=(--width 1000 --height 1000 --spp 8 --runs 3); tris=1000000; copies=1000; runs=3
[ "$quick" = 1 ] && { size=(--width 200 --height 200 --spp 1 --runs 1); tris=10000; copies=20; runs=1; }
rm -f "$out/peer.csv"
for i in $isas; do
  p=$(peer_of "$i")
  "$p" "${size[@]}" --csv "$out/peer.csv"
  "$p" "${size[@]}" --camera scene --csv "$out/peer.csv"
  "$p" "${size[@]}" --model sphere --triangles "$tris" --csv "$out/peer.csv"
done

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/models"
python3 - "$root/scenes/herd.toml" "$tmp" "$copies" <<'PY'
import shutil, sys
src, tmp, copies = sys.argv[1], sys.argv[2], int(sys.argv[3])
text = open(src).read()
models = src.rsplit("/", 1)[0] + "/models"
blocks = text.split("\n[[mesh]]\n")
head, entries = blocks[0], blocks[1:copies + 1]
inst, copy = [head], [head]
for i, e in enumerate(entries):
    inst.append("\n[[mesh]]\n" + e.replace('file = "models/cow.obj"', f'file = "{models}/cow.obj"'))
    shutil.copy(f"{models}/cow.obj", f"{tmp}/models/cow{i}.obj")
    copy.append("\n[[mesh]]\n" + e.replace('file = "models/cow.obj"', f'file = "models/cow{i}.obj"'))
open(f"{tmp}/instanced.toml", "w").write("".join(inst) + "\n")
open(f"{tmp}/copies.toml", "w").write("".join(copy) + "\n")
PY
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
echo "scene,meshes,instances,triangles,run,wall_s,load_ms,build_ms,render_ms,peak_rss_kb,cpu,isa" > "$out/instancing.csv"
for i in $isas; do
for kind in instanced copies; do
  for r in $(seq "$runs"); do
    line=$( { /usr/bin/time -f "wall=%e" "$app" "$tmp/$kind.toml" --isa "$i" --headless --threads 2 --output "$tmp/o.png" --stats; } 2>&1 )
    wall=$(echo "$line" | sed -n 's/^wall=//p')
    raw=$(echo "$line" | sed -n 's/^raw *//p')
    meshes=$(echo "$line" | sed -n 's/^meshes *\([0-9]*\) files\{0,1\}, \([0-9]*\) instances\{0,1\}: \([0-9]*\) triangles.*/\1,\2,\3/p')
    get() { echo "$raw" | tr ' ' '\n' | sed -n "s/^$1=//p"; }
    echo "$kind,$meshes,$r,$wall,$(get load_ms),$(get build_ms),$(get render_ms),$(get peak_rss_kb),\"$cpu\",$i" >> "$out/instancing.csv"
  done
done
done
series=(1000 10000 100000 1000000 4000000)
[ "$quick" = 1 ] && series=(1000 10000)
rm -f "$out/series.csv"
for i in $isas; do
p=$(peer_of "$i")
for n in "${series[@]}"; do
  if [ "$quick" = 1 ]; then
    "$p" --model sphere --triangles "$n" --width 100 --height 100 --spp 1 --runs 1 --csv "$out/series.csv" > /dev/null
  else
    "$p" --model sphere --triangles "$n" --width 500 --height 500 --spp 4 --runs 1 --csv "$out/series.csv" > /dev/null
  fi
  echo "series: $n triangles done ($i)"
done
done
python3 "$root/bench/meshes_plot.py" "$out/series.csv"
echo "meshes: wrote $out/peer.csv, $out/instancing.csv, $out/series.csv and its chart"
