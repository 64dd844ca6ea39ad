#!/usr/bin/env python3
"""Errors against a reference, and their cost (bench/accuracy.sh runs this).

For each scene, a reference image: the mean of two renders with the Sobol'
sampler at --ref-spp samples per pixel and 16 light samples, seeds 1001 and
1002, at 128 x 128 (refs/SCENE.pfm, kept out of git; refs.csv says what each
cost). Its own noise is the RMS of half the two renders' difference (the
standard error of their mean, per pixel and channel).

Then one run per (scene, sampler, samples per pixel, light samples, light
strategy) as a separate process, seed 1: its render time (the app's own
`render ms`, load excluded) and its errors against the reference in linear
radiance, computed here: RMSE, and relative MSE as pbrt and Mitsuba report it
(per channel (x - r)^2 / (r^2 + 0.01), averaged); and the mean LDR-FLIP of
the scene's own tone-mapped image, with NVIDIA's flip-evaluator, which the
first run installs from PyPI into bench/.venv-flip (optional: when that
fails, or with --no-flip, the column stays empty). One CSV row per run, flushed as it finishes; a second call with the
same output folder skips the rows already there. Progress and the time left
are printed. Samples per pixel run 1 to 256 in powers of two (to 1024 for cmj
and sobol), light samples 1, 4 and 16, and adaptive sampling (--noise) with
Sobol' up to 1024 spp at five thresholds, with spp x light samples at most
--budget (default 4096: the costliest corner, 1024 spp at 16 light samples,
is left out; docs/benchmarks.md says what the sweep costs).

The integrator is a dimension too (--integrators, default whitted,path,mitsuba):
path tracing runs with cmj and sobol, 1 and 4 light samples, both strategies,
1 to 256 spp (no adaptive runs), against a reference of its own made the
same way with the path tracer and 1 light sample (refs/SCENE-SIZE-path.pfm).
Every run has two errors: rmse, relmse and flip against its own
integrator's reference (convergence: what more samples would reach), and
rmse_truth against the path-traced reference (truth: what the light
transport should give; for Whitted, its bias shows there).

"mitsuba" is Mitsuba 3's path tracer on the same scene files, translated by
bench/mitsuba_compare.py, 1 to 256 spp with its independent sampler: its
llvm_ad_rgb variant where an LLVM the JIT can use is found, else scalar_rgb
(the isa column names it), on the same threads, timed on its render call
after an untimed one that compiles the kernel, its errors against the same
path-traced reference (sampler "independent", light strategy "mitsuba": its
own). bench/mitsuba.sh --env installs it into bench/.venv-mitsuba the first
time; where it cannot, the sweep says so and runs without those rows.

Standard library only for the runs and metrics; bench/accuracy_plot.py draws
the charts (matplotlib).
"""
import argparse
import csv
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import pfm  # noqa: E402
import slices  # noqa: E402
import sweep  # noqa: E402  (cpu_name, build_info, commit, ensure_app, parse_raw, fmt_time)

SCENES = ["default", "cornell", "original-next", "glass"]
SAMPLERS = ["random", "stratified", "cmj", "sobol"]
MAX_SPP = {"random": 256, "stratified": 256, "cmj": 1024, "sobol": 1024}
LIGHT_SAMPLES = [1, 4, 16]
STRATEGIES = ["area", "solid-angle"]

NOISES = [0.05, 0.02, 0.01, 0.005, 0.0025]  # adaptive sampling's thresholds (sobol, up to 1024 spp)

INTEGRATORS = ["whitted", "path", "mitsuba"]
PATH_SAMPLERS = ["cmj", "sobol"]
PATH_LIGHT_SAMPLES = [1, 4]
PATH_MAX_SPP = 256

FIELDS = ["scene", "integrator", "sampler", "spp", "light_samples", "light_strategy", "noise", "mean_spp", "seed", "width",
          "height", "render_ms", "rays", "rmse", "relmse", "mean_rel", "flip", "rmse_truth", "ref_noise", "ref_spp",
          "truth_noise", "cpu", "threads", "isa", "ftz", "commit", "date"]
KEY = ("scene", "integrator", "sampler", "spp", "light_samples", "light_strategy", "noise", "seed", "width", "height")
REF_FIELDS = ["scene", "integrator", "width", "height", "spp", "light_samples", "seconds", "noise", "mean", "cpu", "commit",
              "date"]


def rmse(x, r):
    return math.sqrt(sum((a - b) ** 2 for a, b in zip(x, r)) / len(r))


def mean_and_noise(a, b):
    """Two renders of one image (other seeds): their mean, and its noise, the
    RMS of half their difference (the standard error of the mean)."""
    mean = [(x + y) / 2 for x, y in zip(a, b)]
    return mean, math.sqrt(sum(((x - y) / 2) ** 2 for x, y in zip(a, b)) / len(mean))


def relmse(x, r):
    return sum((a - b) ** 2 / (b * b + 0.01) for a, b in zip(x, r)) / len(r)


def scene_path(name):
    return name if name.endswith(".toml") else os.path.join(ROOT, "scenes", name + ".toml")


def tone_map(scene):
    """(white, gamma) of the scene's PNG encoding, for LDR-FLIP."""
    with open(scene_path(scene), "rb") as f:
        r = tomllib.load(f).get("render", {})
    return float(r.get("white", 1.0)), float(r.get("gamma", 2.2))


VENV = os.path.join(HERE, ".venv-flip")
VENV_PYTHON = os.path.join(VENV, "bin", "python")


def install_flip():
    """NVIDIA's flip-evaluator (and numpy) from PyPI into bench/.venv-flip,
    once; on failure the venv is removed and the sweep goes on without FLIP."""
    if os.path.exists(VENV_PYTHON):
        return
    print(f"accuracy: installing flip-evaluator into {VENV}", flush=True)
    log = VENV + ".log"
    with open(log, "w") as f:
        ok = all(subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT).returncode == 0 for cmd in (
            [sys.executable, "-m", "venv", VENV],
            [VENV_PYTHON, "-m", "pip", "install", "-q", "flip-evaluator", "numpy"],
            [VENV_PYTHON, "-c", "import flip_evaluator, numpy"]))
    if not ok:
        print(f"accuracy: could not install flip-evaluator (see {log})", flush=True)
        subprocess.run(["rm", "-rf", VENV])


class Flip:
    """A FLIP worker process (bench/flip_worker.py under the venv's Python),
    or None when the evaluator is not installed."""

    def __init__(self, python):
        self.proc = None
        if not python or not os.path.exists(python):
            return
        self.proc = subprocess.Popen([python, os.path.join(HERE, "flip_worker.py")], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True)
        if self.proc.stdout.readline().strip() != "ready":
            self.proc = None

    def __call__(self, ref, test, white, gamma):
        if self.proc is None:
            return ""
        self.proc.stdin.write(f"{ref}\t{test}\t{white}\t{gamma}\n")
        self.proc.stdin.flush()
        return self.proc.stdout.readline().strip()


class Mitsuba:
    """Mitsuba 3's path tracer in a worker process (bench/mitsuba_worker.py
    under bench/.venv-mitsuba's Python, set up by bench/mitsuba.sh --env), or
    None (proc) where it cannot be installed or started; why is in `why`."""

    def __init__(self):
        self.proc, self.variant, self.why = None, "", ""
        env = subprocess.run(["bash", os.path.join(HERE, "mitsuba.sh"), "--env"], capture_output=True, text=True)
        found = dict(line.split("=", 1) for line in env.stdout.splitlines() if "=" in line)
        if not found.get("python"):
            said = (env.stdout + env.stderr).strip().splitlines()
            self.why = said[-1] if said else "bench/mitsuba.sh --env failed"
            return
        environ = dict(os.environ)
        if found.get("llvm"):
            environ["DRJIT_LIBLLVM_PATH"] = found["llvm"]
        self.proc = subprocess.Popen([found["python"], os.path.join(HERE, "mitsuba_worker.py")], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True, env=environ)
        ready = self.proc.stdout.readline().split()
        if ready[:1] != ["ready"]:
            self.proc, self.why = None, "its worker did not start"
            return
        self.variant = ready[1]

    def __call__(self, scene, size, spp, seed, threads, out):
        """Seconds of the timed render (the image in out), or a string: why not."""
        self.proc.stdin.write(f"{scene}\t{size}\t{spp}\t{seed}\t{threads}\t{out}\n")
        self.proc.stdin.flush()
        answer = self.proc.stdout.readline().strip()
        return answer if not answer or answer.startswith("error") else float(answer)


def render(app, scene, out, w, h, spp, sampler, ls, strategy, seed, threads, noise=0.0, integrator="whitted"):
    cmd = [app, scene_path(scene), "--headless", "--stats", "--width", str(w), "--height", str(h), "--spp", str(spp),
           "--sampler", sampler, "--light-samples", str(ls), "--light-strategy", strategy, "--seed", str(seed),
           "--integrator", integrator, "--output", out]
    if noise:
        cmd += ["--noise", str(noise)]
    if threads:
        cmd += ["--threads", str(threads)]
    return sweep.run_stats(cmd)


def plan(scenes, quick, budget, integrators):
    """Runs as (scene, sampler, spp, light samples, strategy, noise, integrator)."""
    runs = []
    for scene in scenes:
        if "whitted" in integrators:
            for sampler in SAMPLERS:
                top = 8 if quick else MAX_SPP[sampler]
                for ls in ([1, 4] if quick else LIGHT_SAMPLES):
                    for strategy in (["solid-angle"] if quick else STRATEGIES):
                        spp = 1
                        while spp <= top and spp * ls <= budget:
                            runs.append((scene, sampler, spp, ls, strategy, 0.0, "whitted"))
                            spp *= 2
            # Adaptive sampling: Sobol' up to 1024 spp (64 in --quick), one run per threshold.
            for ls in ([1] if quick else [1, 4]):
                top = 64 if quick else min(1024, budget // ls)
                for noise in (NOISES[:2] if quick else NOISES):
                    runs.append((scene, "sobol", top, ls, "solid-angle", noise, "whitted"))
        if "path" in integrators:
            for sampler in (["sobol"] if quick else PATH_SAMPLERS):
                for ls in ([1] if quick else PATH_LIGHT_SAMPLES):
                    for strategy in (["solid-angle"] if quick else STRATEGIES):
                        spp = 1
                        while spp <= (8 if quick else PATH_MAX_SPP) and spp * ls <= budget:
                            runs.append((scene, sampler, spp, ls, strategy, 0.0, "path"))
                            spp *= 2
        if "mitsuba" in integrators:  # --quick: one run (each spp compiles a kernel)
            for spp in [8] if quick else [1 << k for k in range(PATH_MAX_SPP.bit_length())]:
                runs.append((scene, "independent", spp, 1, "mitsuba", 0.0, "mitsuba"))
    return runs


def cost(run):
    """Relative cost of a run: camera samples times (shading + light samples), measured on original-next;
    a path about 4 Whitted samples (measured on cornell)."""
    _, _, spp, ls, _, noise, integrator = run
    # Adaptive runs: at least 64 samples a pixel, most pixels stopping by 1 / noise (measured on cornell).
    return (min(spp, 64 + 1.0 / noise) if noise else spp) * (0.5 + ls) * (1 if integrator == "whitted" else 4)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--app", help="raytracer executable (default: build/raytracer, built when missing)")
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "accuracy"), help="output folder")
    p.add_argument("--scenes", default=",".join(SCENES), help="comma-separated scene names or files")
    p.add_argument("--size", type=int, default=128, help="image width and height (default 128)")
    p.add_argument("--ref-spp", type=int, default=4096, help="samples per pixel of each of the two reference renders")
    p.add_argument("--budget", type=int, default=4096, help="largest spp x light samples of a run (default 4096)")
    p.add_argument("--refs-only", action="store_true", help="make the references, then stop")
    p.add_argument("--threads", type=int, default=0, help="render threads (default: all)")
    p.add_argument("--flip-python", default=VENV_PYTHON,
                   help="a Python with flip-evaluator (default: bench/.venv-flip, made on the first run)")
    p.add_argument("--no-flip", action="store_true", help="no FLIP column (nothing installed)")
    p.add_argument("--integrators", default=",".join(INTEGRATORS),
                   help="comma-separated: whitted, path, mitsuba (default all three)")
    p.add_argument("--quick", action="store_true", help="seconds, for CI: cornell at 24 x 24, spp 1 to 8, a small reference; "
                   "written to bench/results/quick/accuracy unless --out is given")
    p.add_argument("--append", action="store_true",
                   help="add to a CSV that holds rows of another size, scene set, CPU or commit (refused without it)")
    slices.add_option(p)
    a = p.parse_args()

    if a.quick and a.out == p.get_default("out"):
        a.out = sweep.quick_folder("accuracy")
    app, build_dir = sweep.ensure_app(a.app)
    scenes = ["cornell"] if a.quick else [s for s in a.scenes.split(",") if s]
    size = 24 if a.quick else a.size
    ref_spp = 256 if a.quick else a.ref_spp
    os.makedirs(os.path.join(a.out, "refs"), exist_ok=True)
    cpu, stamp, rev = sweep.cpu_name(), time.strftime("%Y-%m-%d"), sweep.commit()
    integrators = [x for x in a.integrators.split(",") if x]
    for x in integrators:
        if x not in INTEGRATORS:
            sys.exit(f"accuracy: unknown integrator '{x}' (whitted, path, mitsuba)")
    mitsuba = None
    if "mitsuba" in integrators:
        mitsuba = Mitsuba()
        if mitsuba.proc is None:
            print(f"accuracy: Mitsuba 3 skipped ({mitsuba.why}); the sweep runs without it", flush=True)
            integrators.remove("mitsuba")
    # The sweep's plan, first: a run that would mix rows is refused before it makes references.
    csv_path = os.path.join(a.out, "accuracy.csv")
    done = set()
    if os.path.exists(csv_path):
        with open(csv_path) as f:
            reader = csv.DictReader(f)
            if reader.fieldnames != FIELDS:
                sys.exit(f"accuracy: {csv_path} has other columns than this sweep writes (an older sweep's, before "
                         "the integrator and rmse_truth columns?): move it away, or give another --out")
            for row in reader:
                done.add(tuple(row[k] for k in KEY))
    every = plan(scenes, a.quick, a.budget, integrators)
    keys = [(r[0], r[6], r[1], str(r[2]), str(r[3]), r[4], str(r[5]), "1", str(size), str(size)) for r in every]
    mine = slices.take(list(zip(every, keys)), keys, a.slice, csv_path, KEY)
    todo = [r for r, key in mine if key not in done]
    print(f"accuracy: {len(todo)} runs to do, into {csv_path}", flush=True)
    if todo:
        sweep.refuse_to_mix(csv_path, {"width": size, "height": size, "cpu": cpu, "commit": rev}, "accuracy", scenes=scenes,
                            append=a.append)
    if not a.no_flip and a.flip_python == VENV_PYTHON:
        install_flip()
    flip = Flip(None if a.no_flip else a.flip_python)
    if flip.proc is None and not a.no_flip:
        print(f"accuracy: FLIP not available (no flip-evaluator at {a.flip_python}); the sweep runs without it", flush=True)
    tmp = tempfile.mkdtemp(prefix="accuracy-")

    # References: Whitted's (16 light samples) and the path tracer's (1 light sample), each the mean of two seeds.
    refs_csv = os.path.join(a.out, "refs.csv")
    refs = {}
    if os.path.exists(refs_csv):
        with open(refs_csv) as f:
            for row in csv.DictReader(f):
                refs[(row["scene"], row.get("integrator") or "whitted", int(row["width"]), int(row["spp"]))] = row

    def ref_path(scene, integrator):
        return os.path.join(a.out, "refs", f"{scene}-{size}{'' if integrator == 'whitted' else '-path'}.pfm")

    kinds = ["whitted", "path"] if "whitted" in integrators else ["path"]  # the path tracer's always: every run's truth
    for scene in scenes:
        for integrator in kinds:
            path = ref_path(scene, integrator)
            ls = 16 if integrator == "whitted" else 1
            key = (scene, integrator, size, ref_spp)
            if key in refs and os.path.exists(path):
                continue
            print(f"accuracy: {integrator} reference for {scene}: 2 x {ref_spp} spp, {ls} light samples, {size} x {size}",
                  flush=True)
            t0 = time.monotonic()
            halves = []
            for seed in (1001, 1002):
                out = os.path.join(tmp, f"ref-{seed}.pfm")
                render(app, scene, out, size, size, ref_spp, "sobol", ls, "solid-angle", seed, a.threads, 0.0, integrator)
                halves.append(pfm.read(out)[2])
            seconds = time.monotonic() - t0
            mean, noise = mean_and_noise(*halves)
            pfm.write(path, size, size, mean)
            row = {"scene": scene, "integrator": integrator, "width": size, "height": size, "spp": ref_spp,
                   "light_samples": ls, "seconds": f"{seconds:.1f}", "noise": f"{noise:.6g}",
                   "mean": f"{sum(mean) / len(mean):.6g}", "cpu": cpu, "commit": rev, "date": stamp}
            refs[key] = row
            with open(refs_csv, "w", newline="") as f:  # rewritten whole: older files have no integrator column
                w = csv.DictWriter(f, fieldnames=REF_FIELDS)
                w.writeheader()
                for (sc, integ, _, _), r in refs.items():
                    w.writerow({**{k: r.get(k, "") for k in REF_FIELDS}, "integrator": integ})
            print(f"accuracy: {integrator} reference for {scene} took {seconds:.0f} s, its noise (RMS) {noise:.3g}", flush=True)

    if a.refs_only:
        shutil.rmtree(tmp, ignore_errors=True)
        return
    # The sweep.
    new = not os.path.exists(csv_path)
    f = open(csv_path, "a", newline="")
    writer = csv.DictWriter(f, fieldnames=FIELDS)
    if new:
        writer.writeheader()
    tone = {s: tone_map(s) for s in scenes}
    ref_pixels = {(s, x): pfm.read(ref_path(s, x))[2] for s in scenes for x in kinds}
    spent, spent_cost = 0.0, 0.0
    total_cost = sum(cost(r) for r in todo)
    for i, run in enumerate(todo):
        scene, sampler, spp, ls, strategy, noise, integrator = run
        out = os.path.join(tmp, "run.pfm")
        t0 = time.monotonic()
        if integrator == "mitsuba":
            secs = mitsuba(scene_path(scene), size, spp, 1, a.threads, out)
            if not isinstance(secs, float):
                print(f"[{i + 1}/{len(todo)}] {scene} mitsuba spp {spp}: not rendered ({secs or 'no answer'})", flush=True)
                continue
            raw = {"render_ms": f"{secs * 1000:.3f}", "threads": a.threads or os.cpu_count(), "isa": mitsuba.variant,
                   "ftz": ""}
        else:
            raw = render(app, scene, out, size, size, spp, sampler, ls, strategy, 1, a.threads, noise, integrator)
        pixels = pfm.read(out)[2]
        conv = "path" if integrator == "mitsuba" else integrator  # the reference of its own light transport
        ref = ref_pixels[(scene, conv)]
        ref_mean = sum(ref) / len(ref)
        row = {"scene": scene, "integrator": integrator, "sampler": sampler, "spp": spp, "light_samples": ls,
               "light_strategy": strategy,
               "noise": noise, "mean_spp": raw.get("mean_spp", spp),
               "seed": 1, "width": size, "height": size, "render_ms": raw["render_ms"],
               "rays": "" if integrator == "mitsuba" else int(raw["camera"]) + int(raw["shadow"]) + int(raw.get("bounce", 0)) +
               int(raw["reflection"]) + int(raw["refraction"]),
               "rmse": f"{rmse(pixels, ref):.6g}", "relmse": f"{relmse(pixels, ref):.6g}",
               "mean_rel": f"{(sum(pixels) / len(pixels) - ref_mean) / ref_mean:.6g}",
               "flip": flip(ref_path(scene, conv), out, *tone[scene]),
               "rmse_truth": f"{rmse(pixels, ref_pixels[(scene, 'path')]):.6g}",
               "ref_noise": refs[(scene, conv, size, ref_spp)]["noise"], "ref_spp": ref_spp,
               "truth_noise": refs[(scene, "path", size, ref_spp)]["noise"],
               "cpu": cpu, "threads": raw["threads"], "isa": raw.get("isa", ""), "ftz": raw.get("ftz", ""),
               "commit": rev, "date": stamp}
        writer.writerow(row)
        f.flush()
        os.fsync(f.fileno())
        spent += time.monotonic() - t0
        spent_cost += cost(run)
        left = spent / spent_cost * (total_cost - spent_cost)
        adaptive = f" noise {noise} (mean spp {float(row['mean_spp']):.1f})" if noise else ""
        print(f"[{i + 1}/{len(todo)}] {scene} {integrator} {sampler} spp {spp} light {ls} {strategy}{adaptive}: rmse {row['rmse']}"
              f"{', flip ' + row['flip'] if row['flip'] else ''}, {float(raw['render_ms']):.0f} ms; "
              f"about {sweep.fmt_time(left)} left", flush=True)
    f.close()
    shutil.rmtree(tmp, ignore_errors=True)
    print(f"accuracy: wrote {csv_path}; charts: python3 bench/accuracy_plot.py {csv_path}", flush=True)


if __name__ == "__main__":
    main()
