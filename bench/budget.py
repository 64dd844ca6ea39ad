#!/usr/bin/env python3
"""--time and --error against an oracle and the scene's own settings
(bench/budget.sh runs this).

Per scene, at --size x --size:
- a path-traced reference (Sobol', --ref-spp samples, seeds 1001 and 1002,
  averaged; refs/ in the output folder, remade only when missing);
- the oracle's sweep: each of the methods --time weighs (Whitted and path
  tracing, 1 and 4 light samples, either light strategy, Sobol') and the
  scene file's own settings, at 1, 2, 4, ... spp until a run takes longer
  than the largest budget; its frontier at time T is the least error of any
  run that took at most T (an oracle that knows the whole sweep);
- the scene file's own settings as they are, and --time at that same wall
  time and at each --budgets value;
- --error at each --targets value.
Each image's error is the relative RMSE against the reference:
sqrt(mean((x - r)^2)) / mean(r) over pixels and channels (the reference's
own noise is in it; ref_noise says how much, from the two seeds' halves).
Wall times are the whole process's (load, pilots and render), one run each.
Writes frontier.csv (every run of the sweep), budget.csv and budget.md (the
tables) and budget.png/.svg (the chart) into --out. --frontier takes the
sweep from an earlier frontier.csv (a change to the choice leaves the
methods' renders as they were); --extend carries some of its methods on to
a longer budget.
"""
import argparse
import csv
import math
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mpl  # noqa: E402
import pfm  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = ["first", "cornell", "glass", "default", "original-next", "materials"]
# What --time weighs (render/budget.cpp), as command-line options; "own" is the scene file's settings.
METHODS = [(f"{i} {ls} {st}", ["--integrator", i, "--light-samples", str(ls), "--light-strategy", st,
                               "--sampler", "sobol"])
           for i in ("path", "whitted") for ls in (1, 4) for st in ("solid-angle", "area")] + [("own", [])]


def run(app, args):
    t0 = time.monotonic()
    p = subprocess.run([app] + args, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        raise SystemExit(f"budget: {' '.join(args)} failed: {p.stderr.strip()}")
    return wall, p.stdout


def rel_rmse(x, r):
    mean = sum(r) / len(r)
    return math.sqrt(sum((a - b) ** 2 for a, b in zip(x, r)) / len(r)) / mean if mean > 0 else float("nan")


def short(method):
    """'path tracing, sobol, 1 light sample, solid angle' or a sweep key -> 'path 1 solid-angle'."""
    if method in ("own", "scene file's"):
        return "own"
    if method.startswith("-> "):
        return "-> " + short(method[3:])
    m = re.match(r"(path tracing|Whitted), sobol, (\d+) light samples?, (solid angle|area)", method)
    if m:
        return f"{'path' if m.group(1) == 'path tracing' else 'whitted'} {m.group(2)} {m.group(3).replace(' ', '-')}"
    return method


def method_of(chose, out):
    """The method that made the image: the chosen one, or the one the render switched to (marked "->")."""
    sw = re.search(r"switched from .*? to (.*?) after \d+ spp", out)
    if sw:
        return "-> " + sw.group(1)
    return chose.group(1) if chose else "?"


def best(points, within, rank):
    """The run of points that `within` admits with the least `rank` (None if none)."""
    admitted = [p for p in points if within(p)]
    return min(admitted, key=rank) if admitted else None


def oracle_error(points, t):
    """The oracle at time t: the least error of any run within t."""
    return best(points, lambda p: p["wall_s"] <= t, lambda p: p["error"])


def oracle_time(points, e):
    """The oracle for error e: the least time of any run within e."""
    return best(points, lambda p: p["error"] <= e, lambda p: p["wall_s"])


def chart(out, scenes, frontier, results):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cols = min(3, len(scenes))
    rows = (len(scenes) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.0 * rows), squeeze=False)
    colors = {"path": "tab:blue", "whitted": "tab:orange", "own": "tab:gray"}
    for ax, scene in zip(axes.flat, scenes):
        pts = [p for p in frontier if p["scene"] == scene]
        for key, _ in METHODS:
            line = sorted((p for p in pts if p["method"] == key), key=lambda p: p["wall_s"])
            if not line:
                continue
            kind = key.split()[0]
            style = "-" if "solid-angle" in key else "--" if "area" in key else ":"
            ax.plot([p["wall_s"] for p in line], [p["error"] for p in line], style, color=colors[kind],
                    alpha=0.35 if key.split()[1:2] == ["4"] else 0.6, linewidth=1)
        env, best = [], None  # the oracle's front: the least error of any run within the time
        for p in sorted(pts, key=lambda p: p["wall_s"]):
            if best is None or p["error"] < best:
                best = p["error"]
                env.append((p["wall_s"], best))
        if env:
            ax.step([t for t, _ in env], [e for _, e in env], where="post", color="black", linewidth=2,
                    label="oracle (best run within the time)")
        for r in results:
            if r["scene"] != scene or r["error"] == "":
                continue
            if r["kind"] == "own":
                ax.plot(float(r["wall_s"]), float(r["error"]), "s", color="tab:gray", markersize=7,
                        label="scene file's settings")
                continue
            kind = short(r["method"]).replace("-> ", "").split()[0]
            marker = "o" if r["kind"] == "time" else "^"
            ax.plot(float(r["wall_s"]), float(r["error"]), marker, color=colors.get(kind, "black"), markersize=8,
                    markeredgecolor="black")
            ax.annotate(short(r["method"]).replace("solid-angle", "SA"), (float(r["wall_s"]), float(r["error"])),
                        textcoords="offset points", xytext=(5, 4), fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(scene, fontsize=10)
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("relative RMSE")
        ax.grid(True, which="both", alpha=0.2)
    for ax in list(axes.flat)[len(scenes):]:
        ax.axis("off")
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color="tab:blue", label="path tracing (solid: solid angle, dashed: area)"),
               Line2D([], [], color="tab:orange", label="Whitted"),
               Line2D([], [], color="tab:gray", linestyle=":", label="scene file's settings, more spp"),
               Line2D([], [], color="black", linewidth=2, label="oracle: least error within the time"),
               Line2D([], [], marker="o", linestyle="", color="white", markeredgecolor="black", label="--time"),
               Line2D([], [], marker="^", linestyle="", color="white", markeredgecolor="black", label="--error"),
               Line2D([], [], marker="s", linestyle="", color="tab:gray", label="scene file's settings")]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8)
    mpl.save_figure(fig, out, "budget", rect=(0, 0.07, 1, 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--app", default=os.path.join(ROOT, "build", "raytracer"))
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "budget"))
    ap.add_argument("--scenes", default=",".join(SCENES))
    ap.add_argument("--budgets", default="1,10", help="seconds, comma-separated (default 1,10)")
    ap.add_argument("--targets", default="0.3,0.1", help="--error targets, comma-separated (default 0.3,0.1)")
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--ref-spp", type=int, default=4096)
    ap.add_argument("--frontier", help="take the oracle's sweep from this frontier.csv (of the same size and "
                    "machine) instead of running it: its methods render what they did")
    ap.add_argument("--extend", default="", help="with --frontier: these sweep methods (comma-separated keys, "
                    "e.g. 'path 1 solid-angle') go on doubling their spp past the kept sweep's last run until a run "
                    "takes longer than the largest budget (an oracle for a longer budget that knows those methods "
                    "beyond the kept sweep)")
    a = ap.parse_args()
    mpl.ensure_matplotlib(__file__)  # first: it may run this script again under another Python
    kept = []
    if a.frontier:
        with open(a.frontier) as f:
            kept = [{"scene": x["scene"], "method": x["method"], "spp": int(x["spp"]), "wall_s": float(x["wall_s"]),
                     "error": float(x["error"])} for x in csv.DictReader(f)]
    os.makedirs(os.path.join(a.out, "refs"), exist_ok=True)
    size = ["--width", str(a.size), "--height", str(a.size), "--headless"]
    budgets = [float(b) for b in a.budgets.split(",") if b]
    targets = [float(e) for e in a.targets.split(",") if e]
    img = os.path.join(a.out, "run.pfm")
    frontier, results = [], []
    scenes = a.scenes.split(",")
    for scene in scenes:
        refs = []
        for seed in (1001, 1002):
            ref = os.path.join(a.out, "refs", f"{scene}-{a.size}-{a.ref_spp}-{seed}.pfm")
            if not os.path.exists(ref):
                print(f"budget: reference {scene} seed {seed} ({a.ref_spp} spp)", flush=True)
                run(a.app, [scene] + size + ["--integrator", "path", "--sampler", "sobol", "--spp", str(a.ref_spp),
                                             "--seed", str(seed), "--output", ref])
            refs.append(pfm.read(ref)[2])
        r = [(x + y) / 2 for x, y in zip(*refs)]
        mean = sum(r) / len(r)
        ref_noise = math.sqrt(sum(((x - y) / 2) ** 2 for x, y in zip(*refs)) / len(r)) / mean

        def error_of():
            return rel_rmse(pfm.read(img)[2], r)

        # The oracle's sweep.
        if any(p["scene"] == scene for p in kept):
            frontier += [p for p in kept if p["scene"] == scene]
            for key, opts in [(k, o) for k, o in METHODS if k in a.extend.split(",")]:
                done = [p for p in frontier if p["scene"] == scene and p["method"] == key]
                spp = 2 * max((p["spp"] for p in done), default=0) or 1
                while spp <= 65536 and not any(p["wall_s"] > max(budgets) for p in done):
                    wall, _ = run(a.app, [scene] + size + opts + ["--spp", str(spp), "--output", img])
                    done.append({"scene": scene, "method": key, "spp": spp, "wall_s": wall, "error": error_of()})
                    frontier.append(done[-1])
                    spp *= 2
                print(f"budget: {scene} {key}: extended to {len(done)} runs", flush=True)
        for key, opts in METHODS if not any(p["scene"] == scene for p in kept) else []:
            spp = 1
            while spp <= 65536:
                wall, _ = run(a.app, [scene] + size + opts + ["--spp", str(spp), "--output", img])
                frontier.append({"scene": scene, "method": key, "spp": spp, "wall_s": wall, "error": error_of()})
                if wall > max(budgets):
                    break
                spp *= 2
            print(f"budget: {scene} {key}: {len([p for p in frontier if p['scene'] == scene and p['method'] == key])}"
                  " runs", flush=True)
        pts = [p for p in frontier if p["scene"] == scene]

        def row(kind, budget, wall, method, spp, predicted, error, oracle):
            return {"scene": scene, "kind": kind, "budget": budget, "wall_s": f"{wall:.2f}", "method": method,
                    "spp": spp, "predicted": predicted, "error": f"{error:.4g}", "ref_noise": f"{ref_noise:.3g}",
                    "oracle_method": short(oracle["method"]) if oracle else "",
                    "oracle_spp": oracle["spp"] if oracle else "",
                    "oracle_s": f"{oracle['wall_s']:.2f}" if oracle else "",
                    "oracle_error": f"{oracle['error']:.4g}" if oracle else ""}

        own_wall, _ = run(a.app, [scene] + size + ["--output", img])
        own_error = error_of()
        results.append(row("own", "", own_wall, "scene file's", "", "", own_error, oracle_error(pts, own_wall)))
        print(results[-1], flush=True)
        for budget in [own_wall] + budgets:
            wall, out = run(a.app, [scene] + size + ["--time", f"{budget:.3f}", "--output", img])
            m = re.search(r"chose (.*?), (\d+) spp: estimated error ([\d.]+) %", out)
            taken = re.search(r"time budget: (\d+) spp", out)
            results.append(row("time", f"{budget:.2f}", wall, method_of(m, out), taken.group(1) if taken else "",
                               f"{float(m.group(3)) / 100:.4g}" if m else "", error_of(), oracle_error(pts, budget)))
            # The scene file's own settings at that time: as they are at
            # their own time, else their best run of the sweep within it.
            own_then = oracle_error([p for p in pts if p["method"] == "own"], budget)
            results[-1]["own_error"] = (f"{own_error:.4g}" if budget == own_wall
                                        else f"{own_then['error']:.4g}" if own_then else "")
            print(results[-1], flush=True)
        for target in targets:
            wall, out = run(a.app, [scene] + size + ["--error", f"{target}", "--output", img])
            m = re.search(r"chose (.*?), (\d+) spp:", out)
            e = re.search(r"error target: (met|not met), estimated ([\d.e+-]+) % at (\d+) spp", out)
            results.append(row("error", f"{target}", wall, method_of(m, out), e.group(3) if e else "",
                               f"{float(e.group(2)) / 100:.4g}" if e else "", error_of(), oracle_time(pts, target)))
            print(results[-1], flush=True)
    os.remove(img)

    info = {}
    for line in open("/proc/cpuinfo"):
        k, _, v = line.partition(":")
        info.setdefault(k.strip(), v.strip())
    cpu = f"{info.get('model name', '?')} (family {info.get('cpu family', '?')}, model {info.get('model', '?')})"
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    with open(os.path.join(a.out, "frontier.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["scene", "method", "spp", "wall_s", "error"])
        w.writeheader()
        for p in frontier:
            w.writerow({**p, "wall_s": f"{p['wall_s']:.3f}", "error": f"{p['error']:.4g}"})
    fields = ["scene", "kind", "budget", "wall_s", "method", "spp", "predicted", "error", "ref_noise", "own_error",
              "oracle_method", "oracle_spp", "oracle_s", "oracle_error"]
    with open(os.path.join(a.out, "budget.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, restval="")
        w.writeheader()
        w.writerows(results)

    def ratio(x, y):
        return f"{float(x) / float(y):.2f}" if x not in ("", None) and y not in ("", None) and float(y) > 0 else ""

    with open(os.path.join(a.out, "budget.md"), "w") as f:
        f.write(f"{a.size} x {a.size}, reference {a.ref_spp} spp x 2 seeds (path, Sobol'); {cpu}, "
                f"{os.cpu_count()} threads; commit {commit}; {time.strftime('%Y-%m-%d')}. One run each; wall "
                "times are whole processes. The oracle: the least error of any run of the sweep (8 methods and "
                "the scene file's own settings at 1, 2, 4, ... spp) within the time; for --error the least time "
                "of any run within the error. The sweep: "
                + (f"kept from an earlier run ({os.path.basename(a.frontier)}"
                   + (f"; extended here: {a.extend}" if a.extend else "") + ")" if a.frontier else "this run's")
                + ". A method marked -> is what the render switched to.\n\n")
        def table(title, kind, columns, cells):
            f.write(f"{title}\n\n| " + " | ".join(columns) + " |\n|" + "---|" * len(columns) + "\n")
            for x in results:
                if x["kind"] == kind:
                    f.write("| " + " | ".join(str(c) for c in cells(x)) + " |\n")

        def common(x):
            return [x["scene"], x["budget"], x["wall_s"], short(x["method"]), x["spp"], x["predicted"], x["error"]]

        table("--time", "time", ["scene", "budget s", "wall s", "chose", "spp", "predicted", "error",
                                 "oracle (method, spp)", "error / oracle's", "scene file's own at that time"],
              lambda x: common(x) + [
                  f"{x['oracle_error']} ({x['oracle_method']}, {x['oracle_spp']})" if x["oracle_error"] else "none",
                  ratio(x["error"], x["oracle_error"]), x.get("own_error", "")])
        f.write("\n")
        table("--error", "error", ["scene", "target", "wall s", "chose", "spp", "estimated", "achieved",
                                   "achieved / target", "oracle's time (method, spp)", "time / oracle's"],
              lambda x: common(x) + [
                  ratio(x["error"], x["budget"]),
                  f"{x['oracle_s']} ({x['oracle_method']}, {x['oracle_spp']})" if x["oracle_s"] else
                  "none in the sweep", ratio(x["wall_s"], x["oracle_s"])])
        f.write("\nReference noise per scene: " + ", ".join(
            f"{s} {next(x['ref_noise'] for x in results if x['scene'] == s)}" for s in scenes) + ".\n")
    chart(a.out, scenes, frontier, results)
    print(f"budget: wrote {a.out}/budget.csv, budget.md, frontier.csv and budget.png")


if __name__ == "__main__":
    main()
