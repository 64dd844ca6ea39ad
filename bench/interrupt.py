#!/usr/bin/env python3
"""Latency of a signal: how long the raytracer takes from SIGTERM to its exit.

Two moments: mid-render (the original scene at N = 700, one thread; the
render polls the cancel flag once per row of a tile) and mid-write (a
4096 x 4096 PFM of an empty scene, 200 MB; the writer polls per 1 MiB chunk).
Each is repeated and written to a CSV with the CPU's name; the exit status
must be 143 and no file may be left. Standard library only.
Usage: bench/interrupt.py [--app build/raytracer] [--repeats 5] [--out bench/results/interrupt]
"""
import argparse
import csv
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from sweep import cpu_name  # noqa: E402


def wait_until(pred, limit=60.0):
    end = time.time() + limit
    while time.time() < end:
        if pred():
            return True
        time.sleep(0.0005)
    return False


def one(app, moment):
    d = tempfile.mkdtemp(prefix="rt_interrupt_")
    err = open(os.path.join(d, "err.txt"), "w")
    if moment == "render":
        cmd = [app, "original", "--headless", "--threads", "1", "--spheres", "700", "-o", "x.png"]
        ready = lambda: "rendering" in open(os.path.join(d, "err.txt")).read()
    else:
        with open(os.path.join(d, "empty.toml"), "w") as f:
            f.write("[render]\nwidth = 4096\nheight = 4096\nspp = 1\n")
        cmd = [app, "empty.toml", "--headless", "-o", "x.pfm"]
        ready = lambda: any(n.endswith(".tmp") and os.path.getsize(os.path.join(d, n)) > 0 for n in os.listdir(d))
    proc = subprocess.Popen(cmd, cwd=d, stdout=subprocess.DEVNULL, stderr=err)
    if not wait_until(ready):
        proc.kill()
        sys.exit(f"interrupt: {moment}: the moment never came")
    t0 = time.perf_counter()
    proc.send_signal(signal.SIGTERM)
    status = proc.wait()
    latency = time.perf_counter() - t0
    left = [n for n in os.listdir(d) if n not in ("err.txt", "empty.toml")]
    return latency, status, left


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--app", default=os.path.join(os.path.dirname(HERE), "build", "raytracer"))
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--out", default=os.path.join(HERE, "results", "interrupt"))
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for moment in ("render", "write"):
        for rep in range(1, a.repeats + 1):
            latency, status, left = one(os.path.abspath(a.app), moment)
            rows.append({"moment": moment, "repeat": rep, "latency_ms": f"{latency * 1e3:.2f}", "status": status,
                         "left_behind": " ".join(left), "cpu": cpu_name()})
            print(f"{moment} {rep}: {latency * 1e3:.1f} ms, exit {status}, left: {left or 'nothing'}", flush=True)
    with open(os.path.join(a.out, "latency.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    for moment in ("render", "write"):
        ms = [float(r["latency_ms"]) for r in rows if r["moment"] == moment]
        print(f"{moment}: median {statistics.median(ms):.1f} ms, max {max(ms):.1f} ms over {len(ms)} runs ({cpu_name()})")
    bad = [r for r in rows if r["status"] != 143 or r["left_behind"]]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
