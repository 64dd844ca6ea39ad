#!/usr/bin/env bash
# Our path tracer beside Mitsuba 3: every shipped scene and the analytic ones
# translated into Mitsuba's scene dictionary, rendered by both, compared
# within noise (bench/mitsuba_compare.py says how; docs/mitsuba.md what maps to
# what). Optional, like Embree and FLIP: the first run installs mitsuba
# 3.9.1 and numpy from PyPI into bench/.venv-mitsuba and says so; where that
# cannot be done it says why and exits 0 without comparing.
#   --quick        seconds: the translation test (direct-rect, 64 x 64)
#   --efficiency   time and error against a path-traced truth (made once,
#                  as the accuracy sweep makes its own), Mitsuba's
#                  llvm_ad_rgb where an LLVM 16 or later is found (Debian's
#                  libllvm19; 15 aborts), else scalar_rgb
#   --out DIR      where the CSV and tables go (default bench/results/mitsuba,
#                  bench/results/quick/mitsuba with --quick)
#   --env          install if needed, then print python=PATH and llvm=PATH
#                  (empty: none found) and stop; bench/accuracy.py runs
#                  Mitsuba's path tracer through it
# Also --scenes, --size, --spp, --app, --variant, --keep, and for
# --efficiency --threads, --repeats, --ref-spp: passed to
# bench/mitsuba_compare.py, whose --help says what each does.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
usage="Usage: bench/mitsuba.sh [--quick] [--efficiency] [--env] [--out DIR] [--scenes A,B] [--size N] [--spp N] [--app PATH]"
args=() quick=0 out="" env_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) echo "$usage"; sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --env) env_only=1 ;;
    --quick) quick=1; args+=("$1") ;;
    --out) out=$2; shift ;;
    --out=*) out=${1#--out=} ;;
    --efficiency|--scenes|--scenes=*|--size|--size=*|--spp|--spp=*|--app|--app=*|--variant|--variant=*|--threads|--threads=*|--ref-spp|--ref-spp=*|--repeats|--repeats=*|--keep)
      args+=("$1")
      case "$1" in --efficiency|--keep|*=*) ;; *) args+=("$2"); shift ;; esac ;;
    *) echo "mitsuba.sh: unknown option $1" >&2; echo "$usage" >&2; exit 2 ;;
  esac
  shift
done
[ -n "$out" ] || { [ "$quick" = 1 ] && out="$here/results/quick/mitsuba" || out="$here/results/mitsuba"; }

venv="$here/.venv-mitsuba"
py="$venv/bin/python"
if ! "$py" -c "import mitsuba, numpy" 2> /dev/null; then
  echo "mitsuba: installing mitsuba 3.9.1 and numpy from PyPI into $venv (once)"
  rm -rf "$venv"
  if ! { python3 -m venv "$venv" && "$py" -m pip install -q mitsuba==3.9.1 numpy; } > "$venv.log" 2>&1 \
     || ! "$py" -c "import mitsuba, numpy" >> "$venv.log" 2>&1; then
    echo "mitsuba: skipped: could not install Mitsuba 3 (see $venv.log)"
    rm -rf "$venv"
    exit 0
  fi
fi

# Dr.Jit's LLVM backend needs LLVM 16 or later; the newest one found is used.
# RT_LLVM_LIBS: the libraries to choose from instead of those installed (the
# smoke test's). A name without a version (llvm-14-dev's libLLVM.so) is
# passed over: its grep finds no digits, which under pipefail had stopped
# the script where no LLVM 16 or later sorted before it.
if [ -z "${DRJIT_LIBLLVM_PATH:-}" ]; then
  llvm_libs=${RT_LLVM_LIBS-$(ls /usr/lib/*-linux-gnu/libLLVM*.so* /usr/lib/llvm-*/lib/libLLVM*.so* 2> /dev/null || true)}
  for lib in $(printf '%s\n' $llvm_libs | sort -V -r); do
    v=$(basename "$lib" | grep -o '[0-9]\+' | head -n 1 || true)
    if [ "${v:-0}" -ge 16 ]; then export DRJIT_LIBLLVM_PATH=$lib; break; fi
  done
fi

if [ "$env_only" = 1 ]; then echo "python=$py"; echo "llvm=${DRJIT_LIBLLVM_PATH:-}"; exit 0; fi

app="$root/build/raytracer"
[ -x "$app" ] || printf '%s\n' "${args[@]}" | grep -q -- '--app' || { echo "mitsuba: building $app"; bash "$root/scripts/setup.sh" > /dev/null; }
exec "$py" "$here/mitsuba_compare.py" --out "$out" "${args[@]}"
