"""--slice K/N for the benchmarks (sweep.py, accuracy.py, scale.py): each is a
list of independent runs; slice K of N takes every N-th run from the K-th
(interleaved, so slices of a sweep cost about alike), and writes beside its
CSV a plan file (CSV.plan.json) naming every run of the whole list, so that
bench/merge.py can tell when a run is missing."""
import argparse
import json
import os


def parse(text):
    """(k, n) from "K/N", 1 <= K <= N; (1, 1) for None."""
    if text is None:
        return 1, 1
    try:
        k, n = (int(x) for x in text.split("/"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--slice: '{text}' is not K/N (as 2/4)")
    if not 1 <= k <= n:
        raise argparse.ArgumentTypeError(f"--slice: '{text}' needs 1 <= K <= N")
    return k, n


def add_option(parser):
    parser.add_argument("--slice", type=parse, default=(1, 1), metavar="K/N",
                        help="run only the K-th of N interleaved slices of the runs (merge the CSVs with bench/merge.py)")


def take(runs, keys, sl, csv_path, key_fields):
    """The runs of slice sl = (k, n) of runs (keys[i] is run i's key, as
    strings in key_fields' order); with n > 1, writes the whole list's plan."""
    k, n = sl
    if n > 1:
        os.makedirs(os.path.dirname(os.path.abspath(csv_path)), exist_ok=True)
        with open(csv_path + ".plan.json", "w") as f:
            json.dump({"key": list(key_fields), "runs": [list(x) for x in keys], "slice": [k, n]}, f)
    return [r for i, r in enumerate(runs) if i % n == k - 1]
