#!/usr/bin/env python3
"""Charts where methods fail (bench/stability.sh runs this after build/rtstability):
python3 bench/stability.py CSV [--out DIR]

- huge_sphere: the worst relative error of the hit distance against the
  sphere's radius, the origin 10 units above it: the textbook float quadratic
  against ours.
- offsets: the share of rays leaving a sphere that hit it again (acne) and
  that skip a gap of 1e-3 of its radius (leaks), against the scene's scale,
  near the origin and 1000 radii from it: a fixed epsilon against our offsets.
- boxes: the share of far rays that hit a unit sphere but whose box the slab
  test rejects (bounded by that hit), against the distance: the plain test on
  the exact bounds against ours (padded boxes, widened far distances).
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
    p.add_argument("csv")
    p.add_argument("--out", help="chart folder (default: the CSV's)")
    a = p.parse_args()
    mpl.ensure_matplotlib(__file__)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out = a.out or os.path.dirname(os.path.abspath(a.csv))
    rows = list(csv.DictReader(open(a.csv)))
    colors = {"textbook float": "tab:red", "fixed epsilon 1e-4": "tab:red", "ours": "tab:green"}

    def naive_against_ours(name, case, naive, x, y, xlabel, ylabel, title, log_y):
        """One chart of a case: the naive method in red, ours in green, x on a log axis."""
        fig, ax = plt.subplots(figsize=(6.5, 4.2))
        for m, color in ((naive, "tab:red"), ("ours", "tab:green")):
            pts = [(float(r[x]), float(r[y])) for r in rows if r["case"] == case and r["method"] == m]
            ax.plot(*zip(*pts), marker="o", markersize=3.5, color=color, label=m)
        ax.set_xscale("log")
        if log_y:
            ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        mpl.save_figure(fig, out, name)

    naive_against_ours("huge_sphere", "huge_sphere", "textbook float", "param", "worst",
                       "sphere radius (origin 10 units above it)", "worst relative error of the hit distance",
                       "Huge spheres: textbook float quadratic against ours", True)

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), sharey=True)
    for ax, far in zip(axes, ("0", "1000")):
        for case, style in (("acne", "-"), ("leak", "--")):
            for m in ("fixed epsilon 1e-4", "ours"):
                pts = [(float(r["param"]), float(r["share"])) for r in rows if r["case"] == case and r["method"] == m
                       and (float(r["distance"]) == 0) == (far == "0")]
                ax.plot(*zip(*pts), linestyle=style, marker="o", markersize=3, color=colors[m], label=f"{m}: {case}")
        ax.set_xscale("log")
        ax.set_xlabel("scene scale (sphere radius)")
        ax.set_title("at the origin" if far == "0" else "1000 radii from the origin", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("share of secondary rays")
    mpl.legend_outside(axes[1])
    fig.suptitle("Rays leaving a surface: acne (re-hit the surface) and leaks (skip a gap of 1e-3 of the radius)", fontsize=10)
    mpl.save_figure(fig, out, "offsets")
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), sharey=True)
    for ax, eta, title in zip(axes, ("0.666667", "1.5"), ("into glass (air to 1.5)", "out of glass (1.5 to air)")):
        for m, color in (("Schlick (incident cosine)", "tab:red"), ("ours", "tab:green")):
            pts = [(float(r["param"]), max(float(r["worst"]), 1e-12)) for r in rows
                   if r["case"] == "fresnel" and r["method"] == m and r["distance"] == eta]
            ax.plot(*zip(*pts), color=color, label=m)
        ax.set_yscale("log")
        ax.set_xlabel("angle of incidence (degrees)")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("|R - exact R| (floored at 1e-12)")
    axes[1].legend(fontsize=8)
    fig.suptitle("Fresnel reflectance: error against the exact equations in long double", fontsize=10)
    mpl.save_figure(fig, out, "fresnel")

    naive_against_ours("boxes", "box_far", "plain slab test", "distance", "share",
                       "distance of the ray's origin (unit sphere at the origin)", "share of hits whose box the test rejects",
                       "Boxes: false misses of the slab test, plain against ours", False)
    print(f"stability: wrote {out}/huge_sphere, offsets, fresnel and boxes (.png, .svg)")


if __name__ == "__main__":
    main()
