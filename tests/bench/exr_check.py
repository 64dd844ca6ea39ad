"""bench/pfm.py reads the renderer's OpenEXR files: a render written as .pfm,
as float .exr and as half .exr reads back as the same floats (the half's
within its rounding). Usage: exr_check.py RAYTRACER SOURCE_DIR; exit 77
(skipped) when the build has no OpenEXR."""
import os
import subprocess
import sys
import tempfile

app, root = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(root, "bench"))
import pfm  # noqa: E402

with tempfile.TemporaryDirectory() as d:
    outs = {}
    for name, extra in (("a.pfm", []), ("a.exr", []), ("h.exr", ["--exr-type", "half"]), ("big.exr", [])):
        size = ["--width", "40", "--height", "37"] if name == "big.exr" else ["--width", "9", "--height", "7"]
        out = os.path.join(d, name)
        r = subprocess.run([app, "first", "--spp", "2", "--headless", "--output", out, *size, *extra],
                           capture_output=True, text=True, cwd=root)
        if r.returncode != 0 and "no OpenEXR" in r.stderr:
            print("exr_check: skipped:", r.stderr.strip())
            sys.exit(77)
        assert r.returncode == 0, r.stderr
        outs[name] = pfm.read(out)
    w, h, ref = outs["a.pfm"]
    assert outs["a.exr"] == (w, h, ref), "float EXR differs from the PFM"
    hw, hh, half = outs["h.exr"]
    assert (hw, hh) == (w, h)
    worst = max(abs(a - b) / max(abs(b), 1e-4) for a, b in zip(half, ref))
    assert worst < 1e-3, f"half EXR off by {worst:.3g} relative"
    bw, bh, big = outs["big.exr"]  # 37 rows: three ZIP blocks of 16, the last short
    assert (bw, bh) == (40, 37) and len(big) == 40 * 37 * 3 and all(v >= 0 for v in big)
    print(f"exr_check: float EXR equals the PFM ({w} x {h}); half within {worst:.2g}; 40 x 37 read")
