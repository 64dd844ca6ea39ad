"""Efficiency beside Mitsuba 3 (bench/mitsuba.sh --efficiency runs this).

Per scene (cornell, default, glass unless --scenes), thread count (--threads,
default 1,2) and samples per pixel (16 to 1024 in powers of two): ours, path
tracing with Sobol' and 1 light sample (the accuracy sweep's best path
method), and Mitsuba's path tracer with its independent sampler, alternated
run by run on the same machine, each timed on its render alone (ours: the
app's render ms; Mitsuba: mi.render after an identical warm-up call, so
the JIT's compile is not counted; --repeats runs of each, alternated, the
median kept; passes of at most 256 spp, which keeps
llvm_ad_rgb's wavefront in memory).

The truth is a path-traced reference made as the accuracy sweep makes its
own (refs(): ours, Sobol', 1 light sample, two seeds of --ref-spp, default
2048). The error is the relative RMSE, the RMSE over the reference's mean,
with the reference's own noise taken out (RMSE^2 - noise^2, the noise from
the two seeds' per-pixel difference); the efficiency is
1 / (error^2 x seconds). Writes efficiency.csv and efficiency.md (the ratio
ours / Mitsuba per scene, threads and spp) to --out.
"""
import csv
import math
import os
import shutil
import statistics
import tempfile
import time

import mitsuba_compare as mc
import sweep

SPPS = [16, 32, 64, 128, 256, 512, 1024]
FIELDS = ["scene", "renderer", "variant", "threads", "spp", "repeats", "seconds", "rmse", "rel_error", "efficiency", "width", "height",
          "ref_noise", "cpu", "commit", "date"]


def refs(a, np, scenes, size):
    """Per scene, the truth: the mean of two path-traced renders of ours
    (Sobol', 1 light sample, seeds 1001 and 1002, --ref-spp each, as the
    accuracy sweep makes its path references), kept in OUT/refs (out of git),
    and the per-pixel variance of that mean, (a - b)^2 / 4."""
    folder = os.path.join(a.out, "refs")
    os.makedirs(folder, exist_ok=True)
    out = {}
    for s in scenes:
        halves = [os.path.join(folder, f"{s}-{size}-{a.ref_spp}-{seed}.pfm") for seed in (1001, 1002)]
        for seed, path in zip((1001, 1002), halves):
            if not os.path.exists(path):
                print(f"mitsuba: reference for {s}, seed {seed}: {a.ref_spp} spp at {size} x {size}", flush=True)
                mc.ours(a.app, os.path.join(mc.ROOT, "scenes", s + ".toml"), path + ".tmp.pfm", size, size, a.ref_spp, seed,
                        sampler="sobol", light_samples=1)
                os.replace(path + ".tmp.pfm", path)
        h1, h2 = (mc.read_pfm(np, p) for p in halves)
        out[s] = ((h1 + h2) / 2, (h1 - h2) ** 2 / 4)
    return out


def run(a, mi, np):
    import drjit as dr
    variant = a.variant
    if variant == "scalar_rgb":  # the default of the agreement: here the vectorised one where it runs
        variant = mc.vectorised_variant(mi)
    scenes = a.scenes.split(",") if a.scenes else mc.EFFICIENCY_SCENES
    size = a.size
    threads = [int(t) for t in a.threads.split(",")]
    spps = [16, 32] if a.quick else SPPS
    truth = refs(a, np, scenes, size)
    os.makedirs(a.out, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="rt-mitsuba-eff-")
    csv_path = os.path.join(a.out, "efficiency.csv")
    rows = []
    with open(csv_path, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=FIELDS)
        wr.writeheader()
        for scene in scenes:
            path = os.path.join(mc.ROOT, "scenes", scene + ".toml")
            doc, folder = mc.load(path)
            ref, ref_var = truth[scene]
            scale = float(ref.mean())
            noise = math.sqrt(float(ref_var.mean()))

            def error(img):
                se = float(((img - ref) ** 2).mean()) - noise ** 2
                return math.sqrt(max(se, 0.0)), math.sqrt(max(se, 0.0)) / scale

            scene_mi = mi.load_dict(mc.translate(doc, folder, mi, size, size, 256, 1))  # spp= set per render
            for n in threads:
                dr.set_thread_count(n)
                for spp in spps:
                    out = os.path.join(tmp, f"{scene}.pfm")
                    t_ours, t_mi = [], []
                    for rep in range(a.repeats):  # alternated, the median kept: the machine is shared
                        raw = mc.ours(a.app, path, out, size, size, spp, 1, sampler="sobol", light_samples=1, threads=n)
                        t_ours.append(float(raw["render_ms"]) / 1000)
                        img, secs, done, k = 0.0, 0.0, 0, 0
                        while done < spp:
                            part = min(256, spp - done)
                            if rep == 0:
                                mc.theirs(mi, np, scene_mi, part, 1 + k)  # the JIT compiles its kernel
                            chunk, s = mc.theirs(mi, np, scene_mi, part, 1 + k)
                            img = img + chunk * part
                            secs += s
                            done += part
                            k += 1
                        t_mi.append(secs)
                    results = [("ours", "", statistics.median(t_ours), mc.read_pfm(np, out)),
                               ("mitsuba", variant, statistics.median(t_mi), img / spp)]
                    for who, var, secs, img in results:
                        rmse, rel = error(img)
                        row = {"scene": scene, "renderer": who, "variant": var, "threads": n, "spp": spp, "repeats": a.repeats,
                               "seconds": f"{secs:.4f}", "rmse": f"{rmse:.6g}", "rel_error": f"{rel:.6g}",
                               "efficiency": f"{1 / (rel * rel * secs):.6g}" if rel > 0 else "",
                               "width": size, "height": size, "ref_noise": f"{noise:.6g}",
                               "cpu": sweep.cpu_name(), "commit": sweep.commit(), "date": time.strftime("%Y-%m-%d")}
                        wr.writerow(row)
                        rows.append(row)
                    f.flush()
                    o, m = rows[-2], rows[-1]
                    ratio = float(o["efficiency"]) / float(m["efficiency"])
                    print(f"{scene}, {n} thread{'s' if n > 1 else ''}, {spp} spp: ours {float(o['rel_error']):.4f} in "
                          f"{float(o['seconds']):.3f} s, Mitsuba {variant} {float(m['rel_error']):.4f} in "
                          f"{float(m['seconds']):.3f} s: efficiency ratio {ratio:.2f}", flush=True)
    shutil.rmtree(tmp, ignore_errors=True)
    write_table(rows, os.path.join(a.out, "efficiency.md"), variant)
    print(f"mitsuba: wrote {csv_path} and efficiency.md")
    return 0


def write_table(rows, path, variant):
    """efficiency.md from the CSV's rows (strings, as csv.DictReader gives them)."""
    rows = [{k: str(v) for k, v in r.items()} for r in rows]
    by = {(r["scene"], r["threads"], r["spp"], r["renderer"]): r for r in rows}
    keys = sorted({(r["scene"], r["threads"]) for r in rows}, key=lambda k: (k[0], int(k[1])))
    spps = sorted({int(r["spp"]) for r in rows})
    with open(path, "w") as f:
        r0 = rows[0]
        f.write(f"Efficiency 1 / (relative RMSE^2 x seconds), ours (path, Sobol', 1 light sample) over Mitsuba 3 "
                f"{variant} (path, independent), {r0['width']} x {r0['height']}; {r0['cpu']}, commit {r0['commit']}, "
                f"{r0['date']}.\n\n| scene | threads | " + " | ".join(f"{s} spp" for s in spps) + " |\n|---|---|"
                + "---|" * len(spps) + "\n")
        for scene, n in keys:
            cells = []
            for s in spps:
                o, m = by.get((scene, n, str(s), "ours")), by.get((scene, n, str(s), "mitsuba"))
                cells.append(f"{float(o['efficiency']) / float(m['efficiency']):.2f}" if o and m else "")
            f.write(f"| {scene} | {n} | " + " | ".join(cells) + " |\n")
