#!/usr/bin/env python3
"""Our path tracer beside Mitsuba 3 on the same scenes (bench/mitsuba.sh runs this).

Each scene file of ours is translated into Mitsuba 3's scene dictionary
(translate(); what maps to what is in its docstring and docs/mitsuba.md),
rendered by both at the same size and samples per pixel with two seeds each,
and compared:
- the image means (per pixel, the mean of its channels) and their difference,
  each with its standard error from the two seeds' per-pixel differences;
- the RMSE of the difference image (ours' mean of two seeds minus Mitsuba's)
  beside the RMSE the two noises predict: equal when both converge to the
  same image;
- a block test: the image cut into 8 x 8 blocks, per block the sum of the
  difference over its pixels divided by its standard error (z), and the
  mean of z^2 (chi-square per degree of freedom: near 1 when the images
  agree, 1 +- 0.18 is one standard deviation at 64 blocks), and the worst
  block with the chance that the worst of 64 is that far out by noise alone.
Both sides use independent random samples (ours --sampler random), so
pixels are independent and the errors above hold. Ours runs with
--integrator path whatever the file says: Whitted's model has no counterpart
in Mitsuba (its light transport stops at diffuse surfaces; the path tracer's
does not), so Whitted is compared with the path tracer by the accuracy sweep,
not here. A scene with a feature that has no counterpart is reported as such
and not compared.

--efficiency: time and error of ours (Sobol', 1 light sample) and of
Mitsuba's path tracer (llvm_ad_rgb where an LLVM is found, else scalar_rgb)
at 16 to 1024 spp on 1 and 2 threads, against a path-traced reference made
as the accuracy sweep makes its own, efficiency 1 / (relative RMSE^2 x
time) (bench/mitsuba_efficiency.py); writes efficiency.csv and
efficiency.md.

Needs Mitsuba 3 and NumPy (bench/mitsuba.sh installs them into
bench/.venv-mitsuba) and build/raytracer.
"""
import argparse
import csv
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import pfm  # noqa: E402
import sweep  # noqa: E402  (cpu_name, commit, parse_raw)

SHIPPED = ["first", "default", "cornell", "glass", "original", "original-next", "bunny", "herd"]
EFFICIENCY_SCENES = ["cornell", "default", "glass"]

# Scenes with answers known in closed form, or that isolate one feature.
ANALYTIC = {
    # A diffuse floor under a rectangular light, direct light only (max_bounces
    # 0 here, max_depth 2 there): the translation test (--quick).
    "direct-rect": """
[render]
max_bounces = 0
[camera]
position = [0, 1.2, -4]
look_at = [0, 0, 0]
fov = 50
[materials]
floor = { type = "diffuse", albedo = [0.5, 0.6, 0.7] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
[[light]]
type = "rect"
corner = [-1, 2, -1]
edge1 = [2, 0, 0]
edge2 = [0, 0, 2]
radiance = 3
""",
    # A diffuse sphere under a sky of 1: 0.8 on the sphere, 1 around it (a
    # convex object sees only the sky), at any depth.
    "furnace": """
[render]
background = [1, 1, 1]
[camera]
position = [0, 0, -4]
fov = 40
[materials]
grey = { type = "diffuse", albedo = [0.8, 0.8, 0.8] }
[[sphere]]
center = [0, 0, 0]
radius = 1
material = "grey"
""",
    # A floor under a sphere light: a point right below it at distance d gets
    # E = pi L (r / d)^2; interreflection with a back wall.
    "sphere-light": """
[camera]
position = [0, 2, -5]
look_at = [0, 0.5, 0]
fov = 45
[materials]
floor = { type = "diffuse", albedo = [0.7, 0.7, 0.7] }
wall = { type = "diffuse", albedo = [0.2, 0.6, 0.3] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
[[plane]]
point = [0, 0, 3]
normal = [0, 0, -1]
material = "wall"
[[light]]
type = "sphere"
center = [0.5, 2, 0]
radius = 0.3
radiance = 20
color = [1, 0.9, 0.8]
""",
    # A glass sphere focusing a small sphere light onto the floor: a caustic,
    # which only the path tracer carries.
    "caustic": """
[camera]
position = [0, 3, -5]
look_at = [0, 0.3, 0]
fov = 40
[materials]
floor = { type = "diffuse", albedo = [0.8, 0.8, 0.8] }
glass = { type = "dielectric", ior = 1.5 }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
[[sphere]]
center = [0, 1, 0]
radius = 0.8
material = "glass"
[[light]]
type = "sphere"
center = [0, 4, 0]
radius = 0.2
radiance = 100
""",
    # A coloured mirror sphere between a two-sided rectangular light and a
    # point light, on a floor.
    "mirror-lights": """
[camera]
position = [0, 1.5, -5]
look_at = [0, 0.8, 0]
fov = 45
[materials]
floor = { type = "diffuse", albedo = [0.6, 0.6, 0.6] }
gold = { type = "reflective", tint = [0.9, 0.7, 0.3] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
[[sphere]]
center = [0, 1, 0]
radius = 1
material = "gold"
[[light]]
type = "rect"
corner = [-1.5, 0.5, 2]
edge1 = [3, 0, 0]
edge2 = [0, 2.5, 0]
radiance = 2
two_sided = true
[[light]]
position = [2, 4, -2]
intensity = 40
color = [0.6, 0.8, 1]
""",
    # Absorbing glass under a sky, a hollow sphere inside it: Beer-Lambert in
    # a medium (Mitsuba's volpath with a purely absorbing medium), nested
    # indices.
    "tinted": """
[render]
background = [0.8, 0.9, 1.0]
[camera]
position = [0, 1.5, -5]
look_at = [0, 1, 0]
fov = 40
[materials]
floor = { type = "diffuse", albedo = [0.5, 0.5, 0.5] }
tinted = { type = "dielectric", ior = 1.45, absorption = [0.1, 0.5, 1.2] }
air = { type = "dielectric", ior = 1.0 }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
[[sphere]]
center = [0, 1, 0]
radius = 1
material = "tinted"
[[sphere]]
center = [0, 1, 0]
radius = 0.5
material = "air"
""",
    # White rough metal spheres, GGX alpha = 0.04, 0.25 and 0.81 (roughness
    # 0.2, 0.5, 0.9), under a sky, a rectangular light and a point light, on
    # a diffuse floor: the microfacet model, its light samples and its MIS.
    "rough-metal": """
[render]
background = [0.3, 0.35, 0.4]
[camera]
position = [0, 1.6, -6]
look_at = [0, 0.7, 0]
fov = 40
[materials]
floor = { type = "diffuse", albedo = [0.5, 0.5, 0.5] }
r2 = { type = "reflective", roughness = 0.2 }
r5 = { type = "reflective", roughness = 0.5 }
r9 = { type = "reflective", roughness = 0.9 }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
[[sphere]]
center = [-1.6, 0.7, 0]
radius = 0.7
material = "r2"
[[sphere]]
center = [0, 0.7, 0]
radius = 0.7
material = "r5"
[[sphere]]
center = [1.6, 0.7, 0]
radius = 0.7
material = "r9"
[[light]]
type = "rect"
corner = [-1, 3, -2]
edge1 = [2, 0, 0]
edge2 = [0, 0, 1.5]
radiance = 4
[[light]]
position = [3, 3, -3]
intensity = 30
""",
    # A thin lens focused on the middle of three spheres at 3, 5 and 9 units
    # from the eye: the plane in focus and the circles of confusion.
    "lens": """
[render]
background = [0.6, 0.7, 0.8]
[camera]
position = [0, 1, -5]
look_at = [0, 1, 0]
fov = 40
aperture = 0.15
[materials]
floor = { type = "diffuse", albedo = [0.5, 0.5, 0.5] }
red = { type = "diffuse", albedo = [0.8, 0.2, 0.2] }
green = { type = "diffuse", albedo = [0.2, 0.8, 0.2] }
blue = { type = "diffuse", albedo = [0.2, 0.2, 0.8] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
[[sphere]]
center = [-0.9, 0.5, -2]
radius = 0.5
material = "red"
[[sphere]]
center = [0, 0.6, 0]
radius = 0.6
material = "green"
[[sphere]]
center = [1.6, 1, 4]
radius = 1
material = "blue"
[[light]]
position = [2, 5, -3]
intensity = 60
""",
    # Diffuse spheres on a floor under an environment map (sky_map): the
    # map's orientation, its importance sampling and MIS. The camera looks
    # down: the map itself is not in view, for Mitsuba blends its texels
    # bilinearly where ours are constant (environment(), docs/mitsuba.md).
    "env-diffuse": """
[camera]
position = [0, 4, -4]
look_at = [0, 0.4, 0.3]
fov = 45
[environment]
file = "env-sky.pfm"
rotate = 30
[materials]
floor = { type = "diffuse", albedo = [0.5, 0.5, 0.5] }
red = { type = "diffuse", albedo = [0.8, 0.3, 0.2] }
white = { type = "diffuse", albedo = [0.8, 0.8, 0.8] }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
[[sphere]]
center = [-1, 0.7, 0]
radius = 0.7
material = "red"
[[sphere]]
center = [1, 0.7, 0.5]
radius = 0.7
material = "white"
""",
    # White rough metal (roughness 0.3, 0.7) and rough glass (0.3) under the
    # same map: the issue's comparison of rough materials under one light.
    "env-rough": """
[camera]
position = [0, 4, -4]
look_at = [0, 0.4, 0.3]
fov = 45
[environment]
file = "env-sky.pfm"
rotate = 30
[materials]
floor = { type = "diffuse", albedo = [0.5, 0.5, 0.5] }
m3 = { type = "reflective", roughness = 0.3 }
m7 = { type = "reflective", roughness = 0.7 }
g3 = { type = "dielectric", ior = 1.5, roughness = 0.3 }
[[plane]]
point = [0, 0, 0]
normal = [0, 1, 0]
material = "floor"
[[sphere]]
center = [-1.5, 0.6, 0]
radius = 0.6
material = "m3"
[[sphere]]
center = [0, 0.6, 0]
radius = 0.6
material = "m7"
[[sphere]]
center = [1.5, 0.6, 0]
radius = 0.6
material = "g3"
""",
}


def flat_glass(text):
    """bunny.toml with its glass Spot flat-shaded (smooth = false): smooth
    glass is where the two renderers' conventions differ (docs/mitsuba.md)."""
    i = text.index('file = "models/spot.obj"')
    j = text.index("smooth = true", i)
    return text[:j] + "smooth = false" + text[j + len("smooth = true"):]


# Shipped scenes with one thing changed: name -> (scene, change of its text).
DERIVED = {"bunny-flat-glass": ("bunny", flat_glass)}


class NoCounterpart(Exception):
    """A feature of the scene that Mitsuba 3 has no counterpart for here."""


# --- the scene file, as the loader reads it --------------------------------------------------------------------------

class MT19937:
    """std::mt19937, whose sequence the C++ standard fixes (its 10000th
    output from the default seed is 4123659995)."""

    def __init__(self, seed):
        self.mt = [0] * 624
        self.mt[0] = seed & 0xFFFFFFFF
        for i in range(1, 624):
            self.mt[i] = (1812433253 * (self.mt[i - 1] ^ (self.mt[i - 1] >> 30)) + i) & 0xFFFFFFFF
        self.i = 624

    def __call__(self):
        if self.i >= 624:
            mt = self.mt
            for k in range(624):
                y = (mt[k] & 0x80000000) | (mt[(k + 1) % 624] & 0x7FFFFFFF)
                mt[k] = mt[(k + 397) % 624] ^ (y >> 1) ^ (0x9908B0DF if y & 1 else 0)
            self.i = 0
        y = self.mt[self.i]
        self.i += 1
        y ^= y >> 11
        y ^= (y << 7) & 0x9D2C5680
        y ^= (y << 15) & 0xEFC60000
        return y ^ (y >> 18)


def f32(x):
    return struct.unpack("f", struct.pack("f", x))[0]


def random_spheres(g):
    """The centres Scene::expand_generators makes: u = (rng() >> 8) 2^-24,
    drawn z, then y, then x, centre = lo + u (hi - lo), each step rounded
    to float as there."""
    rng = MT19937(int(g.get("seed", 0)))
    lo = [f32(v) for v in g["min"]]
    hi = [f32(v) for v in g["max"]]
    span = [f32(h - l) for h, l in zip(hi, lo)]
    out = []
    for _ in range(int(g.get("count", 0))):
        u = [f32((rng() >> 8) * 2.0 ** -24) for _ in range(3)][::-1]  # drawn z, y, x
        out.append([f32(lo[k] + f32(u[k] * span[k])) for k in range(3)])
    return out


def normalize(v):
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def frame(n):
    """Two unit vectors perpendicular to the unit n and to each other, with u x v = n."""
    a = [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0]
    u = normalize(cross(a, n))
    return u, cross(n, u)


def matrix(cols, origin):
    """A 4 x 4 affine matrix (rows) whose first three columns are cols and whose translation is origin."""
    return [[cols[0][r], cols[1][r], cols[2][r], origin[r]] for r in range(3)] + [[0.0, 0.0, 0.0, 1.0]]


def fov_from_focal_distance(f, height):
    return math.degrees(2.0 * math.atan(height / 2.0 / f))


def load(path):
    with open(path, "rb") as f:
        return tomllib.load(f), os.path.dirname(os.path.abspath(path))


def environment(env, folder):
    """[environment] as Mitsuba's envmap. Ours reads the nearest texel and
    maps u = atan2(z, x) / 2 pi; Mitsuba interpolates bilinearly and maps u =
    atan2(x, -z) / 2 pi. So the map goes over 4 x 4 times as many texels (each
    of ours repeated: bilinear blending then reaches only a quarter-texel band
    at each edge of ours), and to_world turns it by rotate - 90 degrees about
    +y. Only a .pfm map is translated (the script reads it)."""
    from mitsuba import ScalarTransform4f as T
    path = os.path.join(folder, env["file"])
    if not path.lower().endswith(".pfm"):
        raise NoCounterpart("[environment] from a file other than .pfm")
    w, h, values = pfm.read(path)
    k = 16
    big = []
    for y in range(h):  # pfm rows bottom to top, kept so
        row = []
        for x in range(w):
            row += list(values[3 * (y * w + x):3 * (y * w + x) + 3]) * k
        big += row * k
    out = os.path.join(folder, "mitsuba-" + os.path.basename(path))
    pfm.write(out, w * k, h * k, big)
    return {"type": "envmap", "filename": out, "scale": float(env.get("strength", 1.0)),
            "to_world": T().rotate([0, 1, 0], float(env.get("rotate", 0.0)) - 90.0)}


def sky_map(path, w=64, h=32):
    """The environment of the env-* scenes, written as a PFM: a smooth sky
    brighter toward +x and the zenith, a dim ground, and a warm patch of
    2 x 2 texels up toward -z: asymmetric, so a wrong orientation shows."""
    values = []
    for y in reversed(range(h)):  # PFM rows bottom to top
        theta = math.pi * (y + 0.5) / h
        for x in range(w):
            phi = 2 * math.pi * (x + 0.5) / w
            d = (math.sin(theta) * math.cos(phi), math.cos(theta), math.sin(theta) * math.sin(phi))
            if d[1] < 0:
                c = (0.15, 0.13, 0.1)
            else:
                c = (0.4 + 0.3 * d[0] + 0.3 * d[1], 0.5 + 0.2 * d[0] + 0.3 * d[1], 0.8 + 0.2 * d[1])
            if 8 <= y < 10 and 44 <= x < 46:
                c = (30.0, 24.0, 15.0)
            values += c
    pfm.write(path, w, h, values)


def translate(doc, folder, mi, width, height, spp, seed):
    """Mitsuba 3's scene dictionary for our scene document doc (tomllib's),
    at width x height, spp and the sampler's seed (which mi.render's seed=
    does not replace: both pick the samples). Raises NoCounterpart for what
    has none.

    What maps to what:
    - the camera: perspective with fov_axis "y" (ours is vertical), or
      focal_distance turned into that fov with the file's height; look_at with
      the same up, a thin lens (aperture, focus_distance) as thinlens, whose
      plane in focus is ours; orthographic with its view height; a box filter of one
      pixel (each sample counts in its own pixel, as ours);
    - a plane: two-sided rectangles out to 10^5 times the scene's extent (an
      infinite one has no counterpart; the sky hidden by the rim is far below
      a pixel), in rings, for Mitsuba's rectangle is exact only to about 1e-7
      of its size (see the code); a sphere; random spheres expanded exactly
      as our loader does;
    - a mesh: Mitsuba's OBJ loader with M = T Rz Ry Rx S, face normals unless
      smooth, flip_normals as ours; a file used again becomes instances of one
      shape group;
    - diffuse: diffuse, two-sided (ours shades both sides); reflective: a
      conductor with material "none" and specular_reflectance = tint,
      two-sided; with roughness r a roughconductor, GGX of alpha = r^2
      sampled by visible normals, when the tint is white (ours is Schlick's
      Fresnel from f0 = tint, Mitsuba's "none" a constant: they agree for
      white only); dielectric: both indices explicit, the outside one from the
      dielectric sphere that contains it (glass inside glass; overlaps other
      than nesting have no counterpart), absorption as a purely absorbing
      homogeneous medium inside (then volpath instead of path);
    - a point light: radiant intensity = intensity x color; a rect light: a
      rectangle over corner + s edge1 + t edge2 with an area emitter and a
      black BSDF (ours reflect nothing), two-sided as two one-sided ones
      back to back 10^-5 of the rectangle apart; a sphere light: a sphere with
      an area emitter and a black BSDF;
    - the background: a constant emitter;
    - max_bounces B: max_depth B + 2 (docs/rendering.md); Russian roulette
      stays each renderer's own (both are unbiased).
    """
    T = mi.ScalarTransform4f
    r = doc.get("render", {})
    cam = doc.get("camera", {})
    mats = doc.get("materials", {})
    if float(r.get("clamp", 0)) != 0:
        raise NoCounterpart("[render] clamp: a biased path tracer")
    scene = {"type": "scene"}

    def rgb(v):
        return {"type": "rgb", "value": [float(x) for x in v]}

    black = {"type": "diffuse", "reflectance": rgb([0, 0, 0])}

    # Extent of the scene, for the planes' size and the clip planes.
    pts = [cam.get("position", [0, 0, -5]), cam.get("look_at", [0, 0, 0])]
    pts += [s["center"] for s in doc.get("sphere", []) if s["radius"] < 1e4]
    pts += [p["point"] for p in doc.get("plane", [])]
    pts += [l.get("position", l.get("center", l.get("corner", [0, 0, 0]))) for l in doc.get("light", [])]
    extent = max(1.0, max(math.dist(a, b) for a in pts for b in pts))

    if "environment" in doc:
        scene["environment"] = environment(doc["environment"], folder)
    # Camera.
    kind = cam.get("type", "perspective")
    eye, target, up = cam.get("position", [0, 0, -5]), cam.get("look_at", [0, 0, 0]), cam.get("up", [0, 1, 0])
    to_world = T().look_at(origin=eye, target=target, up=up)
    film = {"type": "hdrfilm", "width": width, "height": height, "rfilter": {"type": "box"}, "pixel_format": "rgb"}
    sampler = {"type": "independent", "sample_count": spp, "seed": seed}
    if kind == "perspective":
        if "focal_distance" in cam:
            fov = fov_from_focal_distance(float(cam["focal_distance"]), int(r.get("height", 480)))
        else:
            fov = float(cam.get("fov", 60))
        scene["sensor"] = {"type": "perspective", "fov": fov, "fov_axis": "y", "to_world": to_world,
                           "near_clip": 1e-4 * extent, "far_clip": 1e6 * extent, "film": film, "sampler": sampler}
        if float(cam.get("aperture", 0)) > 0:
            # Both focus on the plane at focus_distance along the view axis.
            scene["sensor"].update(type="thinlens", aperture_radius=float(cam["aperture"]),
                                   focus_distance=float(cam.get("focus_distance", math.dist(eye, target))))
    else:
        vh = float(cam.get("view_height", 0))
        if vh == 0:
            fov = math.radians(float(cam.get("fov", 60)))
            vh = 2 * math.dist(eye, target) * math.tan(fov / 2)
        # Mitsuba's orthographic sensor spans [-1, 1] across the film's width.
        s = vh * width / height / 2
        scene["sensor"] = {"type": "orthographic", "to_world": to_world @ T().scale([s, s, 1]),
                           "near_clip": 1e-4 * extent, "far_clip": 1e6 * extent, "film": film, "sampler": sampler}

    # Materials.
    def glass_bsdf(m, ext):
        """Smooth glass as dielectric; rough (roughness r) as roughdielectric,
        GGX of alpha = r^2 by visible normals (Mitsuba's masking-shadowing is
        the separable one, ours height-correlated: docs/mitsuba.md)."""
        r = float(m.get("roughness", 0))
        if r == 0:
            return {"type": "dielectric", "int_ior": float(m["ior"]), "ext_ior": ext}
        return {"type": "roughdielectric", "int_ior": float(m["ior"]), "ext_ior": ext, "distribution": "ggx",
                "alpha": r * r, "sample_visible": True}

    def surface(name):
        if name not in mats:
            raise NoCounterpart(f"material {name!r} is not in [materials]")
        m = mats[name]
        t = m.get("type")
        if isinstance(m.get("albedo"), dict) or isinstance(m.get("tint"), dict):
            raise NoCounterpart(f"material {name!r}: a texture (not translated yet)")
        if t == "diffuse":
            return {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": rgb(m.get("albedo", [0.8] * 3))}}
        if t == "reflective":
            tint = m.get("tint", [1.0] * 3)
            roughness = float(m.get("roughness", 0))
            if roughness == 0:
                return {"type": "twosided", "bsdf": {"type": "conductor", "material": "none",
                                                     "specular_reflectance": rgb(tint)}}
            # Ours: Schlick's Fresnel with f0 = tint; Mitsuba's "none": F = 1
            # times specular_reflectance. The two agree for a white tint only.
            if any(float(x) != 1.0 for x in tint):
                raise NoCounterpart(f"material {name!r}: a tinted rough conductor (Schlick's Fresnel)")
            return {"type": "twosided", "bsdf": {"type": "roughconductor", "material": "none",
                                                 "distribution": "ggx", "alpha": roughness * roughness,
                                                 "sample_visible": True}}
        raise NoCounterpart(f"material {name!r}: type {t!r}")

    def medium(name):
        """A reference to the purely absorbing medium of material name (one
        object, declared once, that its surfaces and those inside it share)."""
        a = mats[name].get("absorption", [0, 0, 0])
        if not any(a):
            return None
        key = f"medium_{name}"
        top = max(float(x) for x in a)  # sigma_t is read as a reflectance in [0, 1]; scale carries the rest
        scene.setdefault(key, {"type": "homogeneous", "sigma_t": rgb([float(x) / top for x in a]), "scale": top,
                               "albedo": rgb([0, 0, 0])})
        return {"type": "ref", "id": key}

    n_shape = [0]

    def add(shape):
        n_shape[0] += 1
        scene[f"shape{n_shape[0]:06d}"] = shape

    # Spheres, with nested dielectrics resolved by containment.
    spheres_in = [dict(s) for s in doc.get("sphere", [])]
    for g in doc.get("random_spheres", []):
        for c in random_spheres(g):
            spheres_in.append({"center": c, "radius": f32(g["radius"]), "material": g["material"]})
    glass = [s for s in spheres_in if mats.get(s["material"], {}).get("type") == "dielectric"]

    def contains(o, i):
        return math.dist(o["center"], i["center"]) + i["radius"] < o["radius"]

    def overlaps(a, b):
        return math.dist(a["center"], b["center"]) < a["radius"] + b["radius"]

    uses_medium = False
    for s in spheres_in:
        shape = {"type": "sphere", "center": [float(x) for x in s["center"]], "radius": float(s["radius"])}
        name = s["material"]
        m = mats.get(name, {})
        if m.get("type") == "dielectric":
            outer = [o for o in glass if o is not s and contains(o, s)]
            for o in glass:
                if o is not s and overlaps(o, s) and not contains(o, s) and not contains(s, o):
                    raise NoCounterpart(f"dielectric spheres that overlap without nesting (at {s['center']})")
            around = min(outer, key=lambda o: o["radius"]) if outer else None
            pri = int(m.get("priority", 0))
            if around is not None and int(mats[around["material"]].get("priority", 0)) > pri:
                continue  # the medium around it owns the overlap: no interface
            ext = float(mats[around["material"]]["ior"]) if around is not None else 1.0
            shape["bsdf"] = glass_bsdf(m, ext)
            inside = medium(name)
            if inside:
                shape["interior"] = inside
                uses_medium = True
            if around is not None and medium(around["material"]):
                shape["exterior"] = medium(around["material"])
                uses_medium = True
        else:
            shape["bsdf"] = surface(name)
        add(shape)

    # Planes: a square of 10 extents across, then rings of four rectangles,
    # each ring 10 times wider, out to 10^5 extents. One rectangle of that
    # size would do, were Mitsuba's rectangle exact: it is not, its points
    # come back through the rectangle's [0, 1] parameters in float, about
    # 1e-7 of its size off (at 10^4 extents, 0.08 % of a point light's
    # irradiance on first.toml's floor; docs/mitsuba.md). A ring's points are
    # at least a tenth of its size away from the centre, so each is off by
    # about 1e-6 of its distance.
    for p in doc.get("plane", []):
        n = normalize(p["normal"])
        u, v = frame(n)
        if mats.get(p["material"], {}).get("type") == "dielectric":
            raise NoCounterpart("a dielectric plane (a half-space of glass)")
        o = [float(x) for x in p["point"]]
        tiles = [(0.0, 0.0, 10 * extent, 10 * extent)]  # centre x, y and half sizes, in (u, v)
        for k in range(1, 5):
            inner, outer = 10.0 ** k * extent, 10.0 ** (k + 1) * extent
            mid, half = (inner + outer) / 2, (outer - inner) / 2
            tiles += [(0.0, mid, outer, half), (0.0, -mid, outer, half), (mid, 0.0, half, inner), (-mid, 0.0, half, inner)]
        for cx, cy, hx, hy in tiles:
            centre = [o[i] + cx * u[i] + cy * v[i] for i in range(3)]
            add({"type": "rectangle", "to_world": T(matrix([[hx * x for x in u], [hy * x for x in v], n], centre)),
                 "bsdf": surface(p["material"])})

    # Meshes; repeated files become instances of a shape group.
    groups = {}
    for m in doc.get("mesh", []):
        if m.get("materials") == "mtl":
            raise NoCounterpart("a mesh's own .mtl materials (not translated yet)")
        if mats.get(m["material"], {}).get("type") == "dielectric" and medium(m["material"]):
            raise NoCounterpart("an absorbing mesh")
        sc = m.get("scale", 1)
        sc = [float(sc)] * 3 if not isinstance(sc, list) else [float(x) for x in sc]
        if sc[0] * sc[1] * sc[2] < 0:
            raise NoCounterpart("a mirroring mesh placement (Mitsuba's face normals turn with it; ours do not)")
        rx, ry, rz = [float(x) for x in m.get("rotate", [0, 0, 0])]
        M = (T().translate([float(x) for x in m.get("translate", [0, 0, 0])]) @ T().rotate([0, 0, 1], rz)
             @ T().rotate([0, 1, 0], ry) @ T().rotate([1, 0, 0], rx) @ T().scale(sc))
        key = (os.path.normpath(os.path.join(folder, m["file"])), m["material"], bool(m.get("smooth", False)),
               bool(m.get("flip_normals", False)))
        groups.setdefault(key, []).append(M)
    for gi, ((path, name, smooth, flip), placements) in enumerate(groups.items()):
        mat = mats.get(name, {})
        bsdf = glass_bsdf(mat, 1.0) if mat.get("type") == "dielectric" else surface(name)
        obj = {"type": "obj", "filename": path, "face_normals": not smooth, "flip_normals": flip, "bsdf": bsdf}
        if len(placements) == 1:
            add(dict(obj, to_world=placements[0]))
        else:
            scene[f"group{gi}"] = {"type": "shapegroup", "mesh": obj}
            for M in placements:
                add({"type": "instance", "shapegroup": {"type": "ref", "id": f"group{gi}"}, "to_world": M})

    # Lights.
    for l in doc.get("light", []):
        t = l.get("type", "point")
        if isinstance(l.get("color"), dict):
            raise NoCounterpart("a light's colour from a texture (not translated yet)")
        color = [float(x) for x in l.get("color", [1, 1, 1])]
        if t == "point":
            i = float(l.get("intensity", 100))
            scene[f"light{n_shape[0]}"] = {"type": "point", "position": [float(x) for x in l["position"]],
                                           "intensity": rgb([i * c for c in color])}
            n_shape[0] += 1
            continue
        emit = {"type": "area", "radiance": rgb([float(l.get("radiance", 1)) * c for c in color])}
        if t == "sphere":
            add({"type": "sphere", "center": [float(x) for x in l["center"]], "radius": float(l["radius"]),
                 "bsdf": black, "emitter": emit})
        elif t == "rect":
            c, e1, e2 = ([float(x) for x in l[k]] for k in ("corner", "edge1", "edge2"))
            n = normalize(cross(e1, e2))
            mid = [c[k] + (e1[k] + e2[k]) / 2 for k in range(3)]
            half1, half2 = [x / 2 for x in e1], [x / 2 for x in e2]
            if not l.get("two_sided", False):
                add({"type": "rectangle", "to_world": T(matrix([half1, half2, n], mid)), "bsdf": black, "emitter": emit})
            else:
                gap = 1e-5 * math.sqrt(sum(x * x for x in e1) + sum(x * x for x in e2))
                front = [mid[k] + gap * n[k] for k in range(3)]
                back = [mid[k] - gap * n[k] for k in range(3)]
                add({"type": "rectangle", "to_world": T(matrix([half1, half2, n], front)), "bsdf": black,
                     "emitter": emit})
                add({"type": "rectangle", "to_world": T(matrix([half2, half1, [-x for x in n]], back)),
                     "bsdf": black, "emitter": dict(emit)})
        else:
            raise NoCounterpart(f"light type {t!r}")

    bg = [float(x) for x in r.get("background", [0, 0, 0])]
    if any(bg):
        scene["sky"] = {"type": "constant", "radiance": rgb(bg)}
    scene["integrator"] = {"type": "volpath" if uses_medium else "path",
                           "max_depth": int(r.get("max_bounces", 64)) + 2}
    return scene


# --- rendering --------------------------------------------------------------------------------------------------------

def read_pfm(np, path):
    """bench/pfm.py's image as an h x w x 3 array, rows top to bottom."""
    w, h, values = pfm.read(path)
    return np.array(values, dtype=np.float64).reshape(h, w, 3)[::-1]


def write_pfm(np, path, img):
    h, w, _ = img.shape
    pfm.write(path, w, h, img[::-1].astype(np.float32).ravel().tolist())


def vectorised_variant(mi):
    """Sets Mitsuba's llvm_ad_rgb variant where bench/mitsuba.sh found an LLVM
    its JIT can use (16 or later, in DRJIT_LIBLLVM_PATH), else scalar_rgb;
    returns the one set. Without that path Dr.Jit looks for an LLVM of its
    own, and one of 15 or older sets the variant, then aborts the process
    at its first kernel (LLVM ERROR: Cannot select ... fminimum)."""
    if not os.environ.get("DRJIT_LIBLLVM_PATH"):
        print("mitsuba: no LLVM 16 or later found; scalar_rgb", file=sys.stderr, flush=True)
        mi.set_variant("scalar_rgb")
        return "scalar_rgb"
    try:
        mi.set_variant("llvm_ad_rgb")
        return "llvm_ad_rgb"
    except Exception as e:  # no LLVM the JIT can use
        print(f"mitsuba: llvm_ad_rgb does not run here ({e}); scalar_rgb instead", file=sys.stderr, flush=True)
        mi.set_variant("scalar_rgb")
        return "scalar_rgb"


def ours(app, scene_file, out, w, h, spp, seed, sampler="random", light_samples=None, threads=0):
    cmd = [app, scene_file, "--headless", "--stats", "--integrator", "path", "--sampler", sampler, "--width", str(w),
           "--height", str(h), "--spp", str(spp), "--seed", str(seed), "--output", out]
    if light_samples:
        cmd += ["--light-samples", str(light_samples)]
    if threads:
        cmd += ["--threads", str(threads)]
    return sweep.run_stats(cmd)


def theirs(mi, np, scene, spp, seed):
    """Mitsuba's image of the loaded scene (rows top to bottom) and the
    seconds of its render call, the image read back (which makes the JIT
    variants finish)."""
    t0 = time.perf_counter()
    img = np.array(mi.render(scene, spp=spp, seed=seed), dtype=np.float64)
    return img[:, :, :3], time.perf_counter() - t0


def compare(np, a, b, c, d):
    """Ours' two seeds a, b and Mitsuba's c, d (h x w x 3 each): the figures
    of the module's docstring."""
    ya, yb, yc, yd = (x.mean(axis=2) for x in (a, b, c, d))
    P = ya.size
    o, m = (ya + yb) / 2, (yc + yd) / 2
    vo, vm = (ya - yb) ** 2 / 4, (yc - yd) ** 2 / 4  # per-pixel variance of each mean of two
    mean_o, mean_m = o.mean(), m.mean()
    se_o, se_m = math.sqrt(vo.sum()) / P, math.sqrt(vm.sum()) / P
    diff = mean_o - mean_m
    se = math.hypot(se_o, se_m)
    D = (a + b) / 2 - (c + d) / 2
    rmse = float(np.sqrt((D ** 2).mean()))
    predicted = float(np.sqrt(((a - b) ** 2 / 4 + (c - d) ** 2 / 4).mean()))
    h, w = ya.shape
    z2, worst = [], None
    for by in range(8):
        for bx in range(8):
            ys, xs = slice(by * h // 8, (by + 1) * h // 8), slice(bx * w // 8, (bx + 1) * w // 8)
            s = (o[ys, xs] - m[ys, xs]).sum()
            v = (vo[ys, xs] + vm[ys, xs]).sum()
            z = s / math.sqrt(v) if v > 0 else (0.0 if s == 0 else math.inf)
            z2.append(z * z)
            if worst is None or z * z > worst[0] ** 2:
                worst = (z, bx, by, xs, ys)
    chi2 = sum(z2) / len(z2)
    p1 = math.erfc(abs(worst[0]) / math.sqrt(2))
    p_worst = 1 - (1 - p1) ** len(z2) if p1 > 1e-12 else p1 * len(z2)
    return {"mean_ours": mean_o, "se_ours": se_o, "mean_mitsuba": mean_m, "se_mitsuba": se_m, "diff": diff,
            "diff_se": se, "z": diff / se if se > 0 else 0.0, "rmse": rmse, "rmse_predicted": predicted,
            "chi2_dof": chi2, "worst_z": worst[0],
            "worst_block": f"({worst[1]},{worst[2]}) x {worst[3].start}-{worst[3].stop - 1} "
                           f"y {worst[4].start}-{worst[4].stop - 1}", "worst_p": p_worst}


def verdict(c):
    """Agreement within noise: the means within 3 standard errors, the
    difference image's RMSE within 10 % of the predicted, chi-square per dof
    below 1.8 (4.5 standard deviations above 1 at 64 blocks), and the worst
    block not below a 0.001 chance."""
    if c["mean_ours"] <= 0 and c["mean_mitsuba"] <= 0:
        return "differs: both images are black (nothing was compared)"
    bad = []
    if abs(c["z"]) > 3:
        bad.append(f"means {c['z']:+.1f} standard errors apart")
    if c["rmse"] > 1.1 * c["rmse_predicted"]:
        bad.append(f"difference RMSE {c['rmse'] / c['rmse_predicted']:.2f} x the noise")
    if c["chi2_dof"] > 1.8:
        bad.append(f"block chi-square {c['chi2_dof']:.2f} per dof")
    if c["worst_p"] < 1e-3:
        bad.append(f"block {c['worst_block']} at z = {c['worst_z']:+.1f}")
    return "agrees" if not bad else "differs: " + "; ".join(bad)


def scene_file(name, tmp):
    """(the file ours renders, the name the tables use, a file to remove
    afterwards or None) for a shipped, analytic or derived scene, or a path."""
    if name in ANALYTIC:
        path = os.path.join(tmp, name + ".toml")
        with open(path, "w") as g:
            g.write("# raytracer scene\n" + ANALYTIC[name])
        if "env-sky.pfm" in ANALYTIC[name]:
            sky_map(os.path.join(tmp, "env-sky.pfm"))
        return path, name, None
    if name in DERIVED:
        base, change = DERIVED[name]
        with open(os.path.join(ROOT, "scenes", base + ".toml")) as g:
            text = change(g.read())
        path = os.path.join(ROOT, "scenes", f".{name}.tmp.toml")  # beside the models it names
        with open(path, "w") as g:
            g.write(text)
        return path, name, path
    path = name if name.endswith(".toml") else os.path.join(ROOT, "scenes", name + ".toml")
    return path, os.path.splitext(os.path.basename(name))[0], None


def compare_scene(a, mi, np, path, name, size, spp, tmp):
    """One row of the table: both renderers, two seeds each, compared."""
    doc, folder = load(path)
    try:
        scenes = [mi.load_dict(translate(doc, folder, mi, size, size, spp, seed)) for seed in (1, 2)]
    except NoCounterpart as e:
        return {"verdict": f"not compared: no counterpart for {e}"}
    imgs, t_ours, t_mi = [], 0.0, 0.0
    for seed in (1, 2):
        out = os.path.join(tmp, f"{name}-{seed}.pfm")
        raw = ours(a.app, path, out, size, size, spp, seed)
        t_ours += float(raw["render_ms"]) / 1000
        imgs.append(read_pfm(np, out))
    for scene, seed in zip(scenes, (1, 2)):
        img, t = theirs(mi, np, scene, spp, seed)
        t_mi += t
        imgs.append(img)
    c = compare(np, *imgs)
    if a.keep:
        os.makedirs(os.path.join(a.out, "images"), exist_ok=True)
        for who, pair in (("ours", imgs[0:2]), ("mitsuba", imgs[2:4])):
            write_pfm(np, os.path.join(a.out, "images", f"{name}-{who}.pfm"), (pair[0] + pair[1]) / 2)
    row = {k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in c.items()}
    row.update({"verdict": verdict(c), "ours_s": f"{t_ours:.2f}", "mitsuba_s": f"{t_mi:.2f}"})
    mm = c["mean_mitsuba"] if c["mean_mitsuba"] > 0 else math.nan
    print(f"{name}: mean {c['mean_ours']:.5f} +- {c['se_ours']:.5f} (ours), {c['mean_mitsuba']:.5f} +- "
          f"{c['se_mitsuba']:.5f} (Mitsuba), difference {100 * c['diff'] / mm:+.3f} % +- "
          f"{100 * c['diff_se'] / mm:.3f} %; RMSE of the difference {c['rmse']:.4g} against "
          f"{c['rmse_predicted']:.4g} from the noise; blocks chi2/dof {c['chi2_dof']:.2f}, worst "
          f"{c['worst_block']} z {c['worst_z']:+.2f}: {row['verdict']}", flush=True)
    return row


def agreement(a, mi, np, variant):
    os.makedirs(a.out, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="rt-mitsuba-")
    names = ["direct-rect"] if a.quick else (a.scenes.split(",") if a.scenes else SHIPPED + list(DERIVED) + list(ANALYTIC))
    size, spp = (64, 64) if a.quick else (a.size, a.spp)
    rows = []
    fields = ["scene", "verdict", "width", "height", "spp", "mean_ours", "se_ours", "mean_mitsuba", "se_mitsuba", "diff",
              "diff_se", "z", "rmse", "rmse_predicted", "chi2_dof", "worst_z", "worst_block", "worst_p", "ours_s",
              "mitsuba_s", "variant", "cpu", "commit", "date"]
    csv_path = os.path.join(a.out, "agreement.csv")
    with open(csv_path, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=fields)
        wr.writeheader()
        for name in names:
            path, name, remove = scene_file(name, tmp)
            try:
                row = compare_scene(a, mi, np, path, name, size, spp, tmp)
            finally:
                if remove:
                    os.remove(remove)
            if row["verdict"].startswith("not compared"):
                print(f"{name}: {row['verdict']}", flush=True)
            row.update({"scene": name, "width": size, "height": size, "spp": spp, "variant": variant,
                        "cpu": sweep.cpu_name(), "commit": sweep.commit(), "date": time.strftime("%Y-%m-%d")})
            wr.writerow(row)
            f.flush()
            rows.append(row)
    shutil.rmtree(tmp, ignore_errors=True)
    write_table(rows, os.path.join(a.out, "agreement.md"), variant)
    print(f"mitsuba: wrote {csv_path} and agreement.md")
    return 0 if all(r["verdict"] == "agrees" or r["verdict"].startswith("not compared") for r in rows) else 1


def write_table(rows, path, variant):
    with open(path, "w") as f:
        r0 = rows[0]
        f.write(f"Ours (path, random sampler) beside Mitsuba 3 {variant}, {r0['width']} x {r0['height']}, "
                f"{r0['spp']} spp, two seeds each; {r0['cpu']}, commit {r0['commit']}, {r0['date']}.\n\n")
        f.write("| scene | mean, ours | mean, Mitsuba | difference | RMSE of the difference / noise | "
                "blocks chi2/dof | worst block z | verdict |\n|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            if "mean_ours" not in r:
                f.write(f"| {r['scene']} | | | | | | | {r['verdict']} |\n")
                continue
            mo, mm = float(r["mean_ours"]), float(r["mean_mitsuba"])
            mm = mm if mm > 0 else math.nan
            f.write(f"| {r['scene']} | {mo:.5f} | {mm:.5f} | {100 * float(r['diff']) / mm:+.3f} % +- "
                    f"{100 * float(r['diff_se']) / mm:.3f} % | {float(r['rmse']) / float(r['rmse_predicted']):.3f} | "
                    f"{float(r['chi2_dof']):.2f} | {float(r['worst_z']):+.2f} | {r['verdict']} |\n")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--app", default=os.path.join(ROOT, "build", "raytracer"), help="raytracer executable")
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "mitsuba"), help="output folder")
    p.add_argument("--scenes", default="", help="comma-separated scene names or files (default: every shipped scene "
                   "and the analytic ones: " + ", ".join(ANALYTIC) + ")")
    p.add_argument("--size", type=int, default=128, help="image width and height (default 128)")
    p.add_argument("--spp", type=int, default=256, help="samples per pixel of each of the two seeds (default 256)")
    p.add_argument("--variant", default="scalar_rgb", help="Mitsuba variant for the agreement (default scalar_rgb)")
    p.add_argument("--quick", action="store_true", help="seconds: direct-rect at 64 x 64, 64 spp")
    p.add_argument("--keep", action="store_true", help="also write each scene's two means (ours, Mitsuba's) to "
                   "OUT/images/SCENE-{ours,mitsuba}.pfm")
    p.add_argument("--efficiency", action="store_true", help="time and error against the accuracy sweep's references")
    p.add_argument("--ref-spp", type=int, default=2048, help="--efficiency: spp of each of the reference's two seeds")
    p.add_argument("--repeats", type=int, default=3, help="--efficiency: timed runs of each, alternated (median)")
    p.add_argument("--threads", default="1,2", help="--efficiency: comma-separated thread counts (default 1,2)")
    a = p.parse_args()
    import mitsuba as mi
    import numpy as np
    mi.set_variant(a.variant)
    if a.efficiency:
        import mitsuba_efficiency
        return mitsuba_efficiency.run(a, mi, np)
    return agreement(a, mi, np, a.variant)


if __name__ == "__main__":
    sys.exit(main())
