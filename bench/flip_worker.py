#!/usr/bin/env python3
"""The FLIP evaluator behind bench/accuracy.py, run under the Python that has
NVIDIA's flip-evaluator (bench/.venv-flip): reads lines "REF.pfm<TAB>TEST.pfm
<TAB>WHITE<TAB>GAMMA", tone-maps both linear images as the renderer's PNG
output does (clamp(L^(1 / gamma) / white) to 8 bits), and prints the mean
LDR-FLIP of the pair. Prints "ready" first; exits at the end of its input."""
import sys

import flip_evaluator
import numpy as np


def ldr(path, white, gamma):
    with open(path, "rb") as f:
        assert f.readline().strip() == b"PF"
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        a = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4", count=w * h * 3).reshape(h, w, 3)
    a = np.flipud(a)  # PFM rows run bottom to top
    v = np.clip(np.power(np.maximum(a, 0.0), 1.0 / gamma) / white, 0.0, 1.0)
    return (np.floor(v * 255.0 + 0.5) / 255.0).astype(np.float32)


print("ready", flush=True)
for line in sys.stdin:
    ref, test, white, gamma = line.rstrip("\n").split("\t")
    _, mean, _ = flip_evaluator.evaluate(ldr(ref, float(white), float(gamma)), ldr(test, float(white), float(gamma)), "LDR")
    print(f"{float(mean):.6g}", flush=True)
