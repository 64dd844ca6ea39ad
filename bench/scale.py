#!/usr/bin/env python3
"""The scale sweep (bench/scale.sh runs this).

Beyond the original's range: the original scene with N random spheres, N from
1,000 to 1,000,000 on a log scale, their radius shrunk as 15 * (700 / N)^(1/3)
so that the spheres fill the same fraction of the box as the original's 700
(otherwise a million spheres of radius 15 would fill it 14 times over and every
ray would stop at the first). Small images (default 256 x 256, 1 spp): what
grows here is the cost per ray, not the number of rays.

Writes scale.csv (one row per run, median over repeats in the charts) and,
with matplotlib, the charts cost_per_ray and build_and_memory (one pair per
instruction set when the CSV holds more than one, as with --isa all:
cost_per_ray_avx2 and so on, and speedup_by_isa, each copy's time per ray
over the sse2 copy's), and prints
the fitted slopes: nanoseconds per ray per doubling of N for the BVH (log N
growth), the log-log slope of the cost per ray without a structure (1 = linear)
and of the build time (about 1 for N log N over this range).
"""
import argparse
import csv
import math
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from mpl import ensure_matplotlib, legend_outside, method_style, save_figure  # noqa: E402
import slices  # noqa: E402
from sweep import ensure_app, parse_raw, cpu_name, build_info, commit, isa_list  # noqa: E402

FIELDS = ["n", "radius", "mode", "builder", "repeat", "width", "height", "spp", "threads", "build_ms", "render_ms",
          "rays", "box_tests", "object_tests", "ns_per_ray", "nodes", "tree_depth", "structure_bytes",
          "bytes_per_object", "max_rss_kb", "cpu", "compiler", "flags", "isa", "ftz", "commit"]


def scene_file(out, n):
    """The original scene with N random spheres of the density-preserving radius."""
    radius = 15.0 * (700.0 / n) ** (1.0 / 3.0)
    with open(os.path.join(ROOT, "scenes", "original.toml")) as f:
        text = f.read()
    head, rest = text.split("[[random_spheres]]", 1)
    block, sep, tail = rest.partition("\n[[")
    block = re.sub(r"(?m)^count = \d+", f"count = {n}", block)
    block = re.sub(r"(?m)^radius = [0-9.]+", f"radius = {radius:.6g}", block)
    text = head + "[[random_spheres]]" + block + sep + tail
    path = os.path.join(out, "scenes", f"original-{n}.toml")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)
    return path, radius


def run(cmd):
    """Runs cmd; returns its stdout and the peak resident memory in KiB that
    the renderer reports of itself (peak_rss_kb in its raw line, VmHWM). Not
    os.wait4's ru_maxrss: a child forked from this Python process starts at
    the parent's size (about 48 MiB with matplotlib loaded) and reports that."""
    import tempfile
    with tempfile.TemporaryFile(mode="w+") as out, tempfile.TemporaryFile(mode="w+") as err:
        proc = subprocess.Popen(cmd, stdout=out, stderr=err, text=True)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        if proc.returncode != 0:
            sys.exit(f"scale: run failed: {' '.join(cmd)}\n{err.read()}")
        text = out.read()
        own = re.search(r"peak_rss_kb=(\d+)", text)
        return text, int(own.group(1)) if own else usage.ru_maxrss


def fit(xs, ys):
    """Least-squares slope and intercept."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx else float("nan")
    return b, my - b * mx


def analyse(csv_path, out):
    every_row = list(csv.DictReader(open(csv_path, newline="")))
    isas = sorted({r.get("isa", "") for r in every_row}, key=lambda i: ISA_ORDER.get(i, 9))
    lines = []
    for isa in isas:
        rows = [r for r in every_row if r.get("isa", "") == isa]
        suffix = f"_{isa}" if len(isas) > 1 else ""
        lines += analyse_isa(rows, out, isa, suffix)
    if len(isas) > 1:
        lines += speedup_by_isa(every_row, isas, out)
    with open(os.path.join(out, "slopes.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"scale: wrote charts to {out}")


ISA_ORDER = {"sse2": 0, "avx2": 1, "avx512": 2}


def med(v, k):
    import statistics
    return statistics.median(float(r[k]) for r in v)


def speedup_by_isa(rows, isas, out):
    """Each copy's median time per ray over the first copy's (sse2), per
    structure and N, as a chart and one line per copy and structure."""
    from collections import defaultdict
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    by = defaultdict(lambda: defaultdict(list))
    for r in rows:
        by[(r["mode"], r["builder"], r.get("isa", ""))][int(r["n"])].append(r)
    base = isas[0]
    lines = []
    fig, ax = plt.subplots(figsize=(9, 4.6))
    for (mode, builder, isa), by_n in sorted(by.items()):
        if isa == base or (mode, builder, base) not in by:
            continue
        ref = by[(mode, builder, base)]
        ns = sorted(n for n in by_n if n in ref)
        if not ns:
            continue
        ratio = [med(ref[n], "ns_per_ray") / med(by_n[n], "ns_per_ray") for n in ns]
        lab = (mode if builder == "-" else f"{mode}, {builder}") + f": {isa}"
        ax.plot(ns, ratio, label=lab, **method_style(mode, builder))
        lines.append(f"{isa} over {base}, {mode}/{builder}: time per ray {min(ratio):.2f} to {max(ratio):.2f} "
                     f"times faster (N = {ns[0]} to {ns[-1]})")
    cpus = sorted({r.get("cpu", "") for r in rows} - {""})
    ax.set_xscale("log")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set(xlabel="random spheres N (log)", ylabel=f"time per ray of {base} / of the copy",
           title=f"Speed-up of each instruction set's copy over {base}\n{', '.join(cpus)}")
    ax.grid(alpha=0.3, which="both")
    legend_outside(ax)
    save_figure(fig, out, "speedup_by_isa")
    for l in lines:
        print("scale: " + l)
    return lines


def analyse_isa(rows, out, isa, suffix):
    from collections import defaultdict
    series = defaultdict(lambda: defaultdict(list))
    for r in rows:
        series[(r["mode"], r["builder"])][int(r["n"])].append(r)

    lines = []
    for (mode, builder), by_n in sorted(series.items()):
        ns = sorted(by_n)
        if len(ns) < 2:
            continue
        cost = [med(by_n[n], "ns_per_ray") for n in ns]
        tests = [(med(by_n[n], "box_tests") + med(by_n[n], "object_tests")) / med(by_n[n], "rays") for n in ns]
        if mode == "none":
            s, _ = fit([math.log(n) for n in ns], [math.log(c) for c in cost])
            st, _ = fit([math.log(n) for n in ns], [math.log(t) for t in tests])
            lines.append(f"{isa}{' ' if isa else ''}{mode}: cost per ray grows as N^{s:.2f} (tests per ray as N^{st:.2f}); 1.00 is linear")
        else:
            s, _ = fit([math.log2(n) for n in ns], cost)
            st, _ = fit([math.log2(n) for n in ns], tests)
            sl, _ = fit([math.log(n) for n in ns], [math.log(c) for c in cost])
            b, _ = fit([math.log(n) for n in ns], [math.log(max(1e-6, med(by_n[n], "build_ms"))) for n in ns])
            mem = med(by_n[ns[-1]], "bytes_per_object")
            lines.append(f"{isa}{' ' if isa else ''}{mode}/{builder}: +{s:.1f} ns and +{st:.2f} tests per ray per doubling of N "
                         f"(log-log slope of the cost {sl:.2f}); build time grows as N^{b:.2f}; "
                         f"{mem:.0f} structure bytes per object at N = {ns[-1]}")
    for l in lines:
        print("scale: " + l)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    r0 = rows[0]
    cpus = sorted({r.get("cpu", "") for r in rows} - {""})
    setting = (f"{r0['width']} x {r0['height']}, {r0['spp']} spp, {r0['threads']} threads" +
               (f"; {', '.join(cpus)}" if cpus else "") + (f", {isa} copy" if isa else ""))
    fig, axes = plt.subplots(1, 3, figsize=(19, 4.6))
    for (mode, builder), by_n in sorted(series.items()):
        ns = sorted(by_n)
        lab = mode if builder == "-" else f"{mode}, {builder}"
        tests = [(med(by_n[n], "box_tests") + med(by_n[n], "object_tests")) / med(by_n[n], "rays") for n in ns]
        axes[0].plot(ns, [med(by_n[n], "ns_per_ray") for n in ns], label=lab, **method_style(mode, builder))
        axes[1].plot(ns, tests, label=lab, **method_style(mode, builder))
        if mode != "none":
            axes[2].plot(ns, tests, label=lab, **method_style(mode, builder))
    for ax, name in ((axes[0], "time per ray (ns)"), (axes[1], "box + object tests per ray")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set(xlabel="random spheres N (log)", ylabel=f"{name} (log)", title=f"{name.capitalize()}\n{setting}")
        ax.grid(alpha=0.3, which="both")
    # Linear in log N is a straight line on a log x axis with a linear y axis.
    axes[2].set_xscale("log")
    axes[2].set(xlabel="random spheres N (log)", ylabel="box + object tests per ray (linear)",
                title="With a BVH: tests per ray against log N\n(none, linear in N, is left out)")
    axes[2].grid(alpha=0.3, which="both")
    # One legend for the three panels, from the first (which has every method).
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="center right", fontsize=8)
    save_figure(fig, out, "cost_per_ray" + suffix, rect=(0, 0, 0.91, 1))

    fig, axes = plt.subplots(1, 2, figsize=(14, 4.6))
    for (mode, builder), by_n in sorted(series.items()):
        if mode == "none":
            continue
        ns = sorted(by_n)
        lab = f"{mode}, {builder}"
        axes[0].plot(ns, [med(by_n[n], "build_ms") for n in ns], label=lab, **method_style(mode, builder))
        axes[1].plot(ns, [med(by_n[n], "bytes_per_object") for n in ns], label=lab, **method_style(mode, builder))
    ns_all = sorted({int(r["n"]) for r in rows})
    ref = [n * math.log2(n) for n in ns_all]
    some = [med(v[max(v)], "build_ms") for (m, b), v in series.items() if m != "none"]
    if some:
        scale = max(some) / ref[-1]
        axes[0].plot(ns_all, [x * scale for x in ref], "k:", label="N log N (reference)")
    axes[0].set_xscale("log"), axes[0].set_yscale("log")
    axes[0].set(xlabel="random spheres N (log)", ylabel="build time (ms, log)",
                title=f"BVH build time (dotted: N log N, scaled)\n{setting}")
    axes[1].set_xscale("log")
    axes[1].set(xlabel="random spheres N (log)", ylabel="structure bytes per object", title="Memory per object")
    axes[1].set_title("Memory per object (bvh's hollow markers lie on mix's where they coincide)", fontsize=9)
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
    legend_outside(axes[1])
    save_figure(fig, out, "build_and_memory" + suffix)
    return lines


def main():
    ensure_matplotlib(__file__)
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--app", help="raytracer executable (default: build/raytracer, built when missing)")
    p.add_argument("--counts", default="1000,3000,10000,30000,100000,300000,1000000")
    p.add_argument("--configs", default="none/-,bvh/sah,mix/sah,mix/median", help="mode/builder pairs")
    p.add_argument("--none-max", type=int, default=100000, help="largest N for mode none (its cost is linear)")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--width", type=int, default=256)
    p.add_argument("--height", type=int, default=256)
    p.add_argument("--spp", type=int, default=1)
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--isa", default="", help="instruction-set copies to run, as sse2,avx2 or all (every copy this CPU "
                   "runs; each is a column value and a chart); default: the app's own choice, the widest")
    p.add_argument("--out", default=os.path.join(HERE, "results", "scale"))
    p.add_argument("--plot-only", action="store_true", help="only redraw the charts from scale.csv")
    slices.add_option(p)
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    csv_path = os.path.join(a.out, "scale.csv")
    if a.plot_only:
        analyse(csv_path, a.out)
        return 0
    app, build_dir = ensure_app(a.app)
    compiler, flags = build_info(build_dir)
    machine = {"cpu": cpu_name(), "compiler": compiler, "flags": flags, "commit": commit()}
    done = set()
    if os.path.exists(csv_path):
        for r in csv.DictReader(open(csv_path, newline="")):
            done.add((r["n"], r["mode"], r["builder"], r["repeat"], r.get("isa", "") if a.isa else ""))
    counts = [int(x) for x in a.counts.split(",")]
    configs = [tuple(c.split("/")) for c in a.configs.split(",")]
    isas = isa_list(app, a.isa)
    every = [(rep, n, m, b, isa) for rep in range(1, a.repeats + 1) for n in counts for (m, b) in configs
             for isa in isas if not (m == "none" and n > a.none_max)]
    keys = [(str(n), m, b, str(rep)) + ((isa,) if a.isa else ()) for (rep, n, m, b, isa) in every]
    fields = ("n", "mode", "builder", "repeat") + (("isa",) if a.isa else ())
    todo = [r for r in slices.take(every, keys, a.slice, csv_path, fields)
            if (str(r[1]), r[2], r[3], str(r[0]), r[4]) not in done]
    new = not os.path.exists(csv_path) or os.path.getsize(csv_path) == 0
    start = time.time()
    with open(csv_path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        if new:
            w.writeheader()
        for i, (rep, n, mode, builder, isa) in enumerate(todo):
            scene, radius = scene_file(a.out, n)
            cmd = [app, scene, "--headless", "--stats", "--structure", mode, "--width", str(a.width), "--height",
                   str(a.height), "--spp", str(a.spp), "--threads", str(a.threads), "--output",
                   os.path.join(a.out, "last.png")]
            if mode != "none":
                cmd += ["--bvh", builder]
            if isa:
                cmd += ["--isa", isa]
            out, rss = run(cmd)
            raw = parse_raw(out)
            rays = sum(int(raw.get(k, 0)) for k in ("camera", "shadow", "bounce", "reflection", "refraction"))
            threads = int(raw["threads"])
            w.writerow({"n": n, "radius": f"{radius:.6g}", "mode": mode, "builder": builder, "repeat": rep,
                        "width": a.width, "height": a.height, "spp": a.spp, "threads": threads,
                        "build_ms": raw["build_ms"], "render_ms": raw["render_ms"], "rays": rays,
                        "box_tests": raw["box_tests"], "object_tests": raw["object_tests"],
                        # Time per ray per thread: the render's wall time times the threads, over the rays.
                        "ns_per_ray": f"{float(raw['render_ms']) * 1e6 * threads / rays:.2f}",
                        "nodes": raw["nodes"], "tree_depth": raw["depth"], "structure_bytes": raw["structure_bytes"],
                        "bytes_per_object": f"{int(raw['structure_bytes']) / int(raw['objects']):.2f}",
                        "max_rss_kb": rss, "isa": raw.get("isa", ""), "ftz": raw.get("ftz", ""), **machine})
            f.flush()
            os.fsync(f.fileno())
            print(f"[{i + 1}/{len(todo)}] N={n} {mode}/{builder}{' ' + isa if isa else ''} rep {rep}: {float(raw['render_ms']):.0f} ms render, "
                  f"{float(raw['build_ms']):.1f} ms build, {rss / 1024:.0f} MiB peak; "
                  f"{time.time() - start:.0f} s elapsed", flush=True)
    analyse(csv_path, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
