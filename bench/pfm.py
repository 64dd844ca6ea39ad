"""PFM files as the renderer writes them (3 channels, rows bottom to top),
for the benchmark scripts: standard library only."""
import struct


def read(path):
    """(width, height, floats) of a colour PFM, rows in file order."""
    with open(path, "rb") as f:
        if f.readline().strip() != b"PF":
            raise ValueError(f"{path}: not a colour PFM")
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        data = f.read()
    return w, h, struct.unpack(("<" if scale < 0 else ">") + f"{w * h * 3}f", data[:w * h * 12])


def write(path, w, h, values):
    """A little-endian colour PFM of w x h pixels, values in file order."""
    with open(path, "wb") as f:
        f.write(f"PF\n{w} {h}\n-1.0\n".encode())
        f.write(struct.pack(f"<{len(values)}f", *values))
