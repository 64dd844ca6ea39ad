#!/usr/bin/env python3
"""Whitted against path tracing: error against time (bench/integrators.sh runs this).

For each scene (cornell, default), at 96 pixels wide (the scene's aspect):
  - the truth: a path-traced reference, the mean of two renders with the
    Sobol' sampler at --ref-spp samples per pixel and 1 light sample, seeds
    1001 and 1002 (refs/SCENE-path.pfm; its noise: the RMS of half the two
    renders' difference, the standard error of their mean);
  - Whitted's converged image, the same with Whitted at 1024 spp
    (refs/SCENE-whitted.pfm): what Whitted's images converge to;
  - one run per integrator and samples per pixel (1 to 256 in powers of two;
    Sobol', 1 light sample, seed 1), each a separate process: its render time
    (the app's own render ms) and two RMSEs in linear radiance, against the
    truth (rmse_truth) and against its own integrator's converged image
    (rmse_convergence: for the path tracer the truth itself).
Whitted's error against the truth stops falling at its bias (the light it
does not carry); the path tracer's falls with time. integrators_plot.py
draws both against time and finds where they cross.

What the truth lacks: a unidirectional path tracer carries no light from a
point light through glass onto a diffuse surface (a path can neither sample
a point light through glass nor hit it), so caustics of point lights are
missing from it, as from Whitted. scenes/cornell is lit by an area light
alone; scenes/default has a point light beside its area light, and its
glass spheres' point-light caustics are missing from both.

Writes OUT/integrators.csv and OUT/refs.csv (default bench/results/integrators).
Standard library only.
"""
import argparse
import csv
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import pfm  # noqa: E402
import sweep  # noqa: E402  (cpu_name, commit, ensure_app, run_stats)
from accuracy import mean_and_noise, rmse  # noqa: E402

SCENES = ["cornell", "default"]
FIELDS = ["scene", "integrator", "spp", "width", "height", "render_ms", "rays", "rmse_truth", "rmse_convergence",
          "truth_noise", "whitted_bias", "cpu", "threads", "commit", "date"]
REF_FIELDS = ["scene", "integrator", "width", "height", "spp", "seconds", "noise", "mean", "cpu", "commit", "date"]


def scene_size(name, width):
    import tomllib
    with open(os.path.join(ROOT, "scenes", name + ".toml"), "rb") as f:
        r = tomllib.load(f).get("render", {})
    w, h = int(r.get("width", 640)), int(r.get("height", 480))
    return width, max(1, round(width * h / w))


def render(app, scene, integrator, out, w, h, spp, seed, threads):
    cmd = [app, os.path.join(ROOT, "scenes", scene + ".toml"), "--headless", "--stats", "--integrator", integrator,
           "--width", str(w), "--height", str(h), "--spp", str(spp), "--sampler", "sobol", "--light-samples", "1",
           "--seed", str(seed), "--output", out]
    if threads:
        cmd += ["--threads", str(threads)]
    return sweep.run_stats(cmd)


def reference(app, scene, integrator, refs, w, h, spp, threads, rows, cpu, commit):
    """The mean of two seeds' renders, and its noise; cached in refs/."""
    path = os.path.join(refs, f"{scene}-{integrator}.pfm")
    for r in rows:
        if r["scene"] == scene and r["integrator"] == integrator and int(r["spp"]) == spp and int(r["width"]) == w \
                and os.path.exists(path):
            return pfm.read(path)[2], float(r["noise"])
    t0 = time.time()
    images = []
    for seed in (1001, 1002):
        out = os.path.join(refs, f"{scene}-{integrator}-{seed}.pfm")
        render(app, scene, integrator, out, w, h, spp, seed, threads)
        images.append(pfm.read(out)[2])
        os.remove(out)
    mean, noise = mean_and_noise(*images)
    pfm.write(path, w, h, mean)
    row = {"scene": scene, "integrator": integrator, "width": w, "height": h, "spp": spp,
           "seconds": f"{time.time() - t0:.1f}", "noise": f"{noise:.6g}", "mean": f"{sum(mean) / len(mean):.6g}",
           "cpu": cpu, "commit": commit, "date": time.strftime("%Y-%m-%d")}
    rows.append(row)
    print(f"integrators: {scene} {integrator} reference, {2 * spp} spp: {row['seconds']} s, noise {noise:.3g}", flush=True)
    return mean, noise


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "integrators"))
    ap.add_argument("--app", default=None, help="the raytracer (default build/raytracer, built when missing)")
    ap.add_argument("--ref-spp", type=int, default=4096, help="samples per pixel of each of the truth's two renders")
    ap.add_argument("--width", type=int, default=96)
    ap.add_argument("--max-spp", type=int, default=256)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help="32 pixels wide, references of 64 spp, runs to 8 spp (a smoke test), "
                    "written to bench/results/quick/integrators unless --out is given")
    a = ap.parse_args()
    if a.quick:
        a.ref_spp, a.width, a.max_spp = 64, 32, 8
        if a.out == ap.get_default("out"):
            a.out = sweep.quick_folder("integrators")
    print(f"integrators: writing to {a.out}", flush=True)
    app = sweep.ensure_app(a.app)[0]
    refs = os.path.join(a.out, "refs")
    os.makedirs(refs, exist_ok=True)
    cpu, commit = sweep.cpu_name(), sweep.commit()
    ref_csv = os.path.join(a.out, "refs.csv")
    ref_rows = list(csv.DictReader(open(ref_csv))) if os.path.exists(ref_csv) else []
    rows = []
    for scene in SCENES:
        w, h = scene_size(scene, a.width)
        truth, truth_noise = reference(app, scene, "path", refs, w, h, a.ref_spp, a.threads, ref_rows, cpu, commit)
        whitted, _ = reference(app, scene, "whitted", refs, w, h, min(a.ref_spp, 1024), a.threads, ref_rows, cpu, commit)
        bias = rmse(whitted, truth)
        print(f"integrators: {scene}: Whitted's converged image is {bias:.4g} RMSE from the truth (noise {truth_noise:.3g})",
              flush=True)
        spp = 1
        while spp <= a.max_spp:
            for integrator in ("whitted", "path"):
                out = os.path.join(refs, f"run-{scene}-{integrator}-{spp}.pfm")
                raw = render(app, scene, integrator, out, w, h, spp, 1, a.threads)
                img = pfm.read(out)[2]
                os.remove(out)
                rows.append({"scene": scene, "integrator": integrator, "spp": spp, "width": w, "height": h,
                             "render_ms": raw.get("render_ms", ""),
                             "rays": sum(int(raw.get(k, 0)) for k in ("camera", "shadow", "bounce", "reflection", "refraction")),
                             "rmse_truth": f"{rmse(img, truth):.6g}",
                             "rmse_convergence": f"{rmse(img, truth if integrator == 'path' else whitted):.6g}",
                             "truth_noise": f"{truth_noise:.6g}", "whitted_bias": f"{bias:.6g}", "cpu": cpu, "threads": raw.get("threads", ""),
                             "commit": commit, "date": time.strftime("%Y-%m-%d")})
            spp *= 2
        print(f"integrators: {scene} runs done", flush=True)
    with open(os.path.join(a.out, "integrators.csv"), "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=FIELDS)
        wr.writeheader()
        wr.writerows(rows)
    with open(ref_csv, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=REF_FIELDS)
        wr.writeheader()
        wr.writerows(ref_rows)
    print(f"integrators: wrote {os.path.join(a.out, 'integrators.csv')} and {ref_csv}")


if __name__ == "__main__":
    main()
