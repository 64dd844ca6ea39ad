#!/usr/bin/env python3
"""The triangle series of bench/meshes.sh: cost per camera ray, build time and
memory per triangle against the triangle count, ours beside Embree 3: the
chart series, or with rows of more than one instruction-set copy (the isa
column) one chart per copy, series_ISA.
python3 bench/meshes_plot.py SERIES.csv [--out DIR]   (default: the CSV's folder)"""
import argparse
import csv
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import mpl  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv")
    p.add_argument("--out", help="chart folder (default: the CSV's)")
    a = p.parse_args()
    mpl.ensure_matplotlib(__file__)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out = a.out or os.path.dirname(os.path.abspath(a.csv))
    every = [r for r in csv.DictReader(open(a.csv)) if r["threads"] == "1"]
    isas = sorted({r.get("isa", "") for r in every}, key=lambda i: {"sse2": 0, "avx2": 1, "avx512": 2}.get(i, 9))
    for isa in isas:
        name = f"series_{isa}" if len(isas) > 1 else "series"
        chart([r for r in every if r.get("isa", "") == isa], isa, out, name, plt)
        print(f"meshes_plot: wrote {out}/{name}.png and .svg")


def chart(rows, isa, out, name, plt):
    rows.sort(key=lambda r: int(r["triangles"]))
    n = [int(r["triangles"]) for r in rows]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for who, color in (("ours", "tab:green"), ("embree", "tab:blue")):
        label = "ours" if who == "ours" else "Embree 3"
        axes[0].plot(n, [1e3 / float(r[f"{who}_mrays"]) for r in rows], marker="o", color=color, label=label)
        axes[1].plot(n, [float(r[f"{who}_build_ms"]) for r in rows], marker="o", color=color, label=label)
        axes[2].plot(n, [float(r[f"{who}_bytes"]) / int(r["triangles"]) for r in rows], marker="o", color=color, label=label)
    for ax, ylabel in zip(axes, ("ns per camera ray (1 thread)", "build ms (1 thread)", "bytes per triangle")):
        ax.set_xscale("log")
        ax.set_xlabel("triangles (UV sphere, framed)")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    axes[1].set_yscale("log")
    cpu = rows[0]["cpu"] if rows else ""
    copy = f", our {isa} copy" if isa else ""
    fig.suptitle(f"Triangle meshes against their size, ours beside Embree 3 ({cpu}{copy}, one run each)", fontsize=10)
    mpl.save_figure(fig, out, name)


if __name__ == "__main__":
    main()
