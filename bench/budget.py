#!/usr/bin/env python3
"""--time against the scene's own settings at the same time (bench/budget.sh
runs this).

Per scene, at 128 x 128: a path-traced reference (Sobol', --ref-spp samples,
seed 1001; refs/ in the output folder, remade only when missing), the
scene file's own settings (their wall time is measured), and --time at that
same wall time and at each --budgets value. Each image's error is the
relative RMSE against the reference: sqrt(mean((x - r)^2)) / mean(r) over
pixels and channels (the reference's own noise is in it; ref_noise says how
much, from a second reference of another seed). Wall times are the whole
process's (load, pilots and render). One CSV row per run: scene, budget,
wall seconds, method, spp, the error the pilots predicted, the error
achieved; and a Markdown table beside it. Standard library only.
"""
import argparse
import csv
import math
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pfm  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = ["first", "cornell", "glass", "default", "original-next", "materials"]


def run(app, args):
    t0 = time.monotonic()
    p = subprocess.run([app] + args, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        raise SystemExit(f"budget: {' '.join(args)} failed: {p.stderr.strip()}")
    return wall, p.stdout


def rel_rmse(x, r):
    mean = sum(r) / len(r)
    return math.sqrt(sum((a - b) ** 2 for a, b in zip(x, r)) / len(r)) / mean if mean > 0 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--app", default=os.path.join(ROOT, "build", "raytracer"))
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "budget"))
    ap.add_argument("--scenes", default=",".join(SCENES))
    ap.add_argument("--budgets", default="1,10", help="seconds, comma-separated (default 1,10)")
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--ref-spp", type=int, default=4096)
    a = ap.parse_args()
    os.makedirs(os.path.join(a.out, "refs"), exist_ok=True)
    size = ["--width", str(a.size), "--height", str(a.size), "--headless"]
    rows = []
    for scene in a.scenes.split(","):
        refs = []
        for seed in (1001, 1002):
            ref = os.path.join(a.out, "refs", f"{scene}-{a.size}-{a.ref_spp}-{seed}.pfm")
            if not os.path.exists(ref):
                print(f"budget: reference {scene} seed {seed} ({a.ref_spp} spp)", flush=True)
                run(a.app, [scene] + size + ["--integrator", "path", "--sampler", "sobol", "--spp", str(a.ref_spp),
                                             "--seed", str(seed), "--output", ref])
            refs.append(pfm.read(ref)[2])
        r = [(x + y) / 2 for x, y in zip(*refs)]
        mean = sum(r) / len(r)
        ref_noise = math.sqrt(sum(((x - y) / 2) ** 2 for x, y in zip(*refs)) / len(r)) / mean
        img = os.path.join(a.out, "run.pfm")
        own_wall, _ = run(a.app, [scene] + size + ["--output", img])
        rows.append({"scene": scene, "budget": "own settings", "wall_s": f"{own_wall:.2f}", "method": "scene file's",
                     "spp": "", "predicted": "", "error": f"{rel_rmse(pfm.read(img)[2], r):.4g}",
                     "ref_noise": f"{ref_noise:.3g}"})
        print(rows[-1], flush=True)
        for budget in [own_wall] + [float(b) for b in a.budgets.split(",")]:
            wall, out = run(a.app, [scene] + size + ["--time", f"{budget:.3f}", "--output", img])
            m = re.search(r"chose (.*?), (\d+) spp: estimated error ([\d.]+) %", out)
            stopped = re.search(r"stopped at (\d+) of", out)
            rows.append({"scene": scene, "budget": f"{budget:.2f}", "wall_s": f"{wall:.2f}",
                         "method": m.group(1) if m else "?",
                         "spp": stopped.group(1) if stopped else (m.group(2) if m else ""),
                         "predicted": f"{float(m.group(3)) / 100:.4g}" if m else "",
                         "error": f"{rel_rmse(pfm.read(img)[2], r):.4g}", "ref_noise": f"{ref_noise:.3g}"})
            print(rows[-1], flush=True)
    os.remove(os.path.join(a.out, "run.pfm"))
    info = {}
    for line in open("/proc/cpuinfo"):
        k, _, v = line.partition(":")
        info.setdefault(k.strip(), v.strip())
    cpu = f"{info.get('model name', '?')} (family {info.get('cpu family', '?')}, model {info.get('model', '?')})"
    fields = ["scene", "budget", "wall_s", "method", "spp", "predicted", "error", "ref_noise"]
    with open(os.path.join(a.out, "budget.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(a.out, "budget.md"), "w") as f:
        f.write(f"--time beside the scene's own settings, {a.size} x {a.size}, reference {a.ref_spp} spp x 2 seeds; "
                f"{cpu}; {time.strftime('%Y-%m-%d')}.\n\n| " + " | ".join(fields) + " |\n|" + "---|" * len(fields) +
                "\n")
        for row in rows:
            f.write("| " + " | ".join(row[k] for k in fields) + " |\n")
    print(f"budget: wrote {a.out}/budget.csv and budget.md")


if __name__ == "__main__":
    main()
