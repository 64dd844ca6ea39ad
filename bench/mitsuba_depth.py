#!/usr/bin/env python3
"""The path tracer's bounce bound beside Mitsuba 3's max_depth.

Renders, in Mitsuba 3 (scalar_rgb), the cases of the test
Path.TheBounceBoundKeepsWhatTheLastVertexSees at max_depth 1, 2 and 3, and
prints the centre pixel: a sphere (diffuse, albedo 0.8, or a mirror of
reflectance 0.8) under a constant sky of 1, and the mirror facing a
two-sided rectangle light of radiance 2. Ours at max_bounces 0 reads 0.8,
0.8 and 1.6 exactly (the test); Mitsuba gives the same at max_depth 2, so
max_depth = max_bounces + 2 (docs/rendering.md).

Needs Mitsuba 3 and NumPy in the Python that runs it (pip install mitsuba
numpy; a venv will do):  python3 bench/mitsuba_depth.py [--spp N]
"""
import argparse
import sys


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--spp", type=int, default=4096, help="samples per pixel (default 4096)")
    a = p.parse_args()
    try:
        import mitsuba as mi
        import numpy as np
    except ImportError as e:
        sys.exit(f"mitsuba_depth: {e.name} is missing: pip install mitsuba numpy (in a venv), then run this again")
    mi.set_variant("scalar_rgb")
    T = mi.ScalarTransform4f

    def centre(bsdf, light, depth):
        scene = {
            "type": "scene",
            "integrator": {"type": "path", "max_depth": depth},
            "sensor": {"type": "perspective", "fov": 5,
                       "to_world": T().look_at(origin=[0, 0, -5], target=[0, 0, 0], up=[0, 1, 0]),
                       "film": {"type": "hdrfilm", "width": 3, "height": 3, "rfilter": {"type": "box"}},
                       "sampler": {"type": "independent", "sample_count": a.spp}},
            "sphere": {"type": "sphere", "center": [0, 0, 0], "radius": 1, "bsdf": bsdf},
        }
        if light:
            black = {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0}}
            scene["light"] = {"type": "rectangle", "to_world": T().translate([0, 0, -10]).scale(20),
                              "emitter": {"type": "area", "radiance": {"type": "rgb", "value": 2}},
                              "bsdf": {"type": "twosided", "bsdf": black}}
        else:
            scene["sky"] = {"type": "constant", "radiance": {"type": "rgb", "value": 1}}
        return float(np.array(mi.render(mi.load_dict(scene)))[1, 1].mean())

    diffuse = {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0.8}}
    mirror = {"type": "conductor", "material": "none", "specular_reflectance": {"type": "rgb", "value": 0.8}}
    print(f"Mitsuba {mi.__version__} scalar_rgb, {a.spp} spp, the centre pixel; ours at max_bounces 0: 0.8, 0.8, 1.6")
    for what, bsdf, light in (("diffuse sphere, sky 1", diffuse, False), ("mirror, sky 1", mirror, False),
                              ("mirror facing a light of 2", mirror, True)):
        print(f"{what:28s}" + "".join(f"  max_depth {d}: {centre(bsdf, light, d):.4f}" for d in (1, 2, 3)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
