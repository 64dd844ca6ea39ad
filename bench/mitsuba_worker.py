#!/usr/bin/env python3
"""Mitsuba 3's path tracer behind bench/accuracy.py, run under the Python of
bench/.venv-mitsuba (bench/mitsuba.sh --env says where it is and which LLVM
the JIT may use). Sets llvm_ad_rgb where that LLVM was found (16 or later,
in DRJIT_LIBLLVM_PATH), else scalar_rgb, and
prints "ready VARIANT". Then reads lines "SCENE.toml<TAB>SIZE<TAB>SPP<TAB>
SEED<TAB>THREADS<TAB>OUT.pfm": renders the scene as bench/mitsuba_compare.py
translates it (its path tracer, independent sampler, SIZE x SIZE, THREADS
0 = every CPU), once untimed (the JIT compiles its kernel for that sample
count) and once timed, writes the timed image to OUT.pfm and prints its
seconds; "error WHY" for a scene it cannot translate or load. Exits at the
end of its input."""
import gc
import os
import sys

import drjit as dr
import mitsuba as mi
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mitsuba_compare as mc  # noqa: E402

variant = mc.vectorised_variant(mi)
print(f"ready {variant}", flush=True)
scenes = {}
for line in sys.stdin:
    path, size, spp, seed, threads, out = line.rstrip("\n").split("\t")
    size, spp, seed, threads = int(size), int(spp), int(seed), int(threads)
    try:
        if (path, size) not in scenes:
            # One scene alive at a time: Dr.Jit dispatches a virtual call over
            # every live instance of its class, so shapes of a scene kept from
            # before slow the next one's renders (glass after original-next:
            # 1.56 s at 1 spp instead of 0.055 s).
            scenes.clear()
            gc.collect()
            doc, folder = mc.load(path)
            scenes[(path, size)] = mi.load_dict(mc.translate(doc, folder, mi, size, size, spp, seed))
    except Exception as e:  # a scene with no counterpart in Mitsuba, or one it refuses
        print(f"error {' '.join(str(e).split())}", flush=True)
        continue
    scene = scenes[(path, size)]
    dr.set_thread_count(threads or os.cpu_count() or 1)
    mc.theirs(mi, np, scene, spp, seed)  # untimed: the kernel's compile
    img, seconds = mc.theirs(mi, np, scene, spp, seed)
    mc.write_pfm(np, out, img)
    print(f"{seconds:.6f}", flush=True)
