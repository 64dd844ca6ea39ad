#!/usr/bin/python3
"""docs/window.png: the preview window mid-render with its help shown (H),
taken on a virtual screen.

    /usr/bin/python3 scripts/screenshot.py [--app build/raytracer] [--out docs/window.png] [SCENE and options]

Starts Xvfb with its framebuffer in a file (-fbdir), opens the window on the
scene (default: the default scene at 256 spp), presses H, waits until the
title shows at least --at percent, and crops the window out of the
framebuffer (an XWD image). Needs Xvfb and xdotool (scripts/test.sh
installs both) and Pillow (Debian: python3-pil, with python3-matplotlib).
"""
import argparse
import os
import re
import struct
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def read_xwd(path):
    """The image of an XWD file of 24- or 32-bit pixels as a Pillow image."""
    from PIL import Image
    data = open(path, "rb").read()
    (header_size, _version, _format, _depth, width, height, _xoff, byte_order, _unit, _bit_order, _pad, bpp, bytes_per_line,
     _visual, _rmask, _gmask, _bmask, _bits_rgb, _entries, ncolors) = struct.unpack(">20I", data[:80])
    if bpp != 32:
        sys.exit(f"screenshot: {bpp} bits per pixel; only 32 is read")
    start = header_size + 12 * ncolors
    raw = data[start:start + bytes_per_line * height]
    mode = "BGRX" if byte_order == 0 else "XRGB"
    return Image.frombuffer("RGB", (width, height), raw, "raw", mode, bytes_per_line, 1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--app", default=os.path.join(ROOT, "build", "raytracer"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "window.png"))
    ap.add_argument("--at", type=float, default=30.0, help="percent of the render done when the picture is taken (default 30)")
    ap.add_argument("--display", type=int, default=97)
    ap.add_argument("args", nargs="*", help="the program's arguments (default: default --spp 256)")
    a = ap.parse_args()
    args = a.args or ["default", "--spp", "256"]
    with tempfile.TemporaryDirectory() as fb:
        server = subprocess.Popen(["Xvfb", f":{a.display}", "-screen", "0", "1280x800x24", "-fbdir", fb, "-nolisten", "tcp"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        env = dict(os.environ, DISPLAY=f":{a.display}")
        app = None
        try:
            for _ in range(100):
                if os.path.exists(os.path.join(fb, "Xvfb_screen0")):
                    break
                time.sleep(0.05)
            app = subprocess.Popen([a.app] + args, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            win = subprocess.run(["xdotool", "search", "--sync", "--onlyvisible", "--name", "raytracer"], env=env,
                                 capture_output=True, text=True, timeout=30).stdout.split()[0]
            subprocess.run(["xdotool", "mousemove", "--window", win, "20", "20", "windowfocus", "--sync", win, "key", "h"], env=env,
                           check=True)
            deadline = time.time() + 600
            while time.time() < deadline:
                title = subprocess.run(["xdotool", "getwindowname", win], env=env, capture_output=True, text=True).stdout
                m = re.search(r"\| (\d+)%", title)
                if (m and float(m.group(1)) >= a.at) or "done" in title:
                    break
                time.sleep(0.1)
            time.sleep(0.3)  # a frame or two after the title: the strip shows the same progress
            geometry = subprocess.run(["xdotool", "getwindowgeometry", win], env=env, capture_output=True, text=True).stdout
            x, y = map(int, re.search(r"Position: (\d+),(\d+)", geometry).groups())
            w, h = map(int, re.search(r"Geometry: (\d+)x(\d+)", geometry).groups())
            read_xwd(os.path.join(fb, "Xvfb_screen0")).crop((x, y, x + w, y + h)).save(a.out, optimize=True)
            print(f"screenshot: wrote {a.out} ({w} x {h}) at: {title.strip()}")
        finally:
            if app:
                app.terminate()
                app.wait()
            server.terminate()
            server.wait()


if __name__ == "__main__":
    main()
