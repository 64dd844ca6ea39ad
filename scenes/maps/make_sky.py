"""Writes scenes/maps/sky.hdr, the environment of scenes/materials.toml: a
procedural sky (no photograph, so no terms to carry), 256 x 128 texels,
latitude-longitude as [environment] reads it (row 0 straight up, column u
at phi = 2 pi u from +x toward +z). A blue zenith fading to a pale horizon,
a darker ground below it, and a small warm sun 35 degrees up toward -z and
+x. Radiance in linear units; written as flat (not run-length) Radiance
RGBE, which stb_image reads. Usage: python3 scenes/maps/make_sky.py"""
import math
import os

W, H = 256, 128
SUN = (math.radians(35.0), math.radians(300.0))  # elevation; phi from +x toward +z (300: toward +x and -z)
SUN_RADIUS = math.radians(2.5)


def radiance(theta, phi):
    elevation = math.pi / 2 - theta
    if elevation < 0:  # the ground: a dim warm grey, darker toward the nadir
        g = 0.12 + 0.06 * math.exp(elevation * 4)
        return (g * 1.1, g, g * 0.85)
    t = elevation / (math.pi / 2)
    horizon, zenith = (0.85, 0.9, 1.0), (0.25, 0.45, 0.95)
    sky = [h + (z - h) * t ** 0.6 for h, z in zip(horizon, zenith)]
    # Angle to the sun.
    se, sp = SUN
    cos_a = (math.sin(elevation) * math.sin(se) + math.cos(elevation) * math.cos(se) * math.cos(phi - sp))
    a = math.acos(max(-1.0, min(1.0, cos_a)))
    if a < SUN_RADIUS:
        return (400.0, 360.0, 300.0)
    glow = 2.0 * math.exp(-a / 0.15)
    return tuple(s + glow * c for s, c in zip(sky, (1.0, 0.85, 0.6)))


def rgbe(r, g, b):
    m = max(r, g, b)
    if m < 1e-32:
        return bytes(4)
    mant, e = math.frexp(m)
    s = mant * 256.0 / m
    return bytes((int(r * s), int(g * s), int(b * s), e + 128))


out = bytearray(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + f"-Y {H} +X {W}\n".encode())
for y in range(H):
    theta = math.pi * (y + 0.5) / H
    for x in range(W):
        out += rgbe(*radiance(theta, 2 * math.pi * (x + 0.5) / W))
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "sky.hdr"), "wb") as f:
    f.write(out)
