#!/usr/bin/env python3
"""The chart of bench/integrators.sh: error against the path-traced truth
over render time, Whitted and path tracing, one panel per scene, with the
time where the path tracer's error falls below Whitted's (crossing.png /
.svg) and those times (crossings.csv).
python3 bench/integrators_plot.py [--out DIR]   (default bench/results/integrators)"""
import argparse
import csv
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import mpl  # noqa: E402


def at(points, t):
    """log-log interpolation of (time, error) points at time t; flat beyond either end."""
    if t <= points[0][0]:
        return points[0][1]
    if t >= points[-1][0]:
        return points[-1][1]
    for (t0, e0), (t1, e1) in zip(points, points[1:]):
        if t0 <= t <= t1:
            f = (math.log(t) - math.log(t0)) / (math.log(t1) - math.log(t0)) if t1 > t0 else 0.0
            return math.exp(math.log(e0) + f * (math.log(e1) - math.log(e0)))
    return points[-1][1]


def crossing(path, whitted):
    """The first time at which the path tracer's error (interpolated) is no
    more than Whitted's at the same time; None if it never is."""
    if path[0][1] <= at(whitted, path[0][0]):
        return path[0][0]
    for (t0, _), (t1, _) in zip(path, path[1:]):
        d0 = math.log(at(path, t0)) - math.log(at(whitted, t0))
        d1 = math.log(at(path, t1)) - math.log(at(whitted, t1))
        if d0 > 0 >= d1:
            lo, hi = math.log(t0), math.log(t1)
            for _ in range(60):
                mid = (lo + hi) / 2
                t = math.exp(mid)
                if math.log(at(path, t)) - math.log(at(whitted, t)) > 0:
                    lo = mid
                else:
                    hi = mid
            return math.exp(hi)
    return None


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default=os.path.join(os.path.dirname(HERE), "bench", "results", "integrators"))
    a = p.parse_args()
    mpl.ensure_matplotlib(__file__)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = list(csv.DictReader(open(os.path.join(a.out, "integrators.csv"))))
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    fig, axes = plt.subplots(1, len(scenes), figsize=(6.2 * len(scenes), 4.4), squeeze=False)
    out_rows = []
    for ax, scene in zip(axes[0], scenes):
        curves = {}
        for integrator, color in (("whitted", "tab:orange"), ("path", "tab:blue")):
            rs = sorted((r for r in rows if r["scene"] == scene and r["integrator"] == integrator), key=lambda r: int(r["spp"]))
            pts = [(float(r["render_ms"]) / 1e3, float(r["rmse_truth"])) for r in rs]
            curves[integrator] = pts
            ax.plot([t for t, _ in pts], [e for _, e in pts], marker="o", color=color,
                    label=f"{'Whitted' if integrator == 'whitted' else 'path tracing'} (1 to {rs[-1]['spp']} spp)")
            for r, (t, e) in zip(rs, pts):
                if int(r["spp"]) in (1, 16, 256):
                    ax.annotate(r["spp"], (t, e), textcoords="offset points", xytext=(4, 4), fontsize=7, color=color)
        first = rows[[r["scene"] for r in rows].index(scene)]
        noise, bias = float(first["truth_noise"]), float(first["whitted_bias"])
        ax.axhline(bias, color="tab:orange", linestyle="--", linewidth=0.8,
                   label=f"Whitted's bias: its converged image ({bias:.3g})")
        ax.axhline(noise, color="gray", linestyle=":", label=f"the truth's own noise ({noise:.2g})")
        t = crossing(curves["path"], curves["whitted"])
        if t is not None:
            e = at(curves["path"], t)
            ax.axvline(t, color="black", linestyle="--", linewidth=0.8)
            ax.annotate(f"cross at {t:.3g} s", (t, e), textcoords="offset points", xytext=(6, -14), fontsize=8)
        out_rows.append({"scene": scene, "crossing_s": f"{t:.4g}" if t is not None else "",
                         "whitted_bias": f"{bias:.4g}", "truth_noise": f"{noise:.4g}",
                         "width": rows[0]["width"], "cpu": rows[0]["cpu"], "threads": rows[0]["threads"]})
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("render seconds (2 threads)" if rows[0]["threads"] == "2" else "render seconds")
        ax.set_ylabel("RMSE against the path-traced truth (linear)")
        ax.set_title(f"{scene}, {rows[[r['scene'] for r in rows].index(scene)]['width']} px wide")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"Whitted's bias against path tracing's noise ({rows[0]['cpu']})", fontsize=10)
    mpl.save_figure(fig, a.out, "crossing")
    with open(os.path.join(a.out, "crossings.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(out_rows[0]))
        w.writeheader()
        w.writerows(out_rows)
    for r in out_rows:
        print(f"integrators_plot: {r['scene']}: path tracing's error falls below Whitted's at "
              f"{r['crossing_s'] or 'no time charted'} s (Whitted's bias {r['whitted_bias']})")
    print(f"integrators_plot: wrote {os.path.join(a.out, 'crossing.png')}, .svg and crossings.csv")


if __name__ == "__main__":
    main()
