"""PFM files as the renderer writes them (3 channels, rows bottom to top),
and OpenEXR files read into the same form, for the benchmark scripts:
standard library only."""
import struct
import zlib


def read(path):
    """(width, height, floats) of a colour PFM, rows in file order (bottom to
    top); of an OpenEXR file (.exr) the same, its R, G and B channels."""
    if path.lower().endswith(".exr"):
        return read_exr(path)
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


def read_exr(path):
    """(width, height, floats) of a scanline OpenEXR file's R, G and B
    channels, float or half, stored uncompressed, ZIPS or ZIP (what the
    renderer writes; the OpenEXR specification, "File Layout" and "ZIP
    compression"), rows bottom to top as read() gives a PFM's."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"\x76\x2f\x31\x01":
        raise ValueError(f"{path}: not an OpenEXR file")
    if struct.unpack_from("<I", data, 4)[0] & 0x1e00:
        raise ValueError(f"{path}: tiled, deep or multi-part OpenEXR is not read here")
    at, attrs = 8, {}
    while data[at] != 0:
        end = data.index(b"\0", at)
        name = data[at:end].decode()
        end2 = data.index(b"\0", end + 1)
        size = struct.unpack_from("<i", data, end2 + 1)[0]
        attrs[name] = data[end2 + 5:end2 + 5 + size]
        at = end2 + 5 + size
    at += 1
    chans, c = [], attrs["channels"]
    i = 0
    while c[i] != 0:  # name, pixel type, pLinear, 3 reserved bytes, x and y sampling
        end = c.index(b"\0", i)
        chans.append((c[i:end].decode(), struct.unpack_from("<i", c, end + 1)[0]))
        i = end + 17
    xmin, ymin, xmax, ymax = struct.unpack("<4i", attrs["dataWindow"])
    w, h = xmax - xmin + 1, ymax - ymin + 1
    comp = attrs["compression"][0]
    lines = {0: 1, 2: 1, 3: 16}.get(comp)
    if lines is None:
        raise ValueError(f"{path}: OpenEXR compression {comp} is not read here (none, ZIPS and ZIP are)")
    size_of = {1: 2, 2: 4}  # half, float (uint is not read)
    if any(t not in size_of for _, t in chans) or not {"R", "G", "B"} <= {n for n, _ in chans}:
        raise ValueError(f"{path}: needs R, G and B channels of half or float")
    blocks = (h + lines - 1) // lines
    offsets = struct.unpack_from(f"<{blocks}Q", data, at)
    rows = [None] * h
    for off in offsets:
        y, n = struct.unpack_from("<ii", data, off)
        raw = data[off + 8:off + 8 + n]
        count = min(lines, ymax + 1 - y)
        want = count * w * sum(size_of[t] for _, t in chans)
        if comp != 0 and n < want:  # stored compressed unless that would not be smaller
            b = bytearray(zlib.decompress(raw))
            for k in range(1, len(b)):  # undo the predictor: each byte was stored as its difference
                b[k] = (b[k - 1] + b[k] - 128) & 0xff
            half = (len(b) + 1) // 2  # undo the split: even bytes first, then odd ones
            out = bytearray(len(b))
            out[0::2], out[1::2] = b[:half], b[half:]
            raw = bytes(out)
        pos = 0
        for r in range(count):
            row = {}
            for name, t in chans:  # channels in the header's (alphabetical) order, one run per scanline
                fmt = f"<{w}{'e' if t == 1 else 'f'}"
                row[name] = struct.unpack_from(fmt, raw, pos)
                pos += w * size_of[t]
            rows[y - ymin + r] = row
    values = []
    for row in reversed(rows):  # bottom to top, as a PFM's rows
        for x in range(w):
            values += (row["R"][x], row["G"][x], row["B"][x])
    return w, h, tuple(values)
