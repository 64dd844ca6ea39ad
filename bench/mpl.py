"""Finds a Python with matplotlib: the first python3 on a PATH may be another
interpreter without it (as on this project's machines, where Debian's
/usr/bin/python3 has python3-matplotlib)."""
import os
import subprocess
import sys


# One colour per method in every chart (sweep and scale); the line style
# tells the mode and bvh's markers are hollow, so a line drawn exactly over
# another (bvh and mix often coincide) still shows.
COLORS = {("none", "-"): "tab:gray", ("bvh", "median"): "tab:orange", ("bvh", "sah"): "tab:red",
          ("mix", "median"): "tab:blue", ("mix", "sah"): "tab:green"}
LINES = {"none": ":", "bvh": "--", "mix": "-"}


def method_style(mode, builder, marker="o"):
    """Keyword arguments for ax.plot of one method."""
    kw = {"color": COLORS.get((mode, builder), "black"), "linestyle": LINES.get(mode, "-"), "marker": marker,
          "markersize": 6 if mode == "bvh" else 3.5}
    if mode == "bvh":
        kw["markerfacecolor"] = "none"
    return kw


def legend_outside(ax):
    """The legend beside the axes, never over the data."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=8)


def runs_text(n):
    return "one run" if n == 1 else f"median of {n} runs"


def save_figure(fig, out, name, rect=None):
    """Writes fig as out/name.png and out/name.svg and closes it. The files
    are reproducible: no date in either, and the SVG's element ids come from
    a fixed salt, so redrawing unchanged data changes no tracked file."""
    import matplotlib.pyplot as plt
    plt.rcParams["svg.hashsalt"] = "raytracer"
    fig.tight_layout(rect=rect) if rect else fig.tight_layout()  # rect: room left for a figure legend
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
