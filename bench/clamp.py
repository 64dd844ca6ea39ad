#!/usr/bin/env python3
"""The path tracer's --clamp as a method of its own: its bias and its noise
against the path-traced truth at each sample count, and its time.

For each scene (cornell, glass), at 96 pixels wide (the scene's aspect):
  - the truth: the unclamped path tracer's reference, made as
    bench/integrators.py makes it: the mean of two renders with the Sobol'
    sampler at --ref-spp samples per pixel, 1 light sample, seeds 1001 and
    1002 (refs/SCENE-path.pfm, kept out of git; its noise: the RMS of half
    the two renders' difference);
  - for each clamp (off, 16, 4, 1) and samples per pixel (1 to 256 in powers
    of two): two renders, seeds 1 and 2, each a separate process. Per run:
    rmse_truth, the RMSE of seed 1's image against the truth (linear
    radiance); noise, the RMS per-image noise from the two seeds' difference
    (sqrt(mean((a - b)^2) / 2)); bias, what is left of the two seeds' mean's
    error once the noises are taken out: sqrt(max(0, mse(mean, truth) -
    noise^2 / 2 - truth_noise^2)), meaningful only where it exceeds the
    noise (the chart draws each clamp's bias at the most samples); and the
    render time (the app's own render ms, seed 1).
A clamp trades noise (bright specks of caustic paths) for bias (the light
it cuts); the chart shows each clamp's error against time beside the
unclamped path tracer's, and where each one's error stops falling.

Writes OUT/clamp.csv, OUT/refs.csv and the chart OUT/clamp.png / .svg
(default bench/results/clamp; --quick: bench/results/quick/clamp, 24 pixels
wide, references of 64 spp, runs to 8 spp). Standard library for the runs;
matplotlib for the chart.
"""
import argparse
import csv
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import mpl  # noqa: E402
import pfm  # noqa: E402
import sweep  # noqa: E402
from accuracy import rmse  # noqa: E402
import integrators  # noqa: E402  (the truth: the same reference renders)
from integrators import scene_size  # noqa: E402

SCENES = ["cornell", "glass"]
CLAMPS = [0.0, 16.0, 4.0, 1.0]
FIELDS = ["scene", "clamp", "spp", "width", "height", "render_ms", "rmse_truth", "noise", "bias", "truth_noise", "cpu",
          "threads", "commit", "date"]


def render(app, scene, out, w, h, spp, seed, clamp, threads):
    cmd = [app, os.path.join(ROOT, "scenes", scene + ".toml"), "--headless", "--stats", "--integrator", "path",
           "--width", str(w), "--height", str(h), "--spp", str(spp), "--sampler", "sobol", "--light-samples", "1",
           "--seed", str(seed), "--clamp", str(clamp), "--output", out]
    if threads:
        cmd += ["--threads", str(threads)]
    return sweep.run_stats(cmd)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(HERE, "results", "clamp"))
    ap.add_argument("--app", default=None, help="the raytracer (default build/raytracer, built when missing)")
    ap.add_argument("--ref-spp", type=int, default=4096, help="samples per pixel of each of the truth's two renders")
    ap.add_argument("--width", type=int, default=96)
    ap.add_argument("--max-spp", type=int, default=256)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help="24 pixels wide, references of 64 spp, runs to 8 spp (a smoke "
                    "test), written to bench/results/quick/clamp unless --out is given")
    ap.add_argument("--plot-only", action="store_true", help="redraw the chart from OUT/clamp.csv")
    a = ap.parse_args()
    mpl.ensure_matplotlib(__file__)  # first: it may run this script again under another Python
    if a.plot_only:
        chart(list(csv.DictReader(open(os.path.join(a.out, "clamp.csv")))), a.out)
        return
    if a.quick:
        a.ref_spp, a.width, a.max_spp = 64, 24, 8
        if a.out == ap.get_default("out"):
            a.out = sweep.quick_folder("clamp")
    print(f"clamp: writing to {a.out}", flush=True)
    app = sweep.ensure_app(a.app)[0]
    refs = os.path.join(a.out, "refs")
    os.makedirs(refs, exist_ok=True)
    cpu, commit, date = sweep.cpu_name(), sweep.commit(), time.strftime("%Y-%m-%d")
    ref_csv = os.path.join(a.out, "refs.csv")
    ref_rows = list(csv.DictReader(open(ref_csv))) if os.path.exists(ref_csv) else []
    rows = []
    for scene in SCENES:
        w, h = scene_size(scene, a.width)
        # The truth as bench/integrators.py makes it (the same renders, cached in refs/).
        truth, truth_noise = integrators.reference(app, scene, "path", refs, w, h, a.ref_spp, a.threads, ref_rows, cpu, commit)
        for clamp in CLAMPS:
            spp = 1
            while spp <= a.max_spp:
                images, raw = [], None
                for seed in (1, 2):
                    out = os.path.join(refs, f"run-{scene}.pfm")
                    r = render(app, scene, out, w, h, spp, seed, clamp, a.threads)
                    raw = raw or r
                    images.append(pfm.read(out)[2])
                    os.remove(out)
                x, y = images
                n = len(x)
                noise = math.sqrt(sum((p - q) ** 2 for p, q in zip(x, y)) / n / 2)
                mean_mse = sum(((p + q) / 2 - t) ** 2 for p, q, t in zip(x, y, truth)) / n
                bias = math.sqrt(max(0.0, mean_mse - noise * noise / 2 - truth_noise * truth_noise))
                rows.append({"scene": scene, "clamp": clamp, "spp": spp, "width": w, "height": h,
                             "render_ms": raw.get("render_ms", ""), "rmse_truth": f"{rmse(x, truth):.6g}",
                             "noise": f"{noise:.6g}", "bias": f"{bias:.6g}", "truth_noise": f"{truth_noise:.6g}", "cpu": cpu,
                             "threads": raw.get("threads", ""), "commit": commit, "date": date})
                spp *= 2
            last = rows[-1]
            print(f"clamp: {scene}, clamp {clamp:g}: at {last['spp']} spp RMSE {last['rmse_truth']} (noise {last['noise']}, "
                  f"bias {last['bias']})", flush=True)
    with open(os.path.join(a.out, "clamp.csv"), "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=FIELDS)
        wr.writeheader()
        wr.writerows(rows)
    with open(ref_csv, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=integrators.REF_FIELDS)
        wr.writeheader()
        wr.writerows(ref_rows)
    chart(rows, a.out)
    print(f"clamp: wrote {os.path.join(a.out, 'clamp.csv')}, refs.csv and clamp.png / .svg")


def chart(rows, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    fig, axes = plt.subplots(1, len(scenes), figsize=(6.2 * len(scenes), 4.4), squeeze=False)
    colors = {0.0: "tab:blue", 16.0: "tab:green", 4.0: "tab:orange", 1.0: "tab:red"}
    for ax, scene in zip(axes[0], scenes):
        for clamp in CLAMPS:
            rs = sorted((r for r in rows if r["scene"] == scene and float(r["clamp"]) == clamp), key=lambda r: int(r["spp"]))
            if not rs:
                continue
            t = [float(r["render_ms"]) / 1e3 for r in rs]
            color = colors.get(clamp, "black")
            ax.plot(t, [float(r["rmse_truth"]) for r in rs], marker="o", markersize=3.5, color=color,
                    label=("no clamp" if clamp == 0 else f"clamp {clamp:g}") + f" (1 to {rs[-1]['spp']} spp)")
            # The clamp's bias where it is best measured, at the most samples
            # (below the two seeds' noise the estimate says nothing: not drawn).
            last = rs[-1]
            if clamp > 0 and float(last["bias"]) > float(last["noise"]) / math.sqrt(2):
                ax.axhline(float(last["bias"]), linestyle=":", color=color, linewidth=1)
        first = next(r for r in rows if r["scene"] == scene)
        ax.axhline(float(first["truth_noise"]), color="gray", linestyle="--", linewidth=0.8, label="the truth's own noise")
        ax.plot([], [], linestyle=":", color="black", linewidth=1, label=f"dotted: that clamp's bias (at {rs[-1]['spp']} spp)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("render seconds" + (" (2 threads)" if first["threads"] == "2" else ""))
        ax.set_ylabel("RMSE against the path-traced truth (linear)")
        ax.set_title(f"{scene}, {first['width']} x {first['height']}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"The path tracer's clamp: bias for noise ({rows[0]['cpu']})", fontsize=10)
    mpl.save_figure(fig, out, "clamp")


if __name__ == "__main__":
    main()
