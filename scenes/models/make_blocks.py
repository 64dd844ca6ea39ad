"""Writes scenes/models/blocks.obj, blocks.mtl and blocks-tiles.png, the
model of scenes/blocks.toml: six boxes on a tiled slab, each box a
material of the .mtl, one per mapping rule of [[mesh]] materials = "mtl"
(scenes/README.md). Made here, so no terms to carry. Usage:
python3 scenes/models/make_blocks.py"""
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))

# name, centre (x, z), size (x, y, z), turn about +y in degrees; the slab first.
BOXES = [
    ("tiles", (0.0, 0.0), (3.2, 0.1, 2.0), 0),
    ("brick", (-1.05, 0.45), (0.5, 0.5, 0.5), 20),
    ("gold", (-0.35, 0.5), (0.45, 0.7, 0.45), -15),
    ("steel", (0.4, 0.45), (0.5, 0.4, 0.5), 35),
    ("glass", (1.1, 0.4), (0.45, 0.6, 0.45), 10),
    ("frosted", (-0.7, -0.45), (0.6, 0.35, 0.35), -30),
    ("brick", (0.45, -0.4), (0.35, 0.25, 0.7), 60),
]

MTL = """# The materials of blocks.obj, one per mapping rule (scenes/README.md).
# Blender's default export: Kd with a grey Ks stays diffuse.
newmtl brick
Ns 250
Ka 1 1 1
Kd 0.7 0.18 0.12
Ks 0.5 0.5 0.5
Ni 1.45
d 1
illum 2
# Metallic (Pm) with its roughness (Pr): a conductor tinted by Kd.
newmtl gold
Kd 1.0 0.78 0.34
Pm 1
Pr 0.3
# A black Kd with a Ks: a conductor tinted by Ks; Ns 810 is roughness 0.1.
newmtl steel
Kd 0 0 0
Ks 0.9 0.9 0.92
Ns 810
# Transparent (d < 1): glass of index Ni, smooth without Ns.
newmtl glass
Kd 1 1 1
Ni 1.5
d 0.1
# Tr 0.9 is d 0.1; Ns 90 is roughness 0.7.
newmtl frosted
Ni 1.5
Tr 0.9
Ns 90
# An image for the diffuse albedo.
newmtl tiles
Kd 0.8 0.8 0.8
map_Kd blocks-tiles.png
"""


def box(name, centre, size, turn, out, state):
    cx, cz = centre
    sx, sy, sz = (s / 2 for s in size)
    base = 0.0 if name == "tiles" else 0.1  # boxes stand on the slab's top
    y0 = -0.1 if name == "tiles" else base
    c, s = math.cos(math.radians(turn)), math.sin(math.radians(turn))
    corners = []
    for k in range(8):
        x = sx if k & 1 else -sx
        y = y0 + (2 * sy if k & 2 else 0.0)
        z = sz if k & 4 else -sz
        corners.append((cx + c * x + s * z, y, cz - s * x + c * z))
    first = state["v"] + 1
    for p in corners:
        out.append("v %.6f %.6f %.6f" % p)
    state["v"] += 8
    out.append("usemtl " + name)
    # Faces wound outward; (u, v) over each face, repeated per unit of the slab.
    rep = (size[0], size[2]) if name == "tiles" else (1.0, 1.0)
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    vt0 = state["vt"] + 1
    for uv in ((0, 0), (rep[0], 0), (rep[0], rep[1]), (0, rep[1])):
        out.append("vt %.6f %.6f" % uv)
    state["vt"] += 4
    for f in faces:
        out.append("f " + " ".join("%d/%d" % (first + i, vt0 + j) for j, i in enumerate(f)))


def png(path, w, h, pixel):
    raw = b"".join(b"\0" + bytes(v for x in range(w) for v in pixel(x, y)) for y in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def tile(x, y):
    # 64 x 64 texels, 4 x 4 tiles with grout; alternate tiles a shade darker.
    if x % 16 in (0, 15) or y % 16 in (0, 15):
        return (70, 66, 60)
    dark = (x // 16 + y // 16) % 2
    n = (x * 7 + y * 13) % 9  # a little texture inside each tile
    return (200 - 40 * dark + n, 190 - 40 * dark + n, 170 - 40 * dark + n)


def main():
    out = ["# blocks.obj: made by make_blocks.py; materials in blocks.mtl", "mtllib blocks.mtl"]
    state = {"v": 0, "vt": 0}
    for b in BOXES:
        box(*b, out, state)
    with open(os.path.join(HERE, "blocks.obj"), "w") as f:
        f.write("\n".join(out) + "\n")
    with open(os.path.join(HERE, "blocks.mtl"), "w") as f:
        f.write(MTL)
    png(os.path.join(HERE, "blocks-tiles.png"), 64, 64, tile)


if __name__ == "__main__":
    main()
