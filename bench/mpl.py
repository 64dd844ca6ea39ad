"""Finds a Python with matplotlib: the first python3 on a PATH may be another
interpreter without it (as on this project's machines, where Debian's
/usr/bin/python3 has python3-matplotlib)."""
import os
import subprocess
import sys


def save_figure(fig, out, name):
    """Writes fig as out/name.png and out/name.svg and closes it. The files
    are reproducible: no date in either, and the SVG's element ids come from
    a fixed salt, so redrawing unchanged data changes no tracked file."""
    import matplotlib.pyplot as plt
    plt.rcParams["svg.hashsalt"] = "raytracer"
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"{name}.png"), dpi=110, metadata={"Software": None})
    fig.savefig(os.path.join(out, f"{name}.svg"), dpi=110, metadata={"Date": None})
    plt.close(fig)


def ensure_matplotlib(script):
    """Returns when matplotlib imports; else re-runs `script` under an
    interpreter that has it; else exits saying how to get it."""
    try:
        import matplotlib  # noqa: F401
        return
    except ImportError:
        pass
    seen = {os.path.realpath(sys.executable)}
    for cand in ("/usr/bin/python3", "/usr/local/bin/python3", "/opt/homebrew/bin/python3"):
        if not os.path.exists(cand) or os.path.realpath(cand) in seen:
            continue
        seen.add(os.path.realpath(cand))
        if subprocess.run([cand, "-c", "import matplotlib"], capture_output=True).returncode == 0:
            os.execv(cand, [cand, os.path.abspath(script)] + sys.argv[1:])
    sys.exit("matplotlib is missing. Install it: apt-get install python3-matplotlib "
             "(or pip install matplotlib), then run this again.")
