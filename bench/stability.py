#!/usr/bin/env python3
"""Charts where methods fail (bench/stability.sh runs this after build/rtstability):
python3 bench/stability.py CSV [--out DIR]

- huge_sphere: the worst relative error of the hit distance against the
  sphere's radius, the origin 10 units above it: the textbook float quadratic
  against ours.
- offsets: the share of rays leaving a sphere that hit it again (acne) and
  that skip a gap of 1e-3 of its radius (leaks), against the scene's scale,
  near the origin and 1000 radii from it, and the largest step off the
  surface in ulps (the thinnest gap kept): a fixed epsilon, the fixed ulp step
  we used before, and our offsets from per-hit error bounds.
- refraction: the refracted direction's worst error and the share of wrong
  total-internal-reflection decisions within 10^-k degrees of the critical
  angle and of grazing incidence: Ray Tracing in One Weekend's refract()
  against ours.
- box_cases: false misses of the slab test where it divides by zero or the
  box is flat: the plain test against ours.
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
    colors = {"textbook float": "tab:red", "fixed epsilon 1e-4": "tab:red", "ulp step (before)": "tab:orange",
              "ours": "tab:green"}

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

    methods = ("fixed epsilon 1e-4", "ulp step (before)", "ours")
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.4))
    for ax, far in zip(axes[:2], ("0", "1000")):
        for case, style in (("acne", "-"), ("leak", "--")):
            for m in methods:
                pts = [(float(r["param"]), float(r["share"])) for r in rows if r["case"] == case and r["method"] == m
                       and (float(r["distance"]) == 0) == (far == "0")]
                if pts:
                    ax.plot(*zip(*pts), linestyle=style, marker="o", markersize=3, color=colors[m], label=f"{m}: {case}")
        ax.set_xscale("log")
        ax.set_xlabel("scene scale (sphere radius)")
        ax.set_title("at the origin" if far == "0" else "1000 radii from the origin", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("share of secondary rays")
    axes[1].legend(fontsize=7)
    ax = axes[2]
    for m in methods[1:]:
        for far, style in (("0", "-"), ("1000", "--")):
            pts = [(float(r["param"]), float(r["worst"])) for r in rows if r["case"] == "gap_ulps" and r["method"] == m
                   and (float(r["distance"]) == 0) == (far == "0")]
            if pts:
                ax.plot(*zip(*pts), linestyle=style, marker="o", markersize=3, color=colors[m],
                        label=f"{m}, {'at the origin' if far == '0' else '1000 radii out'}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("scene scale (sphere radius)")
    ax.set_ylabel("largest step off the surface (ulps of the point)")
    ax.set_title("the thinnest gap kept, in ulps", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.suptitle("Rays leaving a surface: acne (re-hit the surface) and leaks (skip a gap of 1e-3 of the radius)", fontsize=10)
    mpl.save_figure(fig, out, "offsets")

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    naive_r = "Ray Tracing in One Weekend"
    for m, color in ((naive_r, "tab:red"), ("ours", "tab:green")):
        for case, style, label in (("refract_critical", "-", "critical angle"), ("refract_grazing", "--", "grazing")):
            pts = sorted((float(r["param"]), max(float(r["worst"]), 1e-12), float(r["share"])) for r in rows
                         if r["case"] == case and r["method"] == m)
            if not pts:
                continue
            axes[0].plot([p[0] for p in pts], [p[1] for p in pts], linestyle=style, marker="o", markersize=3,
                         color=color, label=f"{m}, {label}")
            if case == "refract_critical":
                axes[1].plot([p[0] for p in pts], [p[2] for p in pts], marker="o", markersize=3, color=color, label=m)
    for ax in axes:
        ax.set_xscale("log")
        ax.invert_xaxis()
        ax.set_xlabel("degrees from the critical angle (or from 90 degrees)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_yscale("log")
    axes[0].set_ylabel("worst angle from Snell's law (radians)")
    axes[1].set_ylabel("share of wrong total-internal-reflection decisions")
    axes[0].set_title("refracted direction", fontsize=10)
    axes[1].set_title("total internal reflection, near the critical angle", fontsize=10)
    fig.suptitle("Refraction against Snell's law in long double on the same float inputs", fontsize=10)
    mpl.save_figure(fig, out, "refraction")

    box_rows = [r for r in rows if r["case"] == "box_case"]
    if box_rows:
        names = []
        for r in box_rows:
            if r["distance"] not in names:
                names.append(r["distance"])
        fig, ax = plt.subplots(figsize=(8, 3.8))
        for j, (m, color) in enumerate((("plain slab test", "tab:red"), ("ours", "tab:green"))):
            vals = [next(float(r["share"]) for r in box_rows if r["distance"] == n and r["method"] == m) for n in names]
            ys = [i + 0.38 * j for i in range(len(names))]
            ax.barh(ys, vals, height=0.38, color=color, label=m)
            for y, v in zip(ys, vals):
                ax.text(v + 0.01, y, f"{v:.2f}", va="center", fontsize=7)
        ax.set_yticks([i + 0.19 for i in range(len(names))])
        ax.set_yticklabels(names, fontsize=8)
        ax.invert_yaxis()
        ax.set_xlim(0, 1)
        ax.set_xlabel("share of rays touching the box that the test misses")
        ax.set_title("Boxes: where the slab test divides by zero or the box is flat (each axis in turn)", fontsize=10)
        ax.grid(True, axis="x", alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        mpl.save_figure(fig, out, "box_cases")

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
    print(f"stability: wrote {out}/huge_sphere, offsets, refraction, fresnel, boxes and box_cases (.png, .svg)")


if __name__ == "__main__":
    main()
