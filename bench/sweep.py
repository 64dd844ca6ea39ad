#!/usr/bin/env python3
"""The batch benchmark sweep (bench/sweep.sh runs this).

Runs `raytracer` once per (repeat, N, mode, builder) as a separate process at
the original's settings, appends one CSV row per finished run (flushed and
synced, so an interruption loses at most the run in progress; SIGINT, SIGTERM
and SIGHUP stop the run in progress cleanly and exit 128 + signal), saves every
image, shows progress with an estimate of the time left, and on a second call
with the same output folder skips the rows already there. Standard library only.
"""
import argparse
import csv
import math
import os
import platform
import re
import shlex
import signal
import subprocess
import sys
import time

import slices

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

FIELDS = [
    "n", "mode", "builder", "leaf", "repeat", "width", "height", "spp", "depth", "threads_arg", "threads",
    "load_ms", "build_ms", "render_ms", "total_ms",
    "rays", "camera_rays", "shadow_rays", "reflection_rays", "refraction_rays", "box_tests", "object_tests",
    "objects", "direct", "nodes", "tree_depth", "sah_cost", "structure_bytes",
    "image", "scene", "cpu", "cores", "compiler", "flags", "isa", "ftz", "commit", "date",
]
KEY = ("n", "mode", "builder", "leaf", "repeat", "width", "height", "spp", "depth", "threads_arg", "scene")


def cpu_name():
    """The model name with its family and model numbers, as "AMD EPYC (family
    25, model 1)": these machines share a model name across generations."""
    info = {}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key, _, value = line.partition(":")
                key = key.strip()
                if key in ("model name", "cpu family", "model") and key not in info:
                    info[key] = value.strip()
                if not line.strip():
                    break
    except OSError:
        pass
    name = info.get("model name") or platform.processor() or platform.machine()
    if "cpu family" in info and "model" in info:
        name += f" (family {info['cpu family']}, model {info['model']})"
    return name


def build_info(build_dir):
    """Compiler and flags from the CMake cache of the build that made the app."""
    compiler, flags = "unknown", "unknown"
    cache = os.path.join(build_dir, "CMakeCache.txt")
    if os.path.exists(cache):
        values = {}
        with open(cache) as f:
            for line in f:
                m = re.match(r"^([A-Za-z_]+):[A-Z]+=(.*)$", line.strip())
                if m:
                    values[m.group(1)] = m.group(2)
        cxx = values.get("CMAKE_CXX_COMPILER", "c++")
        try:
            compiler = subprocess.run([cxx, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
        except (OSError, IndexError):
            compiler = cxx
        build_type = values.get("CMAKE_BUILD_TYPE", "")
        flags = " ".join(x for x in [values.get("CMAKE_CXX_FLAGS", ""),
                                     values.get("CMAKE_CXX_FLAGS_" + build_type.upper(), ""),
                                     "RT_NATIVE=" + values.get("RT_NATIVE", "?"),
                                     "RT_STATS=" + values.get("RT_STATS", "?")] if x)
    return compiler, flags


def commit():
    try:
        out = subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"], capture_output=True, text=True)
        return out.stdout.strip() or "unknown"
    except OSError:
        return "unknown"


def quick_folder(name):
    """Where a --quick run writes unless given --out: bench/results/quick/NAME,
    which git ignores, so that a smoke run never touches the committed results."""
    return os.path.join(HERE, "results", "quick", name)


def refuse_to_mix(csv_path, run, tool, scenes=None, append=False):
    """Exits with a message when csv_path already holds rows of another run:
    a column of `run` ({column: value}: size, CPU, commit...) with another
    value there, or (scenes given) another set of scenes. Charts drawn from
    mixed rows would be wrong under their own titles; --append allows it."""
    if append or not os.path.exists(csv_path):
        return
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return
    fix = "give another --out, or --append to add to them anyway"
    for column, value in run.items():
        other = sorted({r.get(column, "") for r in rows} - {str(value)})
        if other:
            sys.exit(f"{tool}: {csv_path} holds rows of another {column} ({', '.join(other[:3])}), "
                     f"this run's is {value}: {fix}")
    if scenes is not None:
        have = sorted({r.get("scene", "") for r in rows})
        if have != sorted(scenes):
            sys.exit(f"{tool}: {csv_path} holds rows of the scenes {', '.join(have)}, this run's are "
                     f"{', '.join(sorted(scenes))}: {fix}")


def ensure_app(path):
    if path:
        if not os.path.exists(path):
            sys.exit(f"sweep: no executable at {path}")
        return os.path.abspath(path), os.path.dirname(os.path.abspath(path))
    app = os.path.join(ROOT, "build", "raytracer")
    if not os.path.exists(app):
        print("sweep: building the app (Release) with scripts/setup.sh", flush=True)
        subprocess.run(["bash", os.path.join(ROOT, "scripts", "setup.sh")], check=True)
    return app, os.path.join(ROOT, "build")


def isa_list(app, spec):
    """The copies (app/isa.h) a benchmark runs: spec is "" (the app's own
    choice, no --isa given), "all" (every copy this CPU runs, asked of the
    app: it refuses the others) or a comma-separated list, each checked."""
    if not spec:
        return [""]
    names = ["sse2", "avx2", "avx512"] if spec == "all" else [x.strip() for x in spec.split(",") if x.strip()]
    runs = []
    for isa in names:
        p = subprocess.run([app, "--isa", isa, "--version"], capture_output=True, text=True)
        if p.returncode == 0:
            runs.append(isa)
        elif spec != "all":
            sys.exit(f"--isa {isa}: {p.stderr.strip() or 'refused by ' + app}")
    return runs


def parse_raw(stdout):
    for line in stdout.splitlines():
        if line.startswith("raw "):
            return dict(kv.split("=", 1) for kv in line.split()[1:])
    raise RuntimeError("no 'raw' line in the output of --stats")


def run_stats(cmd):
    """Runs the app's command line cmd (with --stats) and returns its 'raw'
    figures; raises with the command and its stderr when it fails."""
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}): {p.stderr.strip()}")
    return parse_raw(p.stdout)


def fmt_time(s):
    s = int(s)
    return f"{s // 3600}h{s // 60 % 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


def expected_cost(mode, n):
    """Relative cost of one run, the shape of the committed sweep: without a
    structure, linear in N (the 700 spheres cost about 5 times the walls, shading
    and camera rays of N = 0); with one, nearly flat (a slowly growing log)."""
    return 1.0 + n / 150.0 if mode == "none" else 1.0 + 0.25 * math.log2(1.0 + n / 100.0)


def estimate_left(spent, remaining):
    """Seconds left: a configuration already run takes its mean; any other, its
    expected cost times seconds per unit of cost, fitted over the runs of its
    mode (else over all runs). spent: {(mode, builder, n): [seconds]}."""
    def per_unit(rows):
        cost = sum(expected_cost(m, n) * len(v) for (m, _, n), v in rows)
        return sum(sum(v) for _, v in rows) / cost if cost else 0.0
    every = per_unit(spent.items())
    left = 0.0
    for n, mode, builder in remaining:
        same = spent.get((mode, builder, n))
        if same:
            left += sum(same) / len(same)
            continue
        of_mode = [(k, v) for k, v in spent.items() if k[0] == mode]
        left += (per_unit(of_mode) if of_mode else every) * expected_cost(mode, n)
    return left


# SIGINT, SIGTERM and SIGHUP: passed on to the run in progress (which removes
# its temporary image and exits 128 + signal); the sweep then stops with the
# same status, every finished row kept.
STOP = {"signal": 0, "child": None}


def on_signal(sig, _frame):
    STOP["signal"] = sig
    child = STOP["child"]
    if child is not None and child.poll() is None:
        child.send_signal(sig)


def run_child(cmd):
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    STOP["child"] = proc
    out, err = proc.communicate()
    STOP["child"] = None
    return proc.returncode, out, err


def main():
    for sig in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None)):
        if sig is not None:
            signal.signal(sig, on_signal)
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--app", help="raytracer executable (default: build/raytracer, built when missing)")
    p.add_argument("--scene", default="original", help="scene name or file: original (the default), original-next (its lights as sphere lights, its largest mirror glass), or any")
    p.add_argument("--from", dest="first", type=int, default=0, help="first sphere count (default 0)")
    p.add_argument("--to", dest="last", type=int, default=700, help="last sphere count (default 700)")
    p.add_argument("--step", type=int, default=10, help="step of the sphere count (default 10)")
    p.add_argument("--counts", help="explicit comma-separated sphere counts (overrides --from/--to/--step)")
    p.add_argument("--modes", default="none,bvh,mix", help="structure modes (default none,bvh,mix)")
    p.add_argument("--builders", default="median,sah", help="BVH builders for bvh and mix (default median,sah)")
    p.add_argument("--leaf", type=int, default=0, help="most objects per leaf (default: the app's)")
    p.add_argument("--repeats", type=int, default=3, help="runs of each configuration (default 3)")
    p.add_argument("--width", type=int, default=1000)
    p.add_argument("--height", type=int, default=1000)
    p.add_argument("--spp", type=int, default=8, help="samples per pixel (default 8)")
    p.add_argument("--depth", type=int, default=3, help="reflection depth (default 3)")
    p.add_argument("--threads", type=int, default=0, help="threads per run (default 0: all hardware threads)")
    p.add_argument("--out", default=os.path.join(HERE, "results", "sweep"), help="output folder (CSV and images)")
    p.add_argument("--no-images", action="store_true", help="do not keep the images")
    p.add_argument("--append", action="store_true",
                   help="add to a CSV that holds rows of another size, scene, CPU or commit (refused without it)")
    p.add_argument("--quick", action="store_true",
                   help="smoke test: N = 0, 350, 700, all modes and builders, 1 repeat, 160 x 160, 2 spp; "
                        "written to bench/results/quick/sweep unless --out is given")
    slices.add_option(p)
    a = p.parse_args()
    if a.quick:
        a.counts, a.repeats, a.width, a.height, a.spp = "0,350,700", 1, 160, 160, 2
        if a.out == p.get_default("out"):
            a.out = quick_folder("sweep")

    counts = [int(x) for x in a.counts.split(",")] if a.counts else list(range(a.first, a.last + 1, a.step))
    modes = [m for m in a.modes.split(",") if m]
    builders = [b for b in a.builders.split(",") if b]
    app, build_dir = ensure_app(a.app)
    os.makedirs(os.path.join(a.out, "images"), exist_ok=True)
    csv_path = os.path.join(a.out, "sweep.csv")

    done = set()
    if os.path.exists(csv_path):
        with open(csv_path, newline="") as f:
            for row in csv.DictReader(f):
                done.add(tuple(row[k] for k in KEY))

    plan = []
    for rep in range(1, a.repeats + 1):
        for n in counts:  # modes interleaved at each N, so machine noise hits them alike
            for mode in modes:
                for builder in (["-"] if mode == "none" else builders):
                    key = (str(n), mode, builder, str(a.leaf), str(rep), str(a.width), str(a.height), str(a.spp),
                           str(a.depth), str(a.threads), a.scene)
                    plan.append((n, mode, builder, rep, key))
    runs = [r for r in slices.take(plan, [r[4] for r in plan], a.slice, csv_path, KEY) if r[4] not in done]
    total = len(runs)
    print(f"sweep: {total} runs to do ({len(done)} already in {csv_path})", flush=True)
    if total == 0:
        return 0

    compiler, flags = build_info(build_dir)
    machine = {"cpu": cpu_name(), "cores": os.cpu_count(), "compiler": compiler, "flags": flags, "commit": commit()}
    refuse_to_mix(csv_path, {"width": a.width, "height": a.height, "spp": a.spp, "scene": a.scene, "cpu": machine["cpu"],
                             "commit": machine["commit"]}, "sweep", append=a.append)
    new_file = not os.path.exists(csv_path) or os.path.getsize(csv_path) == 0
    spent = {}  # seconds per (mode, n) so far, for the estimate
    start = time.time()
    with open(csv_path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        if new_file:
            w.writeheader()
        for i, (n, mode, builder, rep, key) in enumerate(runs):
            name = f"{mode}-{builder}-N{n:07d}-{a.width}x{a.height}-spp{a.spp}-r{rep}.png"
            image = os.path.join(a.out, "images", name)
            cmd = [app, a.scene, "--headless", "--stats", "--spheres", str(n), "--structure", mode,
                   "--width", str(a.width), "--height", str(a.height), "--spp", str(a.spp), "--depth", str(a.depth),
                   "--threads", str(a.threads), "--output", image]
            if mode != "none":
                cmd += ["--bvh", builder]
            if a.leaf:
                cmd += ["--leaf", str(a.leaf)]
            t0 = time.time()
            if STOP["signal"] == 0:
                returncode, stdout, stderr = run_child(cmd)
            wall = time.time() - t0
            if STOP["signal"]:
                print(f"sweep: stopped by signal {STOP['signal']}; {i} finished rows of this call kept in {csv_path}",
                      flush=True)
                return 128 + STOP["signal"]
            if returncode != 0:
                sys.exit(f"sweep: run failed ({returncode}): {shlex.join(cmd)}\n{stderr}")
            raw = parse_raw(stdout)
            rays = sum(int(raw.get(k, 0)) for k in ("camera", "shadow", "bounce", "reflection", "refraction"))
            row = {
                "n": n, "mode": mode, "builder": builder, "leaf": a.leaf, "repeat": rep, "width": a.width,
                "height": a.height, "spp": a.spp, "depth": a.depth, "threads_arg": a.threads, "threads": raw["threads"],
                "load_ms": raw["load_ms"], "build_ms": raw["build_ms"], "render_ms": raw["render_ms"],
                "total_ms": f"{float(raw['build_ms']) + float(raw['render_ms']):.3f}",
                "rays": rays, "camera_rays": raw["camera"], "shadow_rays": raw["shadow"],
                "reflection_rays": raw["reflection"], "refraction_rays": raw["refraction"],
                "box_tests": raw["box_tests"], "object_tests": raw["object_tests"], "objects": raw["objects"],
                "direct": raw["direct"], "nodes": raw["nodes"], "tree_depth": raw["depth"], "sah_cost": raw["sah"],
                "structure_bytes": raw["structure_bytes"], "image": "" if a.no_images else os.path.relpath(image, a.out),
                "scene": a.scene, "isa": raw.get("isa", ""), "ftz": raw.get("ftz", ""),
                "date": time.strftime("%Y-%m-%dT%H:%M:%S"), **machine,
            }
            w.writerow(row)
            f.flush()
            os.fsync(f.fileno())
            if a.no_images and os.path.exists(image):
                os.remove(image)
            spent.setdefault((mode, builder, n), []).append(wall)
            left = estimate_left(spent, [(n2, m2, b2) for (n2, m2, b2, _, _) in runs[i + 1:]])
            print(f"[{i + 1}/{total}] N={n} {mode}/{builder} rep {rep}: {float(raw['render_ms']) / 1e3:.2f} s render, "
                  f"{float(raw['build_ms']):.3f} ms build; elapsed {fmt_time(time.time() - start)}, "
                  f"about {fmt_time(left)} left", flush=True)
    print(f"sweep: wrote {csv_path}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
