#!/usr/bin/env python3
"""The speed-accuracy frontier beside Mitsuba 3, from bench/mitsuba.sh
--efficiency's efficiency.csv: per scene, relative RMSE against the
path-traced truth over render time, ours (path, Sobol', 1 light sample) and
Mitsuba's path tracer, on 1 and 2 threads, a point per spp (16 to 1024);
and below, the efficiency ratio ours / Mitsuba per spp. Writes
frontier.png and frontier.svg beside the CSV, and efficiency.md again.

Usage: python3 bench/mitsuba_plot.py [--out DIR]   (default bench/results/mitsuba)
"""
import argparse
import csv
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import mpl  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default=os.path.join(HERE, "results", "mitsuba"), help="folder of efficiency.csv")
    a = p.parse_args()
    mpl.ensure_matplotlib(__file__)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = list(csv.DictReader(open(os.path.join(a.out, "efficiency.csv"))))
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    threads = sorted({int(r["threads"]) for r in rows})
    variant = next((r["variant"] for r in rows if r["renderer"] == "mitsuba"), "")
    fig, axes = plt.subplots(2, len(scenes), figsize=(5.2 * len(scenes), 7.6), squeeze=False,
                             gridspec_kw={"height_ratios": [3, 2]})
    for col, scene in enumerate(scenes):
        ax, bx = axes[0][col], axes[1][col]
        for n in threads:
            style = "-" if n == threads[-1] else "--"
            by = {}
            for who, color, label in (("ours", "tab:blue", "ours"), ("mitsuba", "tab:red", f"Mitsuba 3 {variant}")):
                rs = sorted((r for r in rows if r["scene"] == scene and r["renderer"] == who and int(r["threads"]) == n),
                            key=lambda r: int(r["spp"]))
                by[who] = {int(r["spp"]): r for r in rs}
                ax.plot([float(r["seconds"]) for r in rs], [float(r["rel_error"]) for r in rs], style, marker="o",
                        markersize=3.5, color=color, label=f"{label}, {n} thread{'s' if n > 1 else ''}")
            spps = sorted(set(by["ours"]) & set(by["mitsuba"]))
            bx.plot(spps, [float(by["ours"][s]["efficiency"]) / float(by["mitsuba"][s]["efficiency"]) for s in spps],
                    style, marker="o", markersize=3.5, color="black", label=f"{n} thread{'s' if n > 1 else ''}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("render time (s)")
        ax.set_ylabel("relative RMSE against the truth")
        ax.set_title(scene)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, handlelength=3.5)
        bx.set_xscale("log", base=2)
        bx.axhline(1.0, color="gray", linewidth=0.8)
        bx.axhline(1.5, color="tab:green", linewidth=0.8, linestyle=":", label="1.5 (issue 25's target)")
        bx.set_xlabel("samples per pixel")
        bx.set_ylabel("efficiency, ours / Mitsuba")
        bx.grid(True, which="both", alpha=0.3)
        bx.legend(fontsize=7, handlelength=3.5)
    r0 = rows[0]
    fig.suptitle(f"Beside Mitsuba 3, {r0['width']} x {r0['height']}; {r0['cpu']}, commit {r0['commit']}", fontsize=10)
    mpl.save_figure(fig, a.out, "frontier", rect=(0, 0, 1, 0.96))
    import mitsuba_efficiency  # the table too, from the same CSV
    mitsuba_efficiency.write_table(rows, os.path.join(a.out, "efficiency.md"), variant)
    print(f"mitsuba_plot: wrote {os.path.join(a.out, 'frontier.png')} and .svg")
    return 0


if __name__ == "__main__":
    sys.exit(main())
