#!/usr/bin/env python3
"""Area-light sampling: error against time for both strategies.

For each scene (default: scenes/default and scenes/original-next, at a small
size), renders a reference with many light samples and the same camera
samples (same seed and spp), so that the error measured is the light
sampler's alone; then each strategy (area, solid-angle) at 1, 4, 16 and 64
light samples, median render time of the repeats. The error is the RMSE of
the linear image against the reference, relative to the reference's mean,
and the RMSE in 8-bit PNG steps. Writes bench/results/lights/lights.csv and
prints the table.

    python3 bench/lights.py [--quick] [--app build/raytracer]
"""
import argparse
import csv
import math
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import pfm  # noqa: E402
from sweep import ensure_app, parse_raw, cpu_name, commit, quick_folder  # noqa: E402

FIELDS = ["scene", "width", "height", "spp", "strategy", "light_samples", "render_ms", "shadow_rays", "rel_rmse",
          "rmse_steps", "max_steps", "reference_light_samples", "cpu", "commit"]


def encode(v, white=1.0, gamma=2.2):
    """The PNG encoding of render/image.cpp: clamp(L^(1/gamma) / white) * 255, rounded."""
    e = (max(v, 0.0) ** (1.0 / gamma)) / white
    return int(min(1.0, e) * 255.0 + 0.5)


def render(app, scene, args, out):
    cmd = [app, scene, "--headless", "--stats", "-o", out] + args
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"lights: {' '.join(cmd)} failed:\n{r.stderr}")
    return parse_raw(r.stdout)


def errors(img, ref, white, gamma):
    n = len(ref)
    mean = sum(ref) / n
    mse = sum((a - b) ** 2 for a, b in zip(img, ref)) / n
    steps = [abs(encode(a, white, gamma) - encode(b, white, gamma)) for a, b in zip(img, ref)]
    return math.sqrt(mse) / mean, math.sqrt(sum(s * s for s in steps) / n), max(steps)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="tiny images, 1 repeat: a smoke test in seconds, "
                    "written to bench/results/quick/lights unless --out is given")
    ap.add_argument("--app", help="the raytracer executable (default: build/raytracer, built if missing)")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "lights"), help="output folder")
    ap.add_argument("--repeats", type=int, default=3, help="renders per setting, median time (default 3)")
    a = ap.parse_args()
    if a.quick and a.out == ap.get_default("out"):
        a.out = quick_folder("lights")
    print(f"lights: writing to {a.out}", flush=True)
    app, _ = ensure_app(a.app)
    size, spp, ref_n, repeats = (48, 1, 64, 1) if a.quick else (320, 4, 1024, a.repeats)
    counts = [1, 4] if a.quick else [1, 4, 16, 64]
    # (file, white, gamma) as the scenes' [render] tables have them.
    scenes = [("default", 1.0, 2.2), ("original-next", 2.0, 2.2)]
    os.makedirs(a.out, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for scene, white, gamma in scenes:
            base = ["--width", str(size), "--height", str(size * 9 // 16 if scene == "default" else size), "--spp", str(spp),
                    "--threads", "2"]
            ref_path = os.path.join(tmp, f"{scene}-ref.pfm")
            print(f"{scene}: reference, {ref_n} light samples", flush=True)
            render(app, scene, base + ["--light-samples", str(ref_n), "--light-strategy", "solid-angle"], ref_path)
            w, h, ref = pfm.read(ref_path)
            for strategy in ["area", "solid-angle"]:
                for n in counts:
                    times, raw = [], None
                    path = os.path.join(tmp, "x.pfm")
                    for _ in range(repeats):
                        raw = render(app, scene, base + ["--light-samples", str(n), "--light-strategy", strategy], path)
                        times.append(float(raw["render_ms"]))
                    _, _, img = pfm.read(path)
                    rel, steps, worst = errors(img, ref, white, gamma)
                    row = dict(scene=scene, width=w, height=h, spp=spp, strategy=strategy, light_samples=n,
                               render_ms=f"{statistics.median(times):.1f}", shadow_rays=raw["shadow"],
                               rel_rmse=f"{rel:.5f}", rmse_steps=f"{steps:.3f}", max_steps=worst,
                               reference_light_samples=ref_n, cpu=cpu_name(), commit=commit())
                    rows.append(row)
                    print(f"  {strategy:11s} n={n:3d}: {row['render_ms']:>8s} ms, relative RMSE {rel:.4f}, "
                          f"{steps:.2f} steps RMSE, worst {worst} steps", flush=True)
    with open(os.path.join(a.out, "lights.csv"), "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=FIELDS)
        wr.writeheader()
        wr.writerows(rows)
    print(f"wrote {os.path.join(a.out, 'lights.csv')}")


if __name__ == "__main__":
    main()
