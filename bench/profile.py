#!/usr/bin/env python3
"""Where the time of one ray goes: perf profiles of raytracer builds, by part.

Runs each given build on the original scene (N = 0 and N = 700, 1000 x 1000,
8 spp, depth 3, 1 thread) under `perf record`, sums the samples of each
function into four parts, and writes profile.csv (one row per build, scene and
part: the share of samples and nanoseconds of one core per ray) and a chart,
profile.png and .svg, in the output folder.

  python3 bench/profile.py LABEL=BINARY [LABEL=BINARY ...] [--out DIR]

The parts, by function name: camera rays (sample pattern and camera), queries
(traversal and object tests together: the leaf tests are inlined into the
traversal, so the profile cannot part them), shading (surface data, light
loops, the recursion) and output and other (the PNG encode, loading, the
kernel). Functions are assigned by what they mostly do; in a build that inlines
the camera-ray code into its tile loop, the tile loop counts as camera rays.
Needs Linux perf; standard library only besides matplotlib for the chart.
"""
import argparse
import csv
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from sweep import cpu_name, parse_raw  # noqa: E402

PARTS = [
    ("camera rays", r"PixelRays|Camera::generate|cmj|render_tile|render_samples"),
    ("queries", r"Scene::(intersect|occluded)|Bvh::|sphere_candidate|intersect_sphere"),
    ("shading", r"direct_light|shade|trace|::surface|sphere_surface|LightView|sample_area"),
]
OTHER = "output and other"


def part_of(symbol):
    for name, pattern in PARTS:
        if re.search(pattern, symbol):
            return name
    return OTHER


def profile(binary, spheres):
    args = [os.path.join(ROOT, "scenes", "original.toml"), "--headless", "--spheres", str(spheres), "--threads", "1",
            "--stats"]
    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "perf.data")
        run = subprocess.run(["perf", "record", "-q", "-o", data, binary] + args + ["--output", os.path.join(tmp, "o.png")],
                             capture_output=True, text=True, check=True)
        raw = parse_raw(run.stdout)
        report = subprocess.run(["perf", "report", "-i", data, "--no-children", "--stdio", "--sort", "symbol"],
                                capture_output=True, text=True, check=True).stdout
    shares = {name: 0.0 for name, _ in PARTS}
    shares[OTHER] = 0.0
    for line in report.splitlines():
        m = re.match(r"\s*([0-9.]+)%\s+\[[.k]\]\s+(.*)", line)
        if m:
            shares[part_of(m.group(2))] += float(m.group(1)) / 100.0
    rays = sum(int(raw.get(k, 0)) for k in ("camera", "shadow", "bounce", "reflection", "refraction"))
    return shares, rays


def process_seconds(binary, spheres):
    """User + system CPU seconds of one whole run (median of 3)."""
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(3):
            out = subprocess.run(["/usr/bin/time", "-f", "%U %S", binary, os.path.join(ROOT, "scenes", "original.toml"),
                                  "--headless", "--spheres", str(spheres), "--threads", "1", "--output",
                                  os.path.join(tmp, "o.png")], capture_output=True, text=True, check=True)
            u, s = out.stderr.strip().splitlines()[-1].split()
            times.append(float(u) + float(s))
    return sorted(times)[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("builds", nargs="*", help="LABEL=BINARY: a raytracer build and its name in the chart")
    ap.add_argument("--out", default=os.path.join(HERE, "results", "profile"), help="output folder")
    ap.add_argument("--chart-only", action="store_true", help="redraw the chart from the folder's profile.csv")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    if a.chart_only:
        with open(os.path.join(a.out, "profile.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        return chart(rows, a.out)
    if not a.builds:
        ap.error("give at least one LABEL=BINARY (or --chart-only)")
    rows = []
    for spec in a.builds:
        label, binary = spec.split("=", 1)
        for n in (0, 700):
            shares, rays = profile(binary, n)
            seconds = process_seconds(binary, n)
            for part, share in shares.items():
                rows.append({"build": label, "n": n, "part": part, "share": f"{share:.4f}",
                             "ns_per_ray": f"{share * seconds * 1e9 / rays:.2f}", "process_s": f"{seconds:.3f}",
                             "rays": rays, "cpu": cpu_name()})
            print(f"{label} N={n}: {seconds:.2f} s of CPU, {rays} rays, "
                  + ", ".join(f"{p} {s * 100:.0f} %" for p, s in shares.items()), flush=True)
    with open(os.path.join(a.out, "profile.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    chart(rows, a.out)


def chart(rows, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    parts = [name for name, _ in PARTS] + [OTHER]
    bars = [(r["build"], str(r["n"])) for r in rows if r["part"] == parts[0]]
    fig, ax = plt.subplots(figsize=(7, 3.8))
    left = [0.0] * len(bars)
    for part in parts:
        vals = [float(next(r["ns_per_ray"] for r in rows if (r["build"], str(r["n"])) == b and r["part"] == part)) for b in bars]
        ax.barh([f"{b} (N = {n})" for b, n in bars], vals, left=left, label=part)
        left = [x + v for x, v in zip(left, vals)]
    for i, total in enumerate(left):
        ax.text(total + 1, i, f"{total:.0f} ns", va="center", fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("ns of one core per ray, whole process (original scene, 1 thread)")
    ax.set_xlim(0, max(left) * 1.15)
    ax.set_title(f"Where the time of one ray goes ({rows[0]['cpu']})", fontsize=10)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=4)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, f"profile.{ext}"), dpi=110)
    print(f"profile: wrote {out}/profile.csv and profile.png/.svg")


if __name__ == "__main__":
    main()
