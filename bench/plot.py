#!/usr/bin/env python3
"""Charts of a sweep CSV (bench/sweep.sh): the original's four charts (build
time, render time, time saved and percent saved against N) plus box and object
tests per ray, as PNG and SVG beside the CSV. Medians over repeats.

    python3 bench/plot.py bench/results/sweep/sweep.csv

Needs matplotlib (Debian: apt-get install python3-matplotlib). When the
python3 that runs this lacks it, the script re-runs itself under an
interpreter that has it (/usr/bin/python3 on these machines).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mpl import ensure_matplotlib, legend_outside, method_style, runs_text, save_figure  # noqa: E402

ensure_matplotlib(__file__)

import csv  # noqa: E402
import statistics  # noqa: E402
from collections import defaultdict  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABEL = {"none": "No structure", "bvh": "BVH over everything", "mix": "Mix (huge objects outside the BVH)"}


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot: {path} has no rows")
    series = defaultdict(lambda: defaultdict(list))  # (mode, builder) -> n -> [row]
    for r in rows:
        series[(r["mode"], r["builder"])][int(r["n"])].append(r)
    return rows, series


def med(rows, key, scale=1.0):
    return statistics.median(float(r[key]) for r in rows) * scale


def per_ray(rows, key):
    return statistics.median(float(r[key]) / max(1.0, float(r["rays"])) for r in rows)


def curve(series, key_fn, modes=("none", "bvh", "mix")):
    for (mode, builder), by_n in sorted(series.items()):
        if mode not in modes:
            continue
        ns = sorted(by_n)
        yield mode, builder, ns, [key_fn(by_n[n], n, mode, builder) for n in ns]


def label(mode, builder):
    return LABEL.get(mode, mode) + ("" if builder == "-" else f", {builder}")


def save(fig, out, name):
    save_figure(fig, out, name)
    print(f"plot: wrote {os.path.join(out, name)}.png and .svg")


def main():
    import argparse
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", help="a sweep CSV (bench/sweep.sh writes bench/results/sweep/sweep.csv)")
    p.add_argument("out", nargs="?", help="folder for the charts (default: the CSV's folder)")
    a = p.parse_args()
    path = a.csv
    out = a.out or os.path.dirname(os.path.abspath(path))
    rows, series = load(path)
    r0 = rows[0]
    cpus = sorted({r.get("cpu", "") for r in rows} - {""})
    setting = (f"{r0['width']} x {r0['height']}, {r0['spp']} spp, depth {r0['depth']}, "
               f"{r0['threads']} threads; {runs_text(max(int(r['repeat']) for r in rows))}"
               + (f"; {', '.join(cpus)}" if cpus else ""))
    none = {n: med(v, "total_ms") for n, v in series.get(("none", "-"), {}).items()}
    nan = float("nan")

    def chart(name, ylabel, title, value, modes=("none", "bvh", "mix")):
        """One line per (mode, builder) of value(rows, n) against N."""
        fig, ax = plt.subplots(figsize=(9.5, 4.5))
        for mode, builder, ns, ys in curve(series, lambda v, n, m, b: value(v, n), modes):
            ax.plot(ns, ys, label=label(mode, builder), **method_style(mode, builder))
        ax.set(xlabel="random spheres N", ylabel=ylabel, title=f"{title}\n{setting}")
        legend_outside(ax)
        ax.grid(alpha=0.3)
        save(fig, out, name)

    chart("build_time", "BVH build time (ms)", "Build time", lambda v, n: med(v, "build_ms"), ("bvh", "mix"))
    chart("render_time", "render time (s)", "Render time on the original scene", lambda v, n: med(v, "render_ms", 1e-3))
    if none:
        chart("time_saved", "time saved against no structure (s)", "Time saved",
              lambda v, n: (none.get(n, nan) - med(v, "total_ms")) * 1e-3, ("bvh", "mix"))
        chart("percent_saved", "time saved (% of no structure)", "Percent saved",
              lambda v, n: 100.0 * (1 - med(v, "total_ms") / none[n]) if none.get(n) else nan, ("bvh", "mix"))
        chart("speedup", "speed-up over no structure (x)", "Speed-up",
              lambda v, n: none[n] / med(v, "total_ms") if none.get(n) else nan, ("bvh", "mix"))

    fig, axes = plt.subplots(1, 2, figsize=(13.5, 4.5))
    for ax, key, name in ((axes[0], "box_tests", "box tests per ray"), (axes[1], "object_tests", "object tests per ray")):
        for mode, builder, ns, ys in curve(series, lambda v, n, m, b, key=key: per_ray(v, key)):
            ax.plot(ns, ys, label=label(mode, builder), **method_style(mode, builder))
        ax.set(xlabel="random spheres N", ylabel=name, title=name.capitalize())
        ax.grid(alpha=0.3)
    axes[1].set_yscale("log")
    legend_outside(axes[1])
    fig.suptitle(setting, fontsize=9)
    save(fig, out, "tests_per_ray")
    return 0


if __name__ == "__main__":
    sys.exit(main())
