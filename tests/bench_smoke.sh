#!/usr/bin/env bash
# Smoke test of the whole benchmark pipeline (run by ctest): the quick sweep,
# its resume, a SIGTERM mid-sweep, the charts, a tiny scale sweep and, when built, the Embree peer.
# It asserts that each step works and writes what it should, nothing about speed.
# Usage: tests/bench_smoke.sh RAYTRACER [RTPEER]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
app=$1
peer=${2:-}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# Every --quick writes apart from the committed results: the quick runs below
# run without --out in a copy of bench/ and scenes/, whose bench/results
# (outside results/quick, which git ignores) must come out as it went in.
tree="$out/tree"
mkdir -p "$tree"
tar -C "$root" --exclude='.venv-flip*' --exclude='.venv-mitsuba*' --exclude=__pycache__ --exclude=bench/results/quick -cf - .gitignore bench scenes | tar -C "$tree" -xf -
[ -d "$root/bench/.venv-flip" ] && ln -s "$root/bench/.venv-flip" "$tree/bench/.venv-flip"
[ -d "$root/bench/.venv-mitsuba" ] && ln -s "$root/bench/.venv-mitsuba" "$tree/bench/.venv-mitsuba"
results() { (cd "$tree" && find bench/results -path bench/results/quick -prune -o -type f -print | LC_ALL=C sort | xargs sha256sum); }
results > "$out/results.before"
q="$tree/bench/results/quick"

bash "$tree/bench/sweep.sh" --quick --app "$app"
ln -s "$q/sweep" "$out/sweep"
rows=$(($(wc -l < "$out/sweep/sweep.csv") - 1))
[ "$rows" -eq 15 ] || { echo "expected 15 rows, got $rows"; exit 1; }
[ "$(ls "$out/sweep/images" | wc -l)" -eq 15 ] || { echo "expected 15 images"; exit 1; }
bash "$root/bench/sweep.sh" --quick --app "$app" --out "$out/sweep" | grep -q "0 runs to do" || { echo "resume redid rows"; exit 1; }

# SIGTERM mid-sweep: exit 143, every finished row whole, no temporary image left.
bash "$root/bench/sweep.sh" --app "$app" --counts 0,0,0,0 --modes none --width 300 --height 300 --spp 4 --threads 1 \
  --out "$out/stop" > "$out/stop.log" 2>&1 & pid=$!
for _ in $(seq 600); do [ -f "$out/stop/sweep.csv" ] && [ "$(wc -l < "$out/stop/sweep.csv")" -ge 2 ] && break; sleep 0.05; done
kill -TERM "$pid"; status=0; wait "$pid" || status=$?
[ "$status" -eq 143 ] || { echo "sweep stopped with $status, not 143"; cat "$out/stop.log"; exit 1; }
fields=$(head -n 1 "$out/stop/sweep.csv" | tr ',' '\n' | wc -l)
awk -F, -v f="$fields" 'NF < f { bad = 1 } END { exit bad }' "$out/stop/sweep.csv" || { echo "a torn row"; exit 1; }
! ls -a "$out/stop/images" | grep -q '\.tmp$' || { echo "temporary image left"; exit 1; }

python3 "$root/tests/bench/estimate_check.py" "$root" > /dev/null || { python3 "$root/tests/bench/estimate_check.py" "$root"; echo "time-left estimate off"; exit 1; }
python3 "$root/bench/plot.py" "$out/sweep/sweep.csv"
# Charts are reproducible: redrawn from the same CSV, every file is the same.
mkdir "$out/again" && python3 "$root/bench/plot.py" "$out/sweep/sweep.csv" "$out/again" > /dev/null
for f in "$out"/again/*; do cmp -s "$f" "$out/sweep/$(basename "$f")" || { echo "chart $(basename "$f") differs when redrawn"; exit 1; }; done
# Every script answers --help (exit 0) and refuses an unknown option.
for s in bench/plot.py bench/sweep.py bench/scale.py bench/interrupt.py bench/lights.py bench/accuracy.py bench/accuracy_plot.py bench/merge.py bench/stability.py bench/meshes_plot.py bench/integrators.py bench/integrators_plot.py bench/clamp.py bench/mitsuba_depth.py bench/mitsuba_compare.py; do
  python3 "$root/$s" --help > /dev/null || { echo "$s --help failed"; exit 1; }
  ! python3 "$root/$s" --no-such-option > /dev/null 2>&1 || { echo "$s took an unknown option"; exit 1; }
done
for s in scripts/setup.sh scripts/test.sh scripts/tsan.sh scripts/fuzz.sh scripts/render.sh bench/sweep.sh bench/scale.sh bench/accuracy.sh bench/stability.sh bench/meshes.sh bench/integrators.sh bench/mitsuba.sh; do
  bash "$root/$s" --help > /dev/null || { echo "$s --help failed"; exit 1; }
done
for s in scripts/setup.sh scripts/test.sh scripts/tsan.sh scripts/fuzz.sh bench/sweep.sh bench/scale.sh bench/accuracy.sh bench/stability.sh bench/meshes.sh bench/integrators.sh bench/mitsuba.sh; do
  ! bash "$root/$s" --no-such-option > /dev/null 2>&1 || { echo "$s took an unknown option"; exit 1; }
done
# bench/README.md shows every script as a command: each one is executable.
for s in "$root"/scripts/*.sh "$root"/bench/*.sh "$root"/tests/*.sh "$root"/.ci/run; do
  [ -x "$s" ] || { echo "${s#"$root"/} is not executable (chmod +x)"; exit 1; }
done
for chart in build_time render_time time_saved percent_saved speedup tests_per_ray; do
  [ -s "$out/sweep/$chart.png" ] && [ -s "$out/sweep/$chart.svg" ] || { echo "missing chart $chart"; exit 1; }
done

# Slices: three slices of the quick sweep, merged, hold the unsliced sweep's runs (one row each);
# with a slice left out, merge.py names what is missing and fails.
for k in 1 2 3; do bash "$root/bench/sweep.sh" --quick --no-images --slice $k/3 --app "$app" --out "$out/slice$k" > /dev/null; done
python3 "$root/bench/merge.py" "$out"/slice{1,2,3}/sweep.csv > "$out/merged.csv" 2> /dev/null
/usr/bin/python3 - "$out/merged.csv" "$out/sweep/sweep.csv" <<'PY' || { echo "merged slices differ from the unsliced sweep"; exit 1; }
import csv, sys
key = ("n", "mode", "builder", "repeat", "width", "height", "spp")
a, b = ([tuple(r[k] for k in key) for r in csv.DictReader(open(p))] for p in sys.argv[1:3])
sys.exit(0 if sorted(a) == sorted(b) and len(a) == len(set(a)) == 15 else 1)
PY
! python3 "$root/bench/merge.py" "$out"/slice{1,3}/sweep.csv > /dev/null 2> "$out/merge.err" || { echo "merge.py accepted a missing slice"; exit 1; }
grep -q "runs missing" "$out/merge.err" || { echo "merge.py did not name the missing runs"; cat "$out/merge.err"; exit 1; }

# Whitted against path tracing: both integrators' runs, the chart, and a crossing on cornell.
bash "$tree/bench/integrators.sh" --quick --app "$app" > "$out/integrators.txt" || { cat "$out/integrators.txt"; exit 1; }
ln -s "$q/integrators" "$out/integrators"
[ "$(wc -l < "$out/integrators/integrators.csv")" -eq 17 ] && [ -s "$out/integrators/crossing.png" ] && [ -s "$out/integrators/crossings.csv" ] \
  || { echo "integrators benchmark incomplete"; exit 1; }

# The clamp as a method: every clamp at every sample count, the chart; a clamp of 1 is biased on cornell.
python3 "$tree/bench/clamp.py" --quick --app "$app" > "$out/clamp.txt" || { cat "$out/clamp.txt"; exit 1; }
[ "$(wc -l < "$q/clamp/clamp.csv")" -eq 33 ] && [ -s "$q/clamp/clamp.png" ] || { echo "clamp benchmark incomplete"; exit 1; }
/usr/bin/python3 - "$q/clamp/clamp.csv" <<'PY' || { echo "clamp: a clamp of 1 did not cut cornell's light"; exit 1; }
import csv, sys
rows = {(r["scene"], float(r["clamp"]), int(r["spp"])): r for r in csv.DictReader(open(sys.argv[1]))}
sys.exit(0 if float(rows[("cornell", 1.0, 8)]["bias"]) > float(rows[("cornell", 1.0, 8)]["noise"]) else 1)
PY

# Where methods fail: the stability program and its charts; the naive methods fail where ours hold.
bash "$root/bench/stability.sh" --rays 50 --out "$out/stability" --app "$(dirname "$app")/rtstability" > /dev/null
for chart in huge_sphere offsets refraction fresnel boxes box_cases; do [ -s "$out/stability/$chart.png" ] || { echo "missing stability chart $chart"; exit 1; }; done
# The committed stability charts are those of the committed CSV (the program
# is deterministic): redrawn from it by the matplotlib that drew them, every
# chart comes out byte for byte (box_cases.png once predated stability.py).
made_with=$(grep -o "Matplotlib v[0-9.]*" "$root/bench/results/stability/huge_sphere.svg" | head -n 1)
if [ "$made_with" = "Matplotlib v$(python3 -c 'import matplotlib; print(matplotlib.__version__)')" ]; then
  mkdir "$out/stability-committed" && cp "$root/bench/results/stability/stability.csv" "$out/stability-committed/"
  python3 "$root/bench/stability.py" "$out/stability-committed/stability.csv" > /dev/null
  for f in "$root"/bench/results/stability/*.png "$root"/bench/results/stability/*.svg; do
    cmp -s "$f" "$out/stability-committed/$(basename "$f")" || { echo "bench/results/stability/$(basename "$f") is not the chart of its CSV: bash bench/stability.sh"; exit 1; }
  done
fi
/usr/bin/python3 - "$out/stability/stability.csv" <<'PY' || { echo "stability: the naive methods did not fail where expected"; exit 1; }
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
huge = {r["method"]: float(r["worst"]) for r in rows if r["case"] == "huge_sphere" and float(r["param"]) > 1e6}
acne = {r["method"]: float(r["share"]) for r in rows if r["case"] == "acne" and float(r["param"]) >= 1e4 and r["distance"] == "0"}
boxes = {r["method"]: float(r["share"]) for r in rows if r["case"] == "box_far" and float(r["distance"]) >= 1e8}
fresnel = {}
for r in rows:
    if r["case"] == "fresnel":
        fresnel[r["method"]] = max(fresnel.get(r["method"], 0.0), float(r["worst"]))
if not (fresnel["Schlick (incident cosine)"] > 0.1 and fresnel["ours"] < 1e-5):
    sys.exit(1)
# Leaks: the fixed ulp step skipped gaps in small scenes, ours none at any scale; ours keeps gaps of a few ulps.
leak = {}
for r in rows:
    if r["case"] == "leak":
        leak[r["method"]] = max(leak.get(r["method"], 0.0), float(r["share"]))
gap = max(float(r["worst"]) for r in rows if r["case"] == "gap_ulps" and r["method"] == "ours")
tir = {r["method"]: float(r["share"]) for r in rows if r["case"] == "refract_critical" and float(r["param"]) <= 1e-7}
flat = {r["method"]: float(r["share"]) for r in rows if r["case"] == "box_case" and r["param"] == "1"}
if not (leak["ulp step (before)"] > 0.5 and leak["ours"] == 0 and gap < 16 and tir["Ray Tracing in One Weekend"] > 0.1
        and tir["ours"] == 0 and flat["plain slab test"] > 0.1 and flat["ours"] == 0):
    sys.exit(1)
sys.exit(0 if huge["textbook float"] > 100 * huge["ours"] and acne["fixed epsilon 1e-4"] > 0.1 and acne["ours"] == 0
         and boxes["plain slab test"] > 0.1 and boxes["ours"] == 0 else 1)
PY

# The sweep on the scene with area lights and glass, and the light-sampling table.
bash "$root/bench/sweep.sh" --quick --scene original-next --app "$app" --out "$out/next" > /dev/null
[ "$(($(wc -l < "$out/next/sweep.csv") - 1))" -ge 5 ] || { echo "original-next sweep incomplete"; exit 1; }
grep -q original-next "$out/next/sweep.csv" || { echo "original-next sweep does not name its scene"; exit 1; }
python3 "$tree/bench/lights.py" --quick --app "$app" > /dev/null
ln -s "$q/lights" "$out/lights"
[ "$(($(wc -l < "$out/lights/lights.csv") - 1))" -eq 8 ] || { echo "lights table incomplete"; exit 1; }
# Rendering to a budget beside its oracle: the tables and the chart.
bash "$tree/bench/budget.sh" --quick --app "$app" > "$out/budget.log" || { cat "$out/budget.log"; exit 1; }
grep -q "^| cornell | 0.30 |" "$q/budget/budget.md" || { cat "$q/budget/budget.md"; echo "no --time row"; exit 1; }
grep -q "^| cornell | 0.5 |" "$q/budget/budget.md" || { cat "$q/budget/budget.md"; echo "no --error row"; exit 1; }
[ -s "$q/budget/budget.png" ] && [ -s "$q/budget/frontier.csv" ] || { echo "no budget chart or frontier"; exit 1; }

# The accuracy sweep (references, errors, FLIP when it installs), its resume, its charts.
bash "$tree/bench/accuracy.sh" --quick --app "$app" > "$out/accuracy.log" || { cat "$out/accuracy.log"; exit 1; }
ln -s "$q/accuracy" "$out/accuracy"
# 38 runs of ours, and one of Mitsuba 3's path tracer where it installs (the sweep says when it cannot).
want=39; grep -q "^accuracy: Mitsuba 3 skipped" "$out/accuracy.log" && want=38
[ "$(($(wc -l < "$out/accuracy/accuracy.csv") - 1))" -eq "$want" ] || { cat "$out/accuracy.log"; echo "accuracy sweep incomplete"; exit 1; }
if [ "$want" = 39 ]; then  # Mitsuba's row: its variant named, its error against the same truth finite and below 1 spp's of ours
  /usr/bin/python3 - "$out/accuracy/accuracy.csv" <<'PY' || { echo "accuracy: no sound Mitsuba row"; exit 1; }
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
m = [r for r in rows if r["integrator"] == "mitsuba"]
ours1 = [float(r["rmse_truth"]) for r in rows if r["integrator"] == "path" and r["spp"] == "1"]
ok = len(m) == 1 and m[0]["isa"] in ("llvm_ad_rgb", "scalar_rgb") and float(m[0]["render_ms"]) > 0
ok = ok and math.isfinite(float(m[0]["rmse_truth"])) and float(m[0]["rmse_truth"]) < min(ours1)
sys.exit(0 if ok else 1)
PY
fi
bash "$tree/bench/accuracy.sh" --quick --app "$app" > "$out/accuracy2.log"
grep -q "0 runs to do" "$out/accuracy2.log" || { echo "accuracy resume redid rows"; exit 1; }
python3 "$root/bench/accuracy_plot.py" "$out/accuracy/accuracy.csv" > "$out/accuracy/tables.md"
for chart in error_vs_spp frontier truth_frontier; do
  [ -s "$out/accuracy/$chart.png" ] && [ -s "$out/accuracy/$chart.svg" ] || { echo "missing accuracy chart $chart"; exit 1; }
done
# Errors fall with samples: sobol's RMSE at 8 spp is below half its RMSE at 1 spp, for each integrator.
/usr/bin/python3 - "$out/accuracy/accuracy.csv" <<'PY' || { echo "accuracy: errors do not fall with samples"; exit 1; }
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ok = True
for integrator in ("whitted", "path"):
    rmse = {int(r["spp"]): float(r["rmse"]) for r in rows
            if r["integrator"] == integrator and r["sampler"] == "sobol" and r["light_samples"] == "1" and r["noise"] == "0.0"}
    ok = ok and rmse[8] < 0.5 * rmse[1]
sys.exit(0 if ok else 1)
PY

bash "$root/bench/scale.sh" --app "$app" --counts 1000,2000 --repeats 1 --width 16 --height 16 --out "$out/scale"
[ -s "$out/scale/cost_per_ray.png" ] && grep -q "per doubling of N" "$out/scale/slopes.txt" || { echo "scale sweep incomplete"; exit 1; }
# --isa all: rows of every copy this CPU runs, each named in the isa column,
# and with two or more a chart pair per copy and the speed-up chart.
copies=""
for i in sse2 avx2 avx512; do "$app" --isa "$i" --version > /dev/null 2>&1 && copies="$copies $i"; done
bash "$root/bench/scale.sh" --app "$app" --counts 1000,2000 --configs mix/sah --repeats 1 --width 16 --height 16 --isa all \
  --out "$out/scale-isa" > /dev/null
/usr/bin/python3 - "$out/scale-isa" $copies <<'PY' || { echo "scale --isa all: not a row and a chart per copy"; exit 1; }
import csv, os, sys
out, copies = sys.argv[1], sys.argv[2:]
rows = list(csv.DictReader(open(out + "/scale.csv")))
ok = sorted(r["isa"] for r in rows) == sorted(copies * 2)
if len(copies) > 1:
    names = [f"cost_per_ray_{i}.png" for i in copies] + [f"build_and_memory_{i}.png" for i in copies] + ["speedup_by_isa.png"]
    ok = ok and all(os.path.getsize(os.path.join(out, n)) > 0 for n in names)
sys.exit(0 if ok else 1)
PY
# The renderer's own peak memory, not the Python parent's (which read 48 MiB for every row).
/usr/bin/python3 - "$out/scale/scale.csv" <<'PY' || { echo "scale memory is not the renderer's"; exit 1; }
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
peaks = [int(r["max_rss_kb"]) for r in rows]
sys.exit(0 if rows and 0 < max(peaks) < 20 * 1024 else 1)
PY

if [ -n "$peer" ] && [ -x "$peer" ]; then
  # Options as raytracer's: --help exits 0, an unknown option is refused; scenes found by name from anywhere.
  "$peer" --help > /dev/null || { echo "rtpeer --help failed"; exit 1; }
  ! "$peer" --no-such-option > /dev/null 2>&1 || { echo "rtpeer took an unknown option"; exit 1; }
  (cd "$out" && "$peer" original --spheres 5 --width 8 --height 8 --spp 1 > /dev/null) || { echo "rtpeer did not find 'original'"; exit 1; }
  "$peer" "$root/scenes/original.toml" --spheres 50 --width 24 --height 24 --spp 1 --csv "$out/peer.csv" 2> "$out/peer.err" | tee "$out/peer.txt"
  # Progress per phase on stderr; the disagreement beside every ratio.
  [ "$(grep -c '^rtpeer: \[[1-6]/6\]' "$out/peer.err")" -eq 6 ] || { echo "rtpeer: no progress line per phase"; cat "$out/peer.err"; exit 1; }
  [ "$(grep -c 'ours/Embree' "$out/peer.txt")" -eq "$(grep -c 'ours/Embree [0-9.]*, disagreement [0-9.]* %' "$out/peer.txt")" ] \
    || { echo "rtpeer: a ratio without its disagreement"; exit 1; }
  # With Embree's rays from their origins (no tnear), the self-hits on the walls
  # are back where float rounding makes them (half the shadow rays on an AMD
  # EPYC, 0.1 % on the Xeon): rtpeer exits 3 exactly when more than 1 % disagree.
  status=0; "$peer" original --spheres 50 --width 24 --height 24 --spp 1 --embree-tnear 0 > "$out/peer0.txt" 2> "$out/peer0.err" || status=$?
  worst=$(grep -o 'disagreement [0-9.]* %' "$out/peer0.txt" | awk '{ if ($2 > m) m = $2 } END { print m + 0 }')
  if awk -v w="$worst" 'BEGIN { exit !(w > 1) }'; then
    [ "$status" -eq 3 ] && grep -q "did different work" "$out/peer0.err" || { echo "rtpeer: $worst % disagree, exit $status"; exit 1; }
  else
    [ "$status" -eq 0 ] || { echo "rtpeer: $worst % disagree, exit $status"; cat "$out/peer0.err"; exit 1; }
  fi
  # A header and six rows (camera, shadow, all; 1 thread and all); our packets equal our single rays.
  grep -q "ours/Embree" "$out/peer.txt" && [ "$(wc -l < "$out/peer.csv")" -eq 7 ] || { echo "peer output incomplete"; exit 1; }
  [ "$(grep -c "our packets equal our single rays" "$out/peer.txt")" -eq 4 ] || { echo "rtpeer: our packets differ from our single rays"; exit 1; }
  # Meshes beside Embree, and instancing against copies: every row, and the hits agree.
  bash "$tree/bench/meshes.sh" --quick --app "$app" --peer "$(dirname "$peer")/rtmeshpeer" > "$out/meshes.txt" || { cat "$out/meshes.txt"; exit 1; }
  ln -s "$q/meshes" "$out/meshes"
  [ "$(wc -l < "$out/meshes/peer.csv")" -eq 7 ] && [ "$(wc -l < "$out/meshes/instancing.csv")" -eq 3 ] && [ "$(wc -l < "$out/meshes/series.csv")" -eq 5 ] \
    && [ -s "$out/meshes/series.png" ] || { echo "meshes benchmark incomplete"; exit 1; }
  /usr/bin/python3 - "$out/meshes" <<'PY' || { echo "meshes: hits disagree with Embree, or instancing saved no memory"; exit 1; }
import csv, sys
peer = list(csv.DictReader(open(sys.argv[1] + "/peer.csv")))
inst = {r["scene"]: r for r in csv.DictReader(open(sys.argv[1] + "/instancing.csv"))}
ok = all(int(r["disagree"]) <= int(r["width"]) * int(r["height"]) * int(r["spp"]) // 10000 + 2 for r in peer)
ok = ok and inst["instanced"]["meshes"] == "1" and int(inst["copies"]["meshes"]) == 20
sys.exit(0 if ok else 1)
PY
fi

# Beside Mitsuba 3 (optional: the first run installs it from PyPI; where it
# cannot, mitsuba.sh says so and exits 0): the translation test, a diffuse
# floor under a rectangular light, direct light only, must agree within noise.
bash "$tree/bench/mitsuba.sh" --quick --app "$app" > "$out/mitsuba.log" 2>&1 || { cat "$out/mitsuba.log"; echo "ours and Mitsuba 3 differ on direct-rect"; exit 1; }
if grep -q "^mitsuba: skipped" "$out/mitsuba.log"; then
  cat "$out/mitsuba.log"
else
  grep -q "^direct-rect: .*: agrees$" "$out/mitsuba.log" || { cat "$out/mitsuba.log"; echo "no agreement line for direct-rect"; exit 1; }
  [ "$(($(wc -l < "$q/mitsuba/agreement.csv") - 1))" -eq 1 ] && [ -s "$q/mitsuba/agreement.md" ] || { echo "mitsuba: no CSV or table"; exit 1; }
  # What has no counterpart is said, not compared: a glass plane (a half-space of glass).
  printf '[materials]\nglass = { type = "dielectric", ior = 1.5 }\n[[plane]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\nmaterial = "glass"\n' > "$out/glass-plane.toml"
  bash "$tree/bench/mitsuba.sh" --scenes "$out/glass-plane.toml" --size 8 --spp 1 --app "$app" --out "$out/mitsuba-none" > "$out/mitsuba-none.log" 2>&1 || { cat "$out/mitsuba-none.log"; exit 1; }
  grep -q "^glass-plane: not compared: no counterpart for a dielectric plane" "$out/mitsuba-none.log" || { cat "$out/mitsuba-none.log"; echo "mitsuba: a glass plane was not refused"; exit 1; }
  # The LLVM search takes the newest of 16 or later and passes over a
  # library named without a version (llvm-14-dev's libLLVM.so).
  for case in "/x/libLLVM.so /x/libLLVM-14.so.1 /y/libLLVM-19.so.1:/y/libLLVM-19.so.1" "/x/libLLVM-14.so /x/libLLVM.so:"; do
    got=$(env -u DRJIT_LIBLLVM_PATH RT_LLVM_LIBS="${case%%:*}" bash "$tree/bench/mitsuba.sh" --env) || { echo "mitsuba: the LLVM search failed on ${case%%:*}"; exit 1; }
    echo "$got" | grep -qx "llvm=${case#*:}" || { echo "$got"; echo "mitsuba: the LLVM search on ${case%%:*} did not give '${case#*:}'"; exit 1; }
  done
  # Without an LLVM found, the accuracy sweep's worker runs scalar_rgb: the
  # JIT's own search may find an LLVM 15, which aborts at its first kernel.
  ready=$(env -u DRJIT_LIBLLVM_PATH "$tree/bench/.venv-mitsuba/bin/python" "$tree/bench/mitsuba_worker.py" < /dev/null 2> /dev/null || true)
  [ "$ready" = "ready scalar_rgb" ] || { echo "mitsuba: the worker without an LLVM said '$ready'"; exit 1; }
fi

# The quick runs left the committed results as they were.
results > "$out/results.after"
diff "$out/results.before" "$out/results.after" || { echo "a --quick run changed bench/results outside bench/results/quick"; exit 1; }
# A full run does not add rows of another size to a CSV (unless --append).
mix=(--counts 0 --modes none --repeats 1 --spp 1 --app "$app" --out "$out/mix")
bash "$root/bench/sweep.sh" "${mix[@]}" --width 16 --height 16 > /dev/null
! bash "$root/bench/sweep.sh" "${mix[@]}" --width 20 --height 16 > /dev/null 2> "$out/mix.err" || { echo "sweep mixed two sizes in one CSV"; exit 1; }
grep -q "holds rows of another width" "$out/mix.err" || { echo "sweep's refusal does not say why"; cat "$out/mix.err"; exit 1; }
bash "$root/bench/sweep.sh" "${mix[@]}" --width 20 --height 16 --append > /dev/null
[ "$(($(wc -l < "$out/mix/sweep.csv") - 1))" -eq 2 ] || { echo "sweep --append did not add the row"; exit 1; }
echo "bench smoke: 1 passed, 0 failed"
