#!/usr/bin/env python3
"""Charts of bench/accuracy.py's CSV: python3 bench/accuracy_plot.py [CSV] [--out DIR]

- error_vs_spp: RMSE against samples per pixel on log-log axes, one line per
  sampler (1 light sample, solid-angle strategy), each with its fitted slope
  (least squares on log RMSE over the points at least 10 times the
  reference's noise; the dotted line marks that floor).
- frontier: RMSE against render time, every method (sampler, light samples,
  strategy) a curve over its sample counts, the Pareto front (no other run
  both faster and more accurate) drawn in black.
- flip_frontier: the same with mean LDR-FLIP, when the CSV has FLIP values.
  These three are Whitted's runs, each error against Whitted's own
  converged reference (convergence), as their titles say.
- truth_frontier: when the CSV has path-traced runs and rmse_truth, the error
  against the path-traced reference (truth) over render time: the Pareto
  front of each integrator's runs, Whitted's flattening at its bias, and
  Mitsuba 3's path tracer's where the CSV has its rows (the variant named).

Also writes slopes.csv (every method's fitted slope) and front.csv (the runs
on each scene's front), and prints both as tables.
"""
import argparse
import csv
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import mpl  # noqa: E402
from scale import fit  # noqa: E402

SAMPLER_COLORS = {"random": "tab:gray", "stratified": "tab:orange", "cmj": "tab:blue", "sobol": "tab:green",
                  "sobol adaptive": "tab:purple"}
LS_LINES = {1: "-", 4: "--", 16: ":"}
STRATEGY_MARKERS = {"solid-angle": "o", "area": "s"}


def fit_slope(points):
    """Least-squares slope of log y against log x; None with fewer than 3 points."""
    if len(points) < 3:
        return None
    slope, _ = fit([math.log(x) for x, _ in points], [math.log(y) for _, y in points])
    return None if math.isnan(slope) else slope


def grouped_legend(ax, rows):
    """The frontier's legend by what each line property means (colour: the
    sampler, line: the light samples, marker: the strategy) instead of one
    entry per combination (26 of them)."""
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color=c, label=f"sampler {s}") for s, c in SAMPLER_COLORS.items()
               if any(r["sampler"] == s for r in rows)]
    handles += [Line2D([], [], color="black", linestyle=LS_LINES.get(n, "-"), label=f"{n} light sample{'' if n == 1 else 's'}")
                for n in sorted({r["light_samples"] for r in rows})]
    handles += [Line2D([], [], color="black", linestyle="none", marker=STRATEGY_MARKERS.get(s, "o"), label=f"{s} strategy")
                for s in sorted({r["light_strategy"] for r in rows})]
    handles.append(Line2D([], [], color="black", linewidth=1.6, marker="*", label="Pareto front"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=8)


def pareto(points):
    """The points no other point beats in both coordinates (time, error), by time."""
    front, best = [], math.inf
    for p in sorted(points, key=lambda p: (p[0], p[1])):
        if p[1] < best:
            front.append(p)
            best = p[1]
    return front


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", nargs="?", default=os.path.join(HERE, "results", "accuracy", "accuracy.csv"))
    p.add_argument("--out", help="chart folder (default: the CSV's folder)")
    a = p.parse_args()
    mpl.ensure_matplotlib(__file__)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = a.out or os.path.dirname(os.path.abspath(a.csv))
    with open(a.csv) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit("accuracy_plot: no rows")
    for r in rows:
        r["spp"], r["light_samples"] = int(r["spp"]), int(r["light_samples"])
        r["noise"] = float(r.get("noise") or 0.0)
        r["mean_spp"] = float(r.get("mean_spp") or r["spp"])
        if r["noise"]:
            r["sampler"] = r["sampler"] + " adaptive"
        r["seconds"] = float(r["render_ms"]) / 1000.0
        r["rmse"], r["ref_noise"] = float(r["rmse"]), float(r["ref_noise"])
        r["flip"] = float(r["flip"]) if r.get("flip") else None
    every = rows
    for r in every:
        r["integrator"] = r.get("integrator") or "whitted"
        r["rmse_truth"] = float(r["rmse_truth"]) if r.get("rmse_truth") else None
    rows = [r for r in every if r["integrator"] == "whitted"]  # the convergence charts: Whitted's
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    commits = ", ".join(dict.fromkeys(r["commit"] for r in rows or every))
    first = (rows or every)[0]
    setting = (f"\n({first['width']} x {first['height']}, seed 1, reference 2 x {first['ref_spp']} spp Sobol', "
               f"{first['cpu']}, {first['threads']} threads, commits {commits})")

    def method(r):
        return (r["sampler"], r["light_samples"], r["light_strategy"])

    def grid(n):
        cols = min(2, n)
        rows_ = (n + cols - 1) // cols
        fig, axes = plt.subplots(rows_, cols, figsize=(6.2 * cols + 2.2, 4.4 * rows_), squeeze=False)
        for ax in axes.flat[n:]:
            ax.set_visible(False)
        return fig, list(axes.flat)

    def truth_chart():
        # Against the truth (the path-traced reference): each integrator's front.
        truth = [r for r in every if r["rmse_truth"] is not None and r["seconds"] > 0 and not r["noise"]]
        truth_fronts = []
        if any(r["integrator"] == "path" for r in truth):
            tscenes = list(dict.fromkeys(r["scene"] for r in truth))
            fig, axes = grid(len(tscenes))
            for ax, scene in zip(axes, tscenes):
                for integrator, color in (("whitted", "tab:orange"), ("path", "tab:blue"), ("mitsuba", "tab:green")):
                    mine = [r for r in truth if r["scene"] == scene and r["integrator"] == integrator]
                    if not mine:
                        continue
                    who = {"whitted": "Whitted", "path": "path tracing",
                           "mitsuba": f"Mitsuba 3 {mine[0].get('isa') or ''}, path".replace("  ", " ")}[integrator]
                    ax.plot([r["seconds"] for r in mine], [r["rmse_truth"] for r in mine], ".", color=color, alpha=0.35,
                            markersize=3)
                    front = pareto([(r["seconds"], r["rmse_truth"], r) for r in mine])
                    ax.step([p[0] for p in front], [p[1] for p in front], where="post", color=color, linewidth=1.6,
                            label=f"{who}: its front ({len(mine)} runs)")
                    for t, e, r in front:
                        truth_fronts.append({"scene": scene, "integrator": integrator, "seconds": f"{t:.3f}", "rmse_truth": f"{e:.5g}",
                                             "sampler": r["sampler"], "spp": r["spp"], "light_samples": r["light_samples"],
                                             "light_strategy": r["light_strategy"]})
                noise = max(float(r["truth_noise"]) for r in truth if r["scene"] == scene)
                ax.axhline(noise, color="gray", linestyle=":", linewidth=0.8, label="the truth's own noise")
                ax.set_xscale("log")
                ax.set_yscale("log")
                ax.set_xlabel("render time (s)")
                ax.set_ylabel("RMSE against the path-traced truth")
                ax.set_title(scene, fontsize=10)
                ax.grid(True, which="both", alpha=0.3)
                if ax is axes[0]:
                    mpl.legend_outside(ax)
            names = [n for i, n in (("whitted", "Whitted"), ("path", "path tracing"), ("mitsuba", "Mitsuba 3"))
                     if any(r["integrator"] == i for r in truth)]
            title = names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]
            title = title[0].upper() + title[1:]
            fig.suptitle(f"{title}: error against the path-traced truth, over render time{setting}", fontsize=9)
            mpl.save_figure(fig, out, "truth_frontier")
            with open(os.path.join(out, "truth_front.csv"), "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(truth_fronts[0]))
                w.writeheader()
                w.writerows(truth_fronts)

    if not rows:  # no Whitted runs (a sweep of path tracing and Mitsuba): the truth's chart only
        truth_chart()
        return

    # Slopes of every method.
    slopes = []
    for scene in scenes:
        for m in dict.fromkeys(method(r) for r in rows if r["scene"] == scene):
            pts = [(r["mean_spp"], r["rmse"]) for r in rows if r["scene"] == scene and method(r) == m
                   and r["rmse"] >= 10 * r["ref_noise"]]
            s = fit_slope(pts)
            slopes.append({"scene": scene, "sampler": m[0], "light_samples": m[1], "light_strategy": m[2],
                           "slope": "" if s is None else f"{s:.3f}", "points": len(pts)})
    with open(os.path.join(out, "slopes.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(slopes[0]))
        w.writeheader()
        w.writerows(slopes)

    # Error against samples per pixel.
    fig, axes = grid(len(scenes))
    for ax, scene in zip(axes, scenes):
        noise = max(r["ref_noise"] for r in rows if r["scene"] == scene)
        for sampler, color in SAMPLER_COLORS.items():
            pts = sorted((r["mean_spp"], r["rmse"]) for r in rows if r["scene"] == scene and r["sampler"] == sampler
                         and r["light_samples"] == 1 and r["light_strategy"] == "solid-angle")
            if not pts:
                continue
            s = next((x["slope"] for x in slopes if x["scene"] == scene and x["sampler"] == sampler
                      and x["light_samples"] == 1 and x["light_strategy"] == "solid-angle"), "")
            # The slope in the legend only: labels at the curves' ends overlapped where the errors are close.
            ax.plot(*zip(*pts), color=color, marker="o", markersize=3.5, label=f"{sampler}, slope {s or 'n/a'}")
        ax.axhline(10 * noise, color="black", linestyle=":", linewidth=0.8)
        ax.annotate("10 x the reference's noise", (1, 10 * noise), textcoords="offset points", xytext=(2, 3), fontsize=7)
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("samples per pixel (adaptive: their mean over the image)")
        ax.set_ylabel("RMSE (linear radiance)")
        ax.set_title(f"{scene}: 1 light sample, solid angle", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        mpl.legend_outside(ax)
    fig.suptitle(f"Whitted: error against its converged reference, over samples per pixel{setting}", fontsize=9)
    mpl.save_figure(fig, out, "error_vs_spp")

    # The speed-accuracy frontier.
    fronts = []
    for metric, name, label in (("rmse", "frontier", "RMSE (linear radiance)"), ("flip", "flip_frontier", "mean LDR-FLIP")):
        if metric == "flip" and not any(r["flip"] is not None for r in rows):
            continue
        fig, axes = grid(len(scenes))
        for ax, scene in zip(axes, scenes):
            mine = [r for r in rows if r["scene"] == scene and r[metric] is not None and r["seconds"] > 0]
            for m in dict.fromkeys(method(r) for r in mine):
                pts = sorted((r["seconds"], r[metric]) for r in mine if method(r) == m)
                ax.plot(*zip(*pts), color=SAMPLER_COLORS.get(m[0], "black"), linestyle=LS_LINES.get(m[1], "-"),
                        marker=STRATEGY_MARKERS.get(m[2], "o"), markersize=3, linewidth=0.9, alpha=0.8)
            front = pareto([(r["seconds"], r[metric], r) for r in mine])
            xs, ys = [p[0] for p in front], [p[1] for p in front]
            ax.step(xs, ys, where="post", color="black", linewidth=1.6, label="Pareto front")
            ax.plot(xs, ys, "k*", markersize=6)
            if metric == "rmse":
                for t, e, r in front:
                    fronts.append({"scene": scene, "seconds": f"{t:.3f}", "rmse": f"{e:.5g}", "sampler": r["sampler"],
                                   "spp": r["spp"], "light_samples": r["light_samples"],
                                   "light_strategy": r["light_strategy"]})
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("render time (s)")
            ax.set_ylabel(label)
            ax.set_title(scene, fontsize=10)
            ax.grid(True, which="both", alpha=0.3)
            if ax is axes[0]:
                grouped_legend(ax, [r for r in rows if r[metric] is not None])
        fig.suptitle(f"Speed against accuracy, Whitted: {label} against its converged reference, over render time{setting}",
                     fontsize=9)
        mpl.save_figure(fig, out, name)
    with open(os.path.join(out, "front.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(fronts[0]))
        w.writeheader()
        w.writerows(fronts)

    truth_chart()

    # Adaptive against uniform Sobol' at equal RMSE: the uniform curve's time
    # at the adaptive run's RMSE, interpolated on log-log axes.
    ratios = []
    for r in rows:
        if not r["noise"]:
            continue
        uni = sorted((u["rmse"], u["seconds"]) for u in rows if u["scene"] == r["scene"] and u["sampler"] == "sobol"
                     and u["light_samples"] == r["light_samples"] and u["light_strategy"] == r["light_strategy"])
        t = None
        for (e1, t1), (e0, t0) in zip(uni, uni[1:]):  # e1 < e0: t1 is the slower, more accurate run
            if e1 <= r["rmse"] <= e0 and e1 > 0 and e0 > e1:
                f = (math.log(r["rmse"]) - math.log(e0)) / (math.log(e1) - math.log(e0))
                t = math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0)))
                break
        ratios.append({"scene": r["scene"], "light_samples": r["light_samples"], "noise": r["noise"],
                       "mean_spp": f"{r['mean_spp']:.1f}", "rmse": f"{r['rmse']:.5g}", "seconds": f"{r['seconds']:.3f}",
                       "uniform_seconds": "" if t is None else f"{t:.3f}",
                       "time_ratio": "" if t is None else f"{r['seconds'] / t:.3f}", "mean_rel": r.get("mean_rel", "")})
    if ratios:
        with open(os.path.join(out, "adaptive.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(ratios[0]))
            w.writeheader()
            w.writerows(ratios)
        print("| scene | light samples | noise | mean spp | RMSE | seconds | uniform Sobol' at that RMSE | ratio | image mean vs reference |")
        print("|---|---|---|---|---|---|---|---|---|")
        for x in ratios:
            print(f"| {x['scene']} | {x['light_samples']} | {x['noise']} | {x['mean_spp']} | {x['rmse']} | {x['seconds']} | "
                  f"{x['uniform_seconds'] or 'out of range'} | {x['time_ratio'] or 'n/a'} | {x['mean_rel']} |")
        print()

    print("| scene | sampler | slope at 1 light sample (solid angle) | at 4 | at 16 |")
    print("|---|---|---|---|---|")
    for scene in scenes:
        for sampler in [k for k in SAMPLER_COLORS if "adaptive" not in k]:
            got = {x["light_samples"]: x["slope"] for x in slopes if x["scene"] == scene and x["sampler"] == sampler
                   and x["light_strategy"] == "solid-angle"}
            if got:
                print(f"| {scene} | {sampler} | {got.get(1) or 'n/a'} | {got.get(4) or 'n/a'} | {got.get(16) or 'n/a'} |")
    print()
    print("| scene | runs on the front (sampler, spp, light samples, strategy: seconds, RMSE) |")
    print("|---|---|")
    for scene in scenes:
        items = [f"{x['sampler']} {x['spp']} {x['light_samples']} {x['light_strategy']}: {x['seconds']} s, {x['rmse']}"
                 for x in fronts if x["scene"] == scene]
        print(f"| {scene} | {'; '.join(items)} |")


if __name__ == "__main__":
    main()
