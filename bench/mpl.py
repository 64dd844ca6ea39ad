"""Finds a Python with matplotlib: the first python3 on a PATH may be another
interpreter without it (as on this project's machines, where Debian's
/usr/bin/python3 has python3-matplotlib)."""
import os
import subprocess
import sys


def save_figure(fig, out, name):
    """Writes fig as out/name.png and out/name.svg and closes it."""
    import matplotlib.pyplot as plt
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, f"{name}.{ext}"), dpi=110)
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
